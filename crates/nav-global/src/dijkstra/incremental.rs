//! Incremental repair of the Dijkstra field between plans to the same goal (Lifelong Planning A*
//! without heuristic, Koenig and Likhachev 2004), on the search's own padded layout and f32 sums.
//!
//! The field is the fixed point v(goal) = 0, v(x) = min over edges u -> x of f32(v(u) + e(u, x)),
//! HUGE for masked (non-goal) and unreachable cells. With positive edge costs that fixed point
//! is unique, so any correct algorithm yields the full search's values bit for bit: the values do
//! not depend on the order of settling. Between plans only the cells whose blocked state changed
//! (scan hits) and the cells within two cells of them (their in-edges, including the corner-cutting
//! rule's, can change) are re-examined; the repair then runs in key order until the start (or,
//! for a masked start, its unmasked neighbours) is consistent and no queued key is smaller, the
//! same early-termination guarantee as the full search: every value below the start's is exact,
//! every other one is at least the start's, which is all the descent compares.
//!
//! Invariants between calls: `rhs(x)` = min over current in-edges of `g(u) + e` (0 at the goal,
//! HUGE at masked cells); every inconsistent cell (`g != rhs`) has a heap entry with its key
//! `min(g, rhs)` (stale entries are skipped on pop); masked non-goal cells hold `g = HUGE`.

use nav_world::{BlockedGrid, Cell, GridGeometry};

use super::repair_queue::{Lane, RepairQueue};
use super::{CLOSED, CUT, Field, MASKED, OFFSETS};

/// No queued key known (not the bits of a non-negative finite key).
const NONE: u32 = u32::MAX;

/// Incremental state kept beside a [`Field`] (whose `values` are the g-values).
#[derive(Clone)]
pub(crate) struct Incremental {
    geom: Option<GridGeometry>,
    goal: usize,
    /// The blocked grid the state was last brought up to date with.
    prev: Vec<u8>,
    rhs: Vec<f32>,
    heap: RepairQueue,
    /// Per cell, the key bits of a queued, not yet popped entry (`NONE`: none known), so an
    /// identical entry is not queued twice: the copy would only pop as stale.
    queued: Vec<u32>,
    /// Scratch: cells to re-examine, and the call number that last listed each cell.
    touched: Vec<usize>,
    listed: Vec<u32>,
    epoch: u32,
}

impl Incremental {
    pub(crate) fn new() -> Self {
        Incremental {
            geom: None,
            goal: 0,
            prev: Vec::new(),
            rhs: Vec::new(),
            heap: RepairQueue::new(),
            queued: Vec::new(),
            touched: Vec::new(),
            listed: Vec::new(),
            epoch: 0,
        }
    }

    /// Brings `f` up to date for `map` and `goal`, then repairs until `stop_at` is settled (all
    /// the way with `None`). `f` must only be changed by this function between calls. A new
    /// goal or geometry runs the full search instead.
    pub(crate) fn compute(
        &mut self,
        f: &mut Field,
        map: &BlockedGrid,
        goal: Cell,
        stop_at: Option<Cell>,
    ) {
        let kg = (goal.j + 1) * (map.geom.width + 2) + goal.i + 1;
        let fresh = self.geom != Some(map.geom) || self.goal != kg || f.values.is_empty();
        if fresh {
            // the first plan to a goal: the full search's fast queues, then its settled cells
            // become consistent (g = rhs) and its open cells queued (g = HUGE, rhs = tentative)
            f.compute(map, goal, stop_at, |_, _| {});
            self.geom = Some(map.geom);
            self.goal = kg;
            self.prev.clear();
            self.prev.extend_from_slice(&map.cells);
            self.rhs.clear();
            self.rhs.resize(f.values.len(), f.huge);
            self.heap.clear();
            self.queued.clear();
            self.queued.resize(f.values.len(), NONE);
            let huge = f.huge;
            for k in 0..f.values.len() {
                let st = f.mask[k];
                let v = f.values[k];
                if st & CLOSED != 0 {
                    self.rhs[k] = v;
                } else if v < huge && k != kg {
                    self.rhs[k] = v;
                    f.values[k] = huge;
                    self.push(v, k, Lane::Heap);
                }
                f.mask[k] = st & MASKED;
            }
            // The goal is always settled at 0 (the search may stop before popping it), and the
            // search stops right after popping the last watched cell, before expanding it: offer
            // both to their successors.
            f.values[kg] = 0.0;
            self.rhs[kg] = 0.0;
            let mut expand = vec![kg];
            if let Some(s) = stop_at {
                expand.extend(self.watch(f, s));
            }
            let pw = f.pw as isize;
            for u in expand {
                for &(di, dj) in OFFSETS.iter() {
                    let x = (u as isize + di as isize + dj as isize * pw) as usize;
                    self.update_vertex(f, x, Lane::Heap, f32::NAN);
                }
            }
            return;
        }
        // Drop stale keys (a cell no longer inconsistent at that key): every later change that
        // makes a cell inconsistent queues its key again, so only skipped pops are saved.
        let (values, rhs, queued) = (&f.values, &self.rhs, &mut self.queued);
        self.heap.retain(|top| {
            let u = (top & 0xFFFF_FFFF) as usize;
            let (g, r) = (values[u], rhs[u]);
            let keep = g != r && f32::from_bits((top >> 32) as u32) == g.min(r);
            if !keep && queued[u] == (top >> 32) as u32 {
                queued[u] = NONE;
            }
            keep
        });
        self.apply_changes(f, map);
        self.repair(f, stop_at);
    }

