//! The incremental repair's priority queue of packed `(f32 cost bits) << 32 | cell` keys: pops
//! the smallest key, exactly as `BinaryHeap<Reverse<u64>>` would (equal keys are
//! indistinguishable), but most keys never enter a heap.
//!
//! A settled cell offers its successors cost + edge, and settled costs do not decrease (LPA*
//! pops keys in non-decreasing order), so the offers through orthogonal (diagonal) edges arrive
//! sorted by cost: they go to FIFO lanes, as in the full search. A lane takes a key only if its
//! cost is not below the lane's last one, so a lane is always sorted by cost whatever the push
//! order; every other key goes to a binary heap. Keys of the smallest cost are popped as one
//! group sorted by the whole key; a key pushed while a group is open with a cost not above the
//! group's joins the group in order. So every pop is the smallest key present.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A lane for keys of non-decreasing cost (`Lane::Orth`, `Lane::Diag`), or none (`Lane::Heap`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Lane {
    Orth = 0,
    Diag = 1,
    Heap = 2,
}

#[derive(Clone)]
pub(crate) struct RepairQueue {
    lanes: [Vec<u64>; 2],
    heads: [usize; 2],
    heap: BinaryHeap<Reverse<u64>>,
    /// The open group, sorted descending (the next pop is the last), and its cost.
    group: Vec<u64>,
    group_cost: u64,
}

impl RepairQueue {
    pub(crate) fn new() -> Self {
        Self {
            lanes: [Vec::new(), Vec::new()],
            heads: [0, 0],
            heap: BinaryHeap::new(),
            group: Vec::new(),
            group_cost: 0,
        }
    }

    pub(crate) fn clear(&mut self) {
        self.lanes.iter_mut().for_each(Vec::clear);
        self.heads = [0, 0];
        self.heap.clear();
        self.group.clear();
    }

    #[inline]
    pub(crate) fn push(&mut self, key: u64, lane: Lane) {
        let cost = key >> 32;
        if !self.group.is_empty() && cost <= self.group_cost {
            // descending order: after every larger key
            let at = self.group.partition_point(|&g| g > key);
            self.group.insert(at, key);
            return;
        }
        if lane != Lane::Heap {
            let l = lane as usize;
            let q = &mut self.lanes[l];
            if q.len() == self.heads[l] {
                q.clear();
                self.heads[l] = 0;
                q.push(key);
                return;
            }
            if q[q.len() - 1] >> 32 <= cost {
                q.push(key);
                return;
            }
        }
        self.heap.push(Reverse(key));
    }

    /// The smallest key.
    #[inline]
    pub(crate) fn peek(&mut self) -> Option<u64> {
        if self.group.is_empty() {
            self.open_group();
        }
        self.group.last().copied()
    }

    /// Removes the smallest key (call after `peek`).
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<u64> {
        self.peek()?;
        self.group.pop()
    }

    /// Collects every key of the smallest cost from the lanes and the heap into the group.
    fn open_group(&mut self) {
        let head = |l: usize, s: &Self| s.lanes[l].get(s.heads[l]).map(|&k| k >> 32);
        let Some(cost) = [
            head(0, self),
            head(1, self),
            self.heap.peek().map(|&Reverse(k)| k >> 32),
        ]
        .into_iter()
        .flatten()
        .min() else {
            return;
        };
        for l in 0..2 {
            let q = &self.lanes[l];
            let mut h = self.heads[l];
            while h < q.len() && q[h] >> 32 == cost {
                self.group.push(q[h]);
                h += 1;
            }
            self.heads[l] = h;
        }
        while let Some(&Reverse(k)) = self.heap.peek() {
            if k >> 32 != cost {
                break;
            }
            self.group.push(k);
            self.heap.pop();
        }
        self.group_cost = cost;
        // groups are tiny (mostly 1 to 4 keys): insertion sort, descending
        let g = &mut self.group;
        for a in 1..g.len() {
            let x = g[a];
            let mut b = a;
            while b > 0 && g[b - 1] < x {
                g[b] = g[b - 1];
                b -= 1;
            }
            g[b] = x;
        }
    }

    /// Keeps only the keys `keep` accepts.
    pub(crate) fn retain(&mut self, mut keep: impl FnMut(u64) -> bool) {
        let mut heap = std::mem::take(&mut self.heap).into_vec();
        heap.retain(|&Reverse(k)| keep(k));
        for l in 0..2 {
            let rest = &self.lanes[l][self.heads[l]..];
            heap.extend(rest.iter().filter(|&&k| keep(k)).map(|&k| Reverse(k)));
            self.lanes[l].clear();
        }
        self.heads = [0, 0];
        heap.extend(self.group.drain(..).filter(|&k| keep(k)).map(Reverse));
        self.heap = BinaryHeap::from(heap);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::rng::{self, below};

    #[test]
    fn pops_as_a_binary_heap_under_any_push_order() {
        let mut rng = rng::stream_rng(4, 904);
        for round in 0..300 {
            let (mut q, mut want) = (RepairQueue::new(), BinaryHeap::new());
            let spread = [3, 50, 1 << 20][round % 3];
            let mut last = 0u64;
            for _ in 0..1500 {
                let op = below(&mut rng, 20);
                if op < 7 {
                    let got = q.pop();
                    assert_eq!(got, want.pop().map(|Reverse(k)| k));
                    if let Some(k) = got {
                        last = k;
                    }
                } else if op == 7 {
                    q.retain(|k| k % 3 != 0);
                    want.retain(|&Reverse(k)| k % 3 != 0);
                } else {
                    // mostly costs above the last pop, in lanes; sometimes anything anywhere
                    let base = if op < 18 { last >> 32 } else { 0 };
                    let cost = base + below(&mut rng, spread);
                    let key = cost << 32 | below(&mut rng, 8);
                    let lane = [Lane::Orth, Lane::Diag, Lane::Heap][below(&mut rng, 3) as usize];
                    q.push(key, lane);
                    want.push(Reverse(key));
                }
                assert_eq!(q.peek(), want.peek().map(|&Reverse(k)| k));
            }
            while let Some(Reverse(k)) = want.pop() {
                assert_eq!(q.pop(), Some(k));
            }
            assert_eq!(q.pop(), None);
        }
    }
}
