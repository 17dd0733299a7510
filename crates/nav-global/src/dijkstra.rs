//! Grid Dijkstra with steepest-descent path extraction, as the original planner
//! (docs/original-behaviour.md §6.1).
//!
//! The field is computed from the goal over the 8-connected grid in float32 (costs 0.1 and
//! 0.1 * sqrt 2 m, accumulated in f32, because the descent ties on exact f32 equality). The path
//! is then read by steepest descent from the start, with the original's sticky diagonal flags.
//!
//! Speed: flat padded arrays reused across calls, two sorted FIFO queues of packed
//! `(f32 bits, i, j)` keys that pop in the original heap's order, and early termination once
//! the start cell is settled. Early termination is exact: every cell whose final value is below the start's is settled by then, and every
//! unsettled cell holds a value >= the start's, so the descent (which only compares neighbour
//! values with the current, smaller, value and checks signs) sees the same comparisons
//! (`early_termination_matches_full_field` checks this on random maps).

use nav_world::{BlockedGrid, Cell, GridGeometry, Vec2};
use serde::{Deserialize, Serialize};

use crate::planner::{GlobalPlanner, Plan};
use crate::tie_break::{TieBreak, TiePick};

mod incremental;
mod repair_queue;
use incremental::Incremental;

const MASKED: u8 = 1;
const CLOSED: u8 = 2;
const WATCH: u8 = 4;
/// Orthogonal-mask bits (up 1, right 2, down 4, left 8) that cut each neighbour
/// (docs/original-behaviour.md §6.1).
const CUT: [u8; 8] = [0, 0, 0, 0, 0, 2 | 4, 8 | 1, 8 | 4];
/// Change of the packed tie field (0xFFFF - i) << 16 | (0xFFFF - j) for each offset.
const TIE_DELTA: [i64; 8] = {
    let mut t = [0i64; 8];
    let mut n = 0;
    while n < 8 {
        t[n] = (OFFSETS[n].0 << 16) + OFFSETS[n].1;
        n += 1;
    }
    t
};

/// Neighbour offsets (di, dj) in the original's order: up, right, down, left, then the diagonals
/// ru, rd, lu, ld. The descent's flag logic depends on this order.
pub(crate) const OFFSETS: [(i64, i64); 8] = [
    (0, 1),
    (1, 0),
    (0, -1),
    (-1, 0),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// Options of [`Dijkstra`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DijkstraConfig {
    /// Keep the descent's four "blocked direction" flags for the whole path extraction instead
    /// of resetting them at every cell. Default `true`: the original's **QUIRK** (sticky flags),
    /// which turns paths into 4-connected staircases after the first turn. `false` resets the
    /// flags at every cell, so the descent takes diagonal steps wherever the field allows.
    pub sticky_flags: bool,
}

impl Default for DijkstraConfig {
    fn default() -> Self {
        Self { sticky_flags: true }
    }
}

/// The original's never-reached value, 100 * width * height (6.25e6 on 250 x 250).
pub(crate) fn huge(geom: &GridGeometry) -> f32 {
    (100 * geom.width * geom.height) as f32
}

/// A distance field on the padded layout (one masked cell of padding on each side).
#[derive(Clone)]
pub(crate) struct Field {
    width: usize,
    height: usize,
    /// Padded width.
    pw: usize,
    huge: f32,
    /// Cell state bits: `MASKED` (band, occupied or padding), `CLOSED` (settled), `WATCH`
    /// (settling it may end the search). One array keeps the inner loop on one cache line set.
    mask: Vec<u8>,
    values: Vec<f32>,
    /// Pushes through orthogonal / diagonal edges (each sorted), and the equal-cost group.
    q_orth: Vec<u64>,
    q_diag: Vec<u64>,
    group: Vec<u64>,
    edge: [f32; 8],
}