    /// Updates masks for the cells whose blocked state changed and re-examines their surroundings.
    fn apply_changes(&mut self, f: &mut Field, map: &BlockedGrid) {
        let (w, h, pw) = (f.width, f.height, f.pw);
        self.touched.clear();
        if self.listed.len() != f.values.len() {
            self.listed = vec![0; f.values.len()];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.listed.iter_mut().for_each(|x| *x = 0);
            self.epoch = 1;
        }
        let epoch = self.epoch;
        // compare 8 cells at a time; most of the grid is unchanged between replans
        const WORD: usize = 8;
        let word = |c: &[u8]| u64::from_ne_bytes(c.try_into().expect("8-byte chunk"));
        for (ci, (olds, news)) in self
            .prev
            .chunks_mut(WORD)
            .zip(map.cells.chunks(WORD))
            .enumerate()
        {
            if olds.len() == WORD && word(olds) == word(news) {
                continue;
            }
            for (n, (old, &new)) in olds.iter_mut().zip(news).enumerate() {
                if *old == new {
                    continue;
                }
                let was = *old != nav_world::blocked::FREE;
                *old = new;
                let now = new != nav_world::blocked::FREE;
                if was == now {
                    continue;
                }
                let idx = ci * WORD + n;
                let (i, j) = (idx % w, idx / w);
                let k = (j + 1) * pw + i + 1;
                if now {
                    f.mask[k] |= MASKED;
                    if k != self.goal {
                        f.values[k] = f.huge;
                        self.rhs[k] = f.huge;
                    }
                } else {
                    f.mask[k] &= !MASKED;
                }
                for jj in j.saturating_sub(1)..(j + 2).min(h) {
                    for ii in i.saturating_sub(1)..(i + 2).min(w) {
                        let x = (jj + 1) * pw + ii + 1;
                        if self.listed[x] != epoch {
                            self.listed[x] = epoch;
                            self.touched.push(x);
                        }
                    }
                }
            }
        }
        let touched = std::mem::take(&mut self.touched);
        for &x in &touched {
            self.update_vertex(f, x, Lane::Heap, f32::NAN);
        }
        self.touched = touched;
    }

    /// Orthogonal-neighbour mask bits of `k` (up 1, right 2, down 4, left 8).
    #[inline]
    fn orth(f: &Field, k: usize) -> u8 {
        let pw = f.pw;
        (f.mask[k + pw] & MASKED)
            | (f.mask[k + 1] & MASKED) << 1
            | (f.mask[k - pw] & MASKED) << 2
            | (f.mask[k - 1] & MASKED) << 3
    }

    /// Queues cell `k` with `key` (non-negative, so its bits order as the floats).
    #[inline]
    fn push(&mut self, key: f32, k: usize, lane: Lane) {
        let bits = key.to_bits();
        if self.queued[k] == bits {
            return;
        }
        self.queued[k] = bits;
        self.heap.push(((bits as u64) << 32) | k as u64, lane);
    }

    /// Pops the smallest entry, which `peek` returned as `top`.
    #[inline]
    fn pop(&mut self, top: u64) {
        self.heap.pop();
        let u = (top & 0xFFFF_FFFF) as usize;
        if self.queued[u] == (top >> 32) as u32 {
            self.queued[u] = NONE;
        }
    }

