//! The original's sum tree (docs/original-behaviour.md §10.2), bugs included.
//!
//! Array layout: node i has children 2i+1 and 2i+2; the `capacity` leaves sit at
//! `capacity-1 .. 2*capacity-1`. **Every** node, internal ones included, starts at `eps`, and
//! updates add the leaf's change to all ancestors, so an internal node always equals
//! `eps + sum(leaf - eps)` over its subtree, not the plain sum. Never-added leaves keep `eps`
//! and payload 0, so sampling can return slot 0 before the buffer wraps.

/// Sum tree over `capacity` leaves with a `usize` payload per leaf.
#[derive(Debug, Clone, PartialEq)]
pub struct SumTree {
    capacity: usize,
    nodes: Vec<f64>,
    payload: Vec<usize>,
    write: usize,
    n_entries: usize,
}

impl SumTree {
    /// A tree whose nodes all hold `eps`.
    pub fn new(capacity: usize, eps: f64) -> Self {
        assert!(capacity > 0, "sum tree capacity 0");
        SumTree {
            capacity,
            nodes: vec![eps; 2 * capacity - 1],
            payload: vec![0; capacity],
            write: 0,
            n_entries: 0,
        }
    }

    /// Number of leaves.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Leaves added so far, capped at capacity.
    pub fn n_entries(&self) -> usize {
        self.n_entries
    }

    /// The root value.
    pub fn total(&self) -> f64 {
        self.nodes[0]
    }

    /// Value of node `idx` (tree index, not leaf index).
    pub fn node(&self, idx: usize) -> f64 {
        self.nodes[idx]
    }

    /// Payload of leaf number `leaf` (0-based).
    pub fn payload(&self, leaf: usize) -> usize {
        self.payload[leaf]
    }

    /// Next leaf `add` writes.
    pub fn write_pos(&self) -> usize {
        self.write
    }

    /// Writes `data` and priority `p` into the next leaf (ring order).
    pub fn add(&mut self, p: f64, data: usize) {
        let idx = self.write + self.capacity - 1;
        self.payload[self.write] = data;
        self.update(idx, p);
        self.write = (self.write + 1) % self.capacity;
        self.n_entries = (self.n_entries + 1).min(self.capacity);
    }

    /// Sets tree node `idx` (a leaf) to `p` and propagates the change to the root.
    pub fn update(&mut self, mut idx: usize, p: f64) {
        let change = p - self.nodes[idx];
        self.nodes[idx] = p;
        while idx != 0 {
            idx = (idx - 1) / 2;
            self.nodes[idx] += change;
        }
    }

    /// Descends with `s`: left if `s <= left`, else right with `s - left`.
    /// Returns (tree index, leaf value, payload).
    pub fn get(&self, mut s: f64) -> (usize, f64, usize) {
        let mut idx = 0;
        loop {
            let left = 2 * idx + 1;
            if left >= self.nodes.len() {
                break;
            }
            if s <= self.nodes[left] {
                idx = left;
            } else {
                s -= self.nodes[left];
                idx = left + 1;
            }
        }
        (idx, self.nodes[idx], self.payload[idx + 1 - self.capacity])
    }

    pub(crate) fn raw_parts(&self) -> (&[f64], &[usize], usize, usize) {
        (&self.nodes, &self.payload, self.write, self.n_entries)
    }

    pub(crate) fn from_raw(
        nodes: Vec<f64>,
        payload: Vec<usize>,
        write: usize,
        n_entries: usize,
    ) -> Option<Self> {
        let capacity = payload.len();
        (capacity > 0
            && nodes.len() == 2 * capacity - 1
            && write < capacity
            && n_entries <= capacity)
            .then_some(SumTree {
                capacity,
                nodes,
                payload,
                write,
                n_entries,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-6;

    #[test]
    fn every_node_starts_at_eps_and_internal_nodes_keep_the_offset() {
        let mut t = SumTree::new(4, EPS);
        // 7 nodes, all eps: the root is eps, not 4 eps
        assert_eq!(t.total(), EPS);
        for i in 0..7 {
            assert_eq!(t.node(i), EPS);
        }
        t.add(1.0, 10);
        t.add(2.0, 11);
        // root = eps + (1 - eps) + (2 - eps); untouched leaves count nothing extra
        assert!((t.total() - (EPS + 3.0 - 2.0 * EPS)).abs() < 1e-15);
        // node 1 covers leaves 0, 1 (tree 3, 4): eps + (1-eps) + (2-eps)
        assert!((t.node(1) - (3.0 - EPS)).abs() < 1e-15);
        assert_eq!(t.node(2), EPS);
        assert_eq!(t.n_entries(), 2);
    }

    #[test]
    fn descent_goes_left_on_equality() {
        let mut t = SumTree::new(2, EPS);
        t.add(1.0, 7);
        t.add(1.0, 8);
        assert_eq!(t.get(1.0).2, 7); // s == left value -> left
        assert_eq!(t.get(1.0 + 1e-9).2, 8);
        assert_eq!(t.get(0.0).0, 1);
    }

    #[test]
    fn ring_overwrite_and_update_propagate() {
        let mut t = SumTree::new(3, EPS);
        for k in 0..5 {
            t.add(1.0 + k as f64, 100 + k);
        }
        // leaves 0,1 overwritten by adds 3,4
        assert_eq!(t.payload(0), 103);
        assert_eq!(t.payload(1), 104);
        assert_eq!(t.payload(2), 102);
        assert_eq!(t.n_entries(), 3);
        let leaf_sum: f64 = (2..5).map(|i| t.node(i)).sum();
        // root = eps + sum(leaf - eps)
        assert!((t.total() - (EPS + leaf_sum - 3.0 * EPS)).abs() < 1e-12);
        t.update(2, 0.5);
        let leaf_sum: f64 = (2..5).map(|i| t.node(i)).sum();
        assert!((t.total() - (EPS + leaf_sum - 3.0 * EPS)).abs() < 1e-12);
    }
}