impl Field {
    pub(crate) fn new() -> Self {
        Self {
            width: 0,
            height: 0,
            pw: 0,
            huge: 0.0,
            mask: Vec::new(),
            values: Vec::new(),
            q_orth: Vec::new(),
            q_diag: Vec::new(),
            group: Vec::new(),
            edge: [0.0; 8],
        }
    }

    #[inline]
    fn pidx(&self, i: usize, j: usize) -> usize {
        (j + 1) * self.pw + i + 1
    }

    /// Field value of an (unpadded) cell.
    #[inline]
    pub(crate) fn value(&self, i: usize, j: usize) -> f32 {
        self.values[self.pidx(i, j)]
    }

    fn load(&mut self, map: &BlockedGrid) {
        let g = map.geom;
        let (w, h) = (g.width, g.height);
        assert!(
            w < 0xFFFF && h < 0xFFFF,
            "grid too large for the packed heap key"
        );
        self.width = w;
        self.height = h;
        self.pw = w + 2;
        let plen = (w + 2) * (h + 2);
        self.huge = huge(&g);
        self.mask.clear();
        self.mask.resize(plen, 1);
        for j in 0..h {
            let row = &map.cells[j * w..(j + 1) * w];
            let base = (j + 1) * self.pw + 1;
            for (m, &c) in self.mask[base..base + w].iter_mut().zip(row) {
                *m = (c != nav_world::blocked::FREE) as u8;
            }
        }
        self.values.clear();
        self.values.resize(plen, self.huge);
        // The original: kEdgeLength = 1.0 * res (f32) times f32(sqrt(di^2 + dj^2)).
        let res = g.resolution;
        let s2 = (2.0f64).sqrt() as f32;
        for (n, &(di, dj)) in OFFSETS.iter().enumerate() {
            self.edge[n] = if di != 0 && dj != 0 {
                res * s2
            } else {
                res * 1.0
            };
        }
    }

    /// Heap key: cost bits (non-negative f32 bits order as the floats), then larger i, then
    /// larger j first, as the original's max-heap on (-cost, (i, j)).
    #[inline]
    fn key(cost: f32, i: usize, j: usize) -> u64 {
        ((cost.to_bits() as u64) << 32) | (((0xFFFF - i) as u64) << 16) | (0xFFFF - j) as u64
    }

    #[inline]
    fn unkey(key: u64) -> (usize, usize) {
        (
            0xFFFF - ((key >> 16) & 0xFFFF) as usize,
            0xFFFF - (key & 0xFFFF) as usize,
        )
    }