    /// Recomputes `rhs(x)` from its in-edges and queues `x` if inconsistent.
    fn update_vertex(&mut self, f: &Field, x: usize, lane: Lane, sorted_key: f32) {
        if x == self.goal {
            return;
        }
        let huge = f.huge;
        let mut best = huge;
        if f.mask[x] & MASKED == 0 {
            // The 3 x 3 block around x as three row windows (rows j - 1, j, j + 1; columns
            // i - 1, i, i + 1): one bounds check per row instead of one per cell.
            let pw = f.pw;
            let row = |k: usize| -> ([f32; 3], [u8; 3]) {
                let v: [f32; 3] = f.values[k - 1..k + 2].try_into().expect("3 cells");
                let m: [u8; 3] = f.mask[k - 1..k + 2].try_into().expect("3 cells");
                (v, m)
            };
            let ((vd, md), (vm, mm), (vu, mu)) = (row(x - pw), row(x), row(x + pw));
            // In-neighbours x - offset in OFFSETS order. Only the goal expands while masked, and
            // every other masked cell holds HUGE, so a finite g already means "expands".
            let gs = [vd[1], vm[0], vu[1], vm[2], vd[0], vu[0], vd[2], vu[2]];
            // Corner cutting restricts the diagonals 5..7 only: the two orthogonal cells of u it
            // checks (CUT) are x's own orthogonal neighbours (in-neighbours 0..4).
            let free = |b: u8| b & MASKED == 0;
            let ok = [
                true,
                true,
                true,
                true,
                true,
                free(mu[1]) && free(mm[0]),
                free(md[1]) && free(mm[2]),
                free(mu[1]) && free(mm[2]),
            ];
            // branch-free: the same minimum as skipping the excluded in-edges
            for n in 0..8 {
                let gu = gs[n];
                let c = if gu != huge && ok[n] {
                    gu + f.edge[n]
                } else {
                    f32::INFINITY
                };
                best = if c < best { c } else { best };
            }
        }
        self.rhs[x] = best;
        let g = f.values[x];
        if g != best {
            let key = g.min(best);
            // only the sorted sequence may enter a lane: one larger key would block it
            let lane = if key == sorted_key { lane } else { Lane::Heap };
            self.push(key, x, lane);
        }
    }

    /// Watched cells: the start, or for a masked start its unmasked neighbours.
    fn watch(&self, f: &Field, start: Cell) -> Vec<usize> {
        let pw = f.pw;
        let ks = (start.j + 1) * pw + start.i + 1;
        if f.mask[ks] & MASKED == 0 || ks == self.goal {
            return vec![ks];
        }
        OFFSETS
            .iter()
            .map(|&(di, dj)| (ks as isize + di as isize + dj as isize * pw as isize) as usize)
            .filter(|&k| f.mask[k] & MASKED == 0)
            .collect()
    }