    /// Computes the field from `goal`. With `stop_at = Some(start)` the search stops as soon as
    /// the start is settled (or, for a masked start, once all its unmasked neighbours are).
    /// `on_pop` sees every settled cell in order (tests only).
    pub(crate) fn compute(
        &mut self,
        map: &BlockedGrid,
        goal: Cell,
        stop_at: Option<Cell>,
        mut on_pop: impl FnMut(usize, usize),
    ) {
        self.load(map);
        let pw = self.pw as isize;
        let d: [isize; 8] = OFFSETS.map(|(di, dj)| di as isize + dj as isize * pw);
        let huge = self.huge;
        let edge = self.edge;
        // What settles the search early: the start itself, or for a masked start (never
        // opened) its unmasked neighbours, whose values the descent's first step compares.
        let mut watch: Vec<usize> = Vec::new();
        if let Some(s) = stop_at {
            let ks = self.pidx(s.i, s.j);
            if self.mask[ks] & MASKED == 0 || s == goal {
                watch.push(ks);
            } else {
                watch.extend(
                    d.iter()
                        .map(|&o| (ks as isize + o) as usize)
                        .filter(|&k| self.mask[k] & MASKED == 0),
                );
            }
        }
        let mut pending = watch.len();
        let kg = self.pidx(goal.i, goal.j);
        self.values[kg] = 0.0;
        if stop_at.is_some() && watch.is_empty() {
            // A masked start with only masked neighbours: the descent reads HUGE (or the goal's
            // 0) around it whatever the rest of the field holds.
            return;
        }
        for &k in &watch {
            self.mask[k] |= WATCH;
        }
        // Two FIFO queues replace the heap: all pushes through orthogonal (diagonal) edges add
        // the same constant to non-decreasing popped costs, so each queue stays sorted. Entries
        // of equal cost are popped as one group sorted by the packed key, which is exactly the
        // original heap's order (equal-cost entries cannot be pushed while a group is processed,
        // since edge costs are positive).
        let (mut qa, mut qd) = (
            std::mem::take(&mut self.q_orth),
            std::mem::take(&mut self.q_diag),
        );
        let mut group = std::mem::take(&mut self.group);
        qa.clear();
        qd.clear();
        qa.push(Self::key(0.0, goal.i, goal.j));
        let (mut ha, mut hd) = (0usize, 0usize);
        // Plain slices and locals: through `self` the compiler reloads every Vec's pointer and
        // length after each store into the grids.
        let pwu = self.pw;
        let mask: &mut [u8] = &mut self.mask;
        let values: &mut [f32] = &mut self.values;
        'search: loop {
            let c = match (qa.get(ha), qd.get(hd)) {
                (None, None) => break,
                (Some(&a), None) => a >> 32,
                (None, Some(&b)) => b >> 32,
                (Some(&a), Some(&b)) => (a >> 32).min(b >> 32),
            };
            group.clear();
            while ha < qa.len() && qa[ha] >> 32 == c {
                group.push(qa[ha]);
                ha += 1;
            }
            while hd < qd.len() && qd[hd] >> 32 == c {
                group.push(qd[hd]);
                hd += 1;
            }
            // Groups are tiny (mostly 1, 2 or 4 entries on a pillar floor).
            if group.len() > 16 {
                group.sort_unstable();
            } else {
                insertion_sort(&mut group);
            }
            for &key in &group {
                let (i, j) = Self::unkey(key);
                let k = (j + 1) * pwu + i + 1;
                let st = mask[k];
                if st & CLOSED != 0 {
                    continue; // a stale duplicate
                }
                mask[k] = st | CLOSED;
                on_pop(i, j);
                if st & WATCH != 0 {
                    pending -= 1;
                    if pending == 0 {
                        break 'search;
                    }
                }
                let cv = values[k];
                // Orthogonal neighbours' masks as bits: up 1, right 2, down 4, left 8.
                let orth = (mask[k + pwu] & MASKED)
                    | (mask[k + 1] & MASKED) << 1
                    | (mask[k - pwu] & MASKED) << 2
                    | (mask[k - 1] & MASKED) << 3;
                let tie = key & 0xFFFF_FFFF;
                for n in 0..8 {
                    let nb = (k as isize + d[n]) as usize;
                    // Masked cells are never opened. QUIRK (corner cutting): diagonals 5..7 need
                    // their orthogonal neighbours free; (+1,+1), n = 4, is never checked.
                    if mask[nb] & (MASKED | CLOSED) != 0 || orth & CUT[n] != 0 {
                        continue;
                    }
                    let new = cv + edge[n];
                    let old = values[nb];
                    if new < old || old == huge {
                        values[nb] = new;
                        // Larger i or j means a smaller tie field: subtract the offset.
                        let nkey =
                            ((new.to_bits() as u64) << 32) | (tie as i64 - TIE_DELTA[n]) as u64;
                        if n < 4 { qa.push(nkey) } else { qd.push(nkey) }
                    }
                }
            }
        }
        self.q_orth = qa;
        self.q_diag = qd;
        self.group = group;
    }

    /// Steepest descent from `start` (docs/original-behaviour.md §6.1). Returns the visited cells,
    /// start first.
    pub(crate) fn descend(
        &self,
        start: Cell,
        sticky_flags: bool,
        rng: &mut impl TiePick,
    ) -> Vec<Cell> {
        let (w, h) = (self.width as i64, self.height as i64);
        let olen: [f32; 8] = OFFSETS.map(|(di, dj)| (((di * di + dj * dj) as f64).sqrt()) as f32);
        let mut path = vec![start];
        let mut cur = start;
        let mut flags = [false; 4];
        let mut deltas = [0f32; 8];
        let mut ties = [0usize; 8];
        loop {
            if !sticky_flags {
                flags = [false; 4];
            }
            let cc = self.value(cur.i, cur.j);
            let mut best = 0f32;
            for (n, &(di, dj)) in OFFSETS.iter().enumerate() {
                let (ni, nj) = (cur.i as i64 + di, cur.j as i64 + dj);
                let mut delta = 0f32;
                if ni >= 0 && ni < w && nj >= 0 && nj < h {
                    delta = self.value(ni as usize, nj as usize) - cc;
                    if n < 4 && delta >= 0.0 {
                        flags[n] = true;
                    }
                    // Diagonals 5..7 are forbidden by any matching flag, set here or (QUIRK,
                    // sticky) at any earlier cell; (+1,+1) is exempt.
                    if n > 4
                        && ((dj > 0 && flags[0])
                            || (di > 0 && flags[1])
                            || (dj < 0 && flags[2])
                            || (di < 0 && flags[3]))
                    {
                        delta = 0.0;
                    }
                }
                delta /= olen[n];
                deltas[n] = delta;
                if delta < best {
                    best = delta;
                }
            }
            if best >= 0.0 {
                return path; // a local minimum: the goal, or a trapped start
            }
            let mut nt = 0;
            for n in 0..8 {
                if deltas[n] == best {
                    ties[nt] = n;
                    nt += 1;
                }
            }
            let pick = if nt > 1 { ties[rng.pick(nt)] } else { ties[0] };
            let (di, dj) = OFFSETS[pick];
            cur = Cell::new((cur.i as i64 + di) as usize, (cur.j as i64 + dj) as usize);
            path.push(cur);
        }
    }
}

/// Sorts a short slice ascending (keys are unique, so stability does not matter).
#[inline]
fn insertion_sort(v: &mut [u64]) {
    for a in 1..v.len() {
        let x = v[a];
        let mut b = a;
        while b > 0 && v[b - 1] > x {
            v[b] = v[b - 1];
            b -= 1;
        }
        v[b] = x;
    }
}

/// The original's grid Dijkstra planner (docs/original-behaviour.md §6.1).
///
/// Goal and start are the clipped cells of the given points. The path is the list of visited
/// cell centres, start first; it has one point (a failure) when the start is the goal or the
/// descent is trapped (e.g. a start more than one cell deep in the inflation band).
#[derive(Clone)]
pub struct Dijkstra {
    opts: DijkstraConfig,
    rng: TieBreak,
    field: Field,
    /// Repairs `field` between plans to the same goal (same values as a full search).
    incremental: Incremental,
    last_cells: Vec<Cell>,
}

impl Dijkstra {
    /// A planner whose tie-breaking stream is `(seed, stream::DIJKSTRA_TIES)`.
    pub fn new(opts: DijkstraConfig, seed: u64) -> Self {
        Self {
            opts,
            rng: TieBreak::chacha(seed),
            field: Field::new(),
            incremental: Incremental::new(),
            last_cells: Vec::new(),
        }
    }

    pub fn options(&self) -> &DijkstraConfig {
        &self.opts
    }

    /// The cells of the last plan, start first.
    pub fn last_cells(&self) -> &[Cell] {
        &self.last_cells
    }
}

impl GlobalPlanner for Dijkstra {
    fn plan(&mut self, map: &BlockedGrid, start: Vec2, goal: Vec2) -> Plan {
        let g = map.geom;
        let (s, t) = (g.world_to_cell(start), g.world_to_cell(goal));
        self.incremental.compute(&mut self.field, map, t, Some(s));
        self.last_cells = self.field.descend(s, self.opts.sticky_flags, &mut self.rng);
        Plan {
            path: self.last_cells.iter().map(|&c| g.cell_center(c)).collect(),
        }
    }