    fn repair(&mut self, f: &mut Field, stop_at: Option<Cell>) {
        let watch = stop_at.map(|s| self.watch(f, s));
        let huge = f.huge;
        let pw = f.pw as isize;
        let d: [isize; 8] = OFFSETS.map(|(di, dj)| di as isize + dj as isize * pw);
        while let Some(top) = self.heap.peek() {
            let (key, u) = (
                f32::from_bits((top >> 32) as u32),
                (top & 0xFFFF_FFFF) as usize,
            );
            let (g, rhs) = (f.values[u], self.rhs[u]);
            if g == rhs || key != g.min(rhs) {
                self.pop(top); // stale
                continue;
            }
            if let Some(w) = &watch {
                let done = w
                    .iter()
                    .all(|&k| f.values[k] == self.rhs[k] && key >= f.values[k]);
                if done {
                    return;
                }
            }
            self.pop(top);
            if g > rhs {
                // overconsistent: settle, then offer the new value to the successors
                f.values[u] = rhs;
                let orth = Self::orth(f, u);
                for n in 0..8 {
                    let s = (u as isize + d[n]) as usize;
                    if s == self.goal || f.mask[s] & MASKED != 0 || orth & CUT[n] != 0 {
                        continue;
                    }
                    let c = rhs + f.edge[n];
                    if c < self.rhs[s] {
                        self.rhs[s] = c;
                        let gs = f.values[s];
                        // c is the settled cost plus this edge: sorted per edge kind
                        if c < gs {
                            self.push(c, s, if n < 4 { Lane::Orth } else { Lane::Diag });
                        } else if gs != c {
                            self.push(gs, s, Lane::Heap);
                        }
                    }
                }
            } else {
                // Underconsistent: the old value is gone. rhs(u) does not depend on g(u), so it
                // stands; a successor's rhs can only change if u supported it (old g(u) + e is
                // its minimum), so only those are re-derived: the same rhs values as re-deriving
                // all eight, without their duplicate queue entries.
                f.values[u] = huge;
                if rhs != huge {
                    self.push(rhs, u, Lane::Heap);
                }
                let orth = Self::orth(f, u);
                for n in 0..8 {
                    let s = (u as isize + d[n]) as usize;
                    if f.mask[s] & MASKED != 0 || s == self.goal || orth & CUT[n] != 0 {
                        continue;
                    }
                    let via_u = g + f.edge[n];
                    if self.rhs[s] == via_u {
                        // its key is mostly its old value g + edge: sorted per edge kind
                        let lane = if n < 4 { Lane::Orth } else { Lane::Diag };
                        self.update_vertex(f, s, lane, via_u);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::random_map;
    use nav_world::blocked;
    use nav_world::rng::{self, below};

    fn full(map: &BlockedGrid, goal: Cell) -> Field {
        let mut f = Field::new();
        f.compute(map, goal, None, |_, _| {});
        f
    }

    /// Random edits of a map: blobs of band cells appear, blobs disappear, single cells flip.
    fn edit(map: &mut BlockedGrid, rng: &mut nav_world::rng::SimRng) {
        let (w, h) = (map.geom.width, map.geom.height);
        for _ in 0..1 + below(rng, 4) {
            let (ci, cj) = (below(rng, w as u64) as usize, below(rng, h as u64) as usize);
            let r = below(rng, 4) as usize;
            let v = [blocked::FREE, blocked::BAND, blocked::OCCUPIED][below(rng, 3) as usize];
            for j in cj.saturating_sub(r)..(cj + r + 1).min(h) {
                for i in ci.saturating_sub(r)..(ci + r + 1).min(w) {
                    map.cells[j * w + i] = v;
                }
            }
        }
    }

    #[test]
    fn incremental_equals_full_search_field_and_path() {
        let mut rng = rng::stream_rng(3, 903);
        let mut checked = 0;
        for m in 0..10u64 {
            let mut map = random_map(40, 30, [30, 120, 250][m as usize % 3], 200 + m);
            let g = map.geom;
            let pick = |rng: &mut nav_world::rng::SimRng| {
                g.cell_of_idx(below(rng, g.len() as u64) as usize)
            };
            let mut goal = pick(&mut rng);
            let (mut early_f, mut early) = (Field::new(), Incremental::new());
            let (mut all_f, mut all) = (Field::new(), Incremental::new());
            for step in 0..40 {
                if step % 13 == 12 {
                    goal = pick(&mut rng); // a new goal restarts from scratch
                }
                let start = pick(&mut rng);
                let want = full(&map, goal);
                all.compute(&mut all_f, &map, goal, None);
                for k in 0..g.len() {
                    let c = g.cell_of_idx(k);
                    assert_eq!(
                        all_f.value(c.i, c.j).to_bits(),
                        want.value(c.i, c.j).to_bits(),
                        "map {m} step {step} cell {c:?}"
                    );
                }
                early.compute(&mut early_f, &map, goal, Some(start));
                // what the early stop guarantees: exact values below the start's, or for a
                // masked start below its largest unmasked neighbour's
                let free = |c: Cell| map.cells[g.idx(c)] == blocked::FREE;
                let vs = if free(start) || start == goal {
                    want.value(start.i, start.j)
                } else {
                    OFFSETS
                        .iter()
                        .filter_map(|&(di, dj)| {
                            let (i, j) = (start.i as i64 + di, start.j as i64 + dj);
                            (i >= 0 && j >= 0 && i < 40 && j < 30)
                                .then(|| Cell::new(i as usize, j as usize))
                        })
                        .filter(|&c| free(c))
                        .map(|c| want.value(c.i, c.j))
                        .fold(0.0f32, f32::max)
                };
                for k in 0..g.len() {
                    let c = g.cell_of_idx(k);
                    let (a, b) = (want.value(c.i, c.j), early_f.value(c.i, c.j));
                    if map.cells[k] == blocked::FREE && a < vs {
                        assert_eq!(a, b, "map {m} step {step} cell {c:?}");
                    } else {
                        assert!(
                            a == b || (a >= vs && b >= vs),
                            "map {m} step {step} {c:?} {a} {b} start {vs}"
                        );
                    }
                }
                for sticky in [true, false] {
                    let pw = want.descend(start, sticky, &mut rng::stream_rng(step, 1));
                    let pe = early_f.descend(start, sticky, &mut rng::stream_rng(step, 1));
                    assert_eq!(pw, pe, "map {m} step {step} {start:?} -> {goal:?}");
                    checked += pw.len();
                }
                edit(&mut map, &mut rng);
                if step % 7 == 3 {
                    // the goal's own cell changes too
                    let kg = g.idx(goal);
                    map.cells[kg] = if map.cells[kg] == blocked::FREE {
                        blocked::BAND
                    } else {
                        blocked::FREE
                    };
                }
            }
        }
        assert!(checked > 3000, "too few path cells: {checked}");
    }
}