    fn reseed(&mut self, seed: u64) {
        self.rng = TieBreak::chacha(seed);
    }

    fn reseed_numpy(&mut self, seed: u64) {
        self.rng = TieBreak::numpy(seed);
    }

    fn numpy_tie_words(&self) -> Option<u64> {
        self.rng.legacy_words()
    }

    fn skip_numpy_ties(&mut self, words: u64) {
        self.rng.skip_legacy(words);
    }

    fn name(&self) -> &'static str {
        "dijkstra"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{ascii_map, random_map};
    use nav_world::rng;
    use nav_world::{inflate_brute, pillar_map};

    /// Textbook Dijkstra over the same directed edges (linear-scan minimum, f32 sums).
    fn textbook(map: &BlockedGrid, goal: Cell) -> Vec<f32> {
        let g = map.geom;
        let (w, h) = (g.width as i64, g.height as i64);
        let huge = huge(&g);
        let res = g.resolution;
        let e = [res, res, res, res].map(|x| x * 1.0);
        let ed = res * (2.0f64.sqrt() as f32);
        let blocked = |i: i64, j: i64| map.is_blocked(Cell::new(i as usize, j as usize));
        let mut val = vec![huge; g.len()];
        let mut done = vec![false; g.len()];
        val[g.idx(goal)] = 0.0;
        loop {
            let mut best: Option<usize> = None;
            for k in 0..g.len() {
                if !done[k] && val[k] < huge && best.is_none_or(|b| val[k] < val[b]) {
                    best = Some(k);
                }
            }
            let Some(k) = best else { break };
            done[k] = true;
            let c = g.cell_of_idx(k);
            let (i, j) = (c.i as i64, c.j as i64);
            let free = |di: i64, dj: i64| {
                let (a, b) = (i + di, j + dj);
                a >= 0 && b >= 0 && a < w && b < h && !blocked(a, b)
            };
            for (n, &(di, dj)) in OFFSETS.iter().enumerate() {
                if !free(di, dj) {
                    continue;
                }
                // Diagonals other than (+1,+1) need both orthogonal neighbours free.
                if n >= 5 && !(free(di, 0) && free(0, dj)) {
                    continue;
                }
                let nb = g.idx(Cell::new((i + di) as usize, (j + dj) as usize));
                let cost = val[k] + if n < 4 { e[n] } else { ed };
                if cost < val[nb] {
                    val[nb] = cost;
                }
            }
        }
        val
    }

    fn full_field(map: &BlockedGrid, goal: Cell) -> Field {
        let mut f = Field::new();
        f.compute(map, goal, None, |_, _| {});
        f
    }

    #[test]
    fn field_matches_textbook_dijkstra() {
        let ascii = [
            "
            ..........
            ..####....
            ..#..#.o..
            ..#..#.o..
            .....#....
            ..oo.##...
            ..........",
            "
            .#.
            #.#
            .#.",
            "
            ....o.....
            ...o.o....
            ..o...o...
            ...o.o....
            ....o.....",
        ];
        let mut maps: Vec<BlockedGrid> = ascii.iter().map(|s| ascii_map(s)).collect();
        for s in 0..6 {
            maps.push(random_map(17, 13, 250, s));
        }
        for (mi, map) in maps.iter().enumerate() {
            let g = map.geom;
            for k in (0..g.len()).step_by(5) {
                let goal = g.cell_of_idx(k);
                let want = textbook(map, goal);
                let f = full_field(map, goal);
                for kk in 0..g.len() {
                    let c = g.cell_of_idx(kk);
                    assert_eq!(
                        f.value(c.i, c.j),
                        want[kk],
                        "map {mi} goal {goal:?} cell {c:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn pops_follow_the_original_heap_order() {
        let map = random_map(30, 20, 200, 9);
        let mut f = Field::new();
        let mut pops = Vec::new();
        f.compute(&map, Cell::new(15, 10), None, |i, j| pops.push((i, j)));
        assert!(pops.len() > 300);
        for w in pops.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (va, vb) = (f.value(a.0, a.1), f.value(b.0, b.1));
            // Smaller cost first; among equal costs larger i, then larger j.
            assert!(
                va < vb || (va == vb && (a.0, a.1) > (b.0, b.1)),
                "{a:?} {va} then {b:?} {vb}"
            );
        }
    }

    #[test]
    fn insertion_sort_equals_sort() {
        let mut rng = rng::stream_rng(8, 902);
        for len in 0..40 {
            let mut v: Vec<u64> = (0..len).map(|_| rng::below(&mut rng, 50)).collect();
            let mut want = v.clone();
            want.sort_unstable();
            insertion_sort(&mut v);
            assert_eq!(v, want, "len {len}");
        }
    }

    #[test]
    fn quirk_corner_cutting_skips_diagonals_5_to_7_only() {
        // Goal at the centre, its right neighbour masked: (+1,-1) is skipped, (+1,+1) is not.
        let map = ascii_map(
            "
            ...
            ..o
            ...",
        );
        let f = full_field(&map, Cell::new(1, 1));
        let (a, d) = (0.1f32, 0.1f32 * (2.0f64.sqrt() as f32));
        assert_eq!(f.value(2, 2), d, "(+1,+1) is never checked");
        assert_eq!(
            f.value(2, 0),
            a + a,
            "(+1,-1) is cut: reached through (1,0)"
        );
        assert_eq!(f.value(2, 1), huge(&map.geom), "masked cells keep HUGE");
    }

    #[test]
    fn masked_goal_still_expands_its_neighbours() {
        let map = ascii_map(
            "
            .....
            ..o..
            .....",
        );
        let mut p = Dijkstra::new(DijkstraConfig::default(), 0);
        let plan = p.plan(&map, Vec2::new(0.05, 0.05), Vec2::new(0.25, 0.15));
        assert_eq!(p.last_cells().last(), Some(&Cell::new(2, 1)));
        assert!(plan.success());
        // Start == goal: one point, a failure.
        assert_eq!(
            p.plan(&map, Vec2::new(0.05, 0.05), Vec2::new(0.05, 0.05))
                .path
                .len(),
            1
        );
    }

    #[test]
    fn early_termination_matches_full_field() {
        let mut rng = rng::stream_rng(5, 901);
        let mut checked = 0;
        for m in 0..12 {
            let map = random_map(40, 30, [50, 150, 300][m % 3], 100 + m as u64);
            let g = map.geom;
            for _ in 0..25 {
                let goal = g.cell_of_idx(rng::below(&mut rng, g.len() as u64) as usize);
                let start = g.cell_of_idx(rng::below(&mut rng, g.len() as u64) as usize);
                let full = full_field(&map, goal);
                let mut early = Field::new();
                early.compute(&map, goal, Some(start), |_, _| {});
                for sticky in [true, false] {
                    let pf = full.descend(start, sticky, &mut rng::stream_rng(m as u64, 1));
                    let pe = early.descend(start, sticky, &mut rng::stream_rng(m as u64, 1));
                    assert_eq!(pf, pe, "map {m} {start:?} -> {goal:?}");
                    // Every value the descent compares: equal, or both on the same side (>= 0).
                    for c in &pf {
                        let (vf, ve) = (full.value(c.i, c.j), early.value(c.i, c.j));
                        assert_eq!(vf, ve);
                        for &(di, dj) in &OFFSETS {
                            let (i, j) = (c.i as i64 + di, c.j as i64 + dj);
                            if i < 0 || j < 0 || i >= 40 || j >= 30 {
                                continue;
                            }
                            let (nf, ne) = (
                                full.value(i as usize, j as usize),
                                early.value(i as usize, j as usize),
                            );
                            assert!(
                                nf == ne || (nf - vf >= 0.0 && ne - ve >= 0.0),
                                "{c:?} ({i},{j}) {nf} {ne}"
                            );
                        }
                    }
                    checked += pf.len();
                }
            }
        }
        assert!(checked > 2000, "too few path cells checked: {checked}");
    }

    #[test]
    fn quirk_sticky_flags_make_staircases() {
        // A wall under the top row from i = 15 to the right edge. The start (27, 15) sits on it:
        // its masked down neighbour sets the down flag at the first cell. The path runs left to
        // i = 14, then towards the goal (0, 0) along the diagonal, where (-1,-1) is the steepest
        // step. Sticky flags keep (-1,-1) forbidden: a 4-connected staircase instead.
        let mut rows = vec![
            ".".repeat(29),
            format!("{}{}", ".".repeat(15), "o".repeat(14)),
        ];
        rows.extend((0..14).map(|_| ".".repeat(29)));
        let map = ascii_map(&rows.join("\n"));
        let (start, goal) = (Vec2::new(2.75, 1.55), Vec2::new(0.05, 0.05));
        let steps = |cells: &[Cell]| -> Vec<(i64, i64)> {
            cells
                .windows(2)
                .map(|w| (w[1].i as i64 - w[0].i as i64, w[1].j as i64 - w[0].j as i64))
                .collect()
        };
        let diag = |s: &[(i64, i64)]| s.iter().filter(|d| **d == (-1, -1)).count();
        for seed in 0..5 {
            let mut sticky = Dijkstra::new(DijkstraConfig { sticky_flags: true }, seed);
            let mut reset = Dijkstra::new(
                DijkstraConfig {
                    sticky_flags: false,
                },
                seed,
            );
            let ps = sticky.plan(&map, start, goal);
            let pr = reset.plan(&map, start, goal);
            assert!(ps.success() && pr.success());
            let (ss, sr) = (steps(sticky.last_cells()), steps(reset.last_cells()));
            assert_eq!(diag(&ss), 0, "{ss:?}");
            assert!(ss.iter().all(|d| *d == (-1, 0) || *d == (0, -1)), "{ss:?}");
            assert_eq!(ss.len(), 27 + 15);
            assert!(diag(&sr) >= 13, "{sr:?}");
            assert_eq!(sticky.last_cells().last(), Some(&Cell::new(0, 0)));
            assert_eq!(reset.last_cells().last(), Some(&Cell::new(0, 0)));
        }
    }

    #[test]
    fn band_start_fails_at_convex_corners_of_the_16_pillar_band() {
        // docs/original-behaviour.md §6.1: goal (12.4, 12.4) on the bare 16-pillar map; of the 2
        // 560 band cells with a
        // finite neighbour, the 240 whose only finite neighbours are diagonals 5..7 fail.
        let map = inflate_brute(&pillar_map(16).unwrap(), 120);
        let g = map.geom;
        let goal = g.world_to_cell(Vec2::new(12.4, 12.4));
        let f = full_field(&map, goal);
        let hu = huge(&g);
        let mut rng = rng::stream_rng(0, 1);
        let (mut touching, mut failing) = (0, 0);
        for k in 0..g.len() {
            let c = g.cell_of_idx(k);
            if map.cells[k] != nav_world::blocked::BAND {
                continue;
            }
            let finite = OFFSETS.iter().any(|&(di, dj)| {
                let (i, j) = (c.i as i64 + di, c.j as i64 + dj);
                i >= 0 && j >= 0 && i < 250 && j < 250 && f.value(i as usize, j as usize) < hu
            });
            if !finite {
                continue;
            }
            touching += 1;
            if f.descend(c, true, &mut rng).len() == 1 {
                failing += 1;
            }
        }
        assert_eq!((touching, failing), (2560, 240));
    }
}
