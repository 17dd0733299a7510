//! The planners' inflated view P = inflate(static + scan hits) (docs/original-behaviour.md §1.3
//! item 6, 1.6).
//!
//! The original rebuilds the distance transform and re-inflates the whole map at every control
//! step (about 0.2 s). Here the static part is inflated once per map (`StaticLayer`) and the
//! scan hits are applied as a change set: each dynamic hit stamps its band disk into per-cell
//! coverage counters, so a step costs a few disks instead of a full-grid transform.

use std::sync::Arc;

use crate::distance::DistanceField;
use crate::grid::{BlockedGrid, Cell, OccupancyGrid, blocked, occ};
use crate::inflation::inflation_max_d2;

/// Inflation radius of every planner: robot radius 1.0 m + inflation 0.1 m
/// (docs/original-behaviour.md §1.6).
pub const INFLATION_RADIUS_M: f64 = 1.1;
/// Robot radius of the collision test (docs/original-behaviour.md §4.3), metres.
pub const ROBOT_RADIUS_M: f64 = 1.0;
/// Start/goal clearance radius of the scenario feasibility test (docs/original-behaviour.md §2.4),
/// metres.
pub const SPAWN_CLEARANCE_M: f64 = 1.3;

/// Everything about a map that never changes during an episode: built once per map.
#[derive(Debug, Clone)]
pub struct StaticLayer {
    /// The known map (occupied and unknown cells are obstacles).
    pub grid: OccupancyGrid,
    /// Squared distance to the nearest obstacle cell of `grid`.
    pub dist: DistanceField,
    /// The static map inflated by `band_max_d2` (the original's inflated known map).
    pub inflated: BlockedGrid,
    /// Largest d^2 (cells) inside the inflation band: 120 at 0.1 m for 1.1 m.
    pub band_max_d2: u64,
}

impl StaticLayer {
    /// Static layer with the planners' inflation radius `INFLATION_RADIUS_M` (1.1 m).
    pub fn new(grid: OccupancyGrid) -> Self {
        Self::with_inflation_radius(grid, INFLATION_RADIUS_M)
    }

    /// Static layer with an inflation radius in metres (band: |sdf| <= radius,
    /// docs/original-behaviour.md §0.1).
    pub fn with_inflation_radius(grid: OccupancyGrid, radius_m: f64) -> Self {
        let dist = DistanceField::from_grid(&grid);
        let band_max_d2 = inflation_max_d2(grid.geom.resolution, radius_m);
        let inflated = inflate_with_field(&grid, &dist, band_max_d2);
        Self {
            grid,
            dist,
            inflated,
            band_max_d2,
        }
    }

    /// Whether a cell is a static obstacle (occupied or unknown).
    #[inline]
    pub fn is_obstacle_idx(&self, k: usize) -> bool {
        self.grid.cells[k] != occ::FREE
    }
}

/// Inflation read off a distance field: obstacle cells OCCUPIED, other cells with d^2 <= max BAND.
pub fn inflate_with_field(grid: &OccupancyGrid, dist: &DistanceField, max_d2: u64) -> BlockedGrid {
    let mut out = BlockedGrid::new_free(grid.geom);
    for (k, c) in out.cells.iter_mut().enumerate() {
        *c = if grid.cells[k] != occ::FREE {
            blocked::OCCUPIED
        } else if (dist.d2[k] as u64) <= max_d2 {
            blocked::BAND
        } else {
            blocked::FREE
        };
    }
    out
}

/// The planners' costmap: the static inflation plus the inflated scan hits, updated incrementally.
#[derive(Debug, Clone)]
pub struct Costmap {
    layer: Arc<StaticLayer>,
    grid: BlockedGrid,
    /// Number of current dynamic hits whose band disk covers the cell.
    cover: Vec<u16>,
    /// `blocked::OCCUPIED` on current dynamic hit cells, else 0.
    hit_state: Vec<u8>,
    /// Current dynamic hits (storage indices, sorted, unique, none on a static obstacle).
    hits: Vec<u32>,
    scratch: Vec<u32>,
    /// Band disk as rows: (dj, half width in i).
    rows: Vec<(i32, i32)>,
    /// Per row, the lanes of a `LANES`-cell window from column ci - r (r the largest half
    /// width) that the row covers: all-ones lanes, the others zero.
    row_lanes: Vec<[u16; LANES]>,
}

impl Costmap {
    /// A costmap showing only the static layer.
    pub fn new(layer: Arc<StaticLayer>) -> Self {
        let n = layer.grid.geom.len();
        let rows = disk_rows(layer.band_max_d2);
        let r = rows.iter().map(|&(_, hw)| hw).max().unwrap_or(0);
        let row_lanes = rows
            .iter()
            .map(|&(_, hw)| std::array::from_fn(|x| ((x as i32 - r).abs() <= hw) as u16 * u16::MAX))
            .collect();
        Self {
            grid: layer.inflated.clone(),
            cover: vec![0; n],
            hit_state: vec![0; n],
            hits: Vec::new(),
            scratch: Vec::new(),
            rows,
            row_lanes,
            layer,
        }
    }

    /// The static layer this costmap was built on.
    pub fn layer(&self) -> &Arc<StaticLayer> {
        &self.layer
    }

    /// The inflated planner map for the current hit set.
    pub fn grid(&self) -> &BlockedGrid {
        &self.grid
    }

    /// Replaces the scan hits with `hits` (cells of the merged map hit by the lidar). Hits on
    /// static obstacle cells add nothing; cells outside the grid are ignored. Only the change
    /// of the hit set is applied: removed hits unstamp their band disk, new hits stamp theirs.
    pub fn update(&mut self, hits: &[Cell]) {
        let g = self.layer.grid.geom;
        let mut new = std::mem::take(&mut self.scratch);
        new.clear();
        new.extend(
            hits.iter()
                .filter(|c| c.i < g.width && c.j < g.height)
                .map(|&c| g.idx(c) as u32)
                .filter(|&k| !self.layer.is_obstacle_idx(k as usize)),
        );
        new.sort_unstable();
        new.dedup();
        let old = std::mem::take(&mut self.hits);
        let (mut a, mut b) = (0, 0);
        while a < old.len() || b < new.len() {
            match (old.get(a), new.get(b)) {
                (Some(&x), Some(&y)) if x == y => {
                    a += 1;
                    b += 1;
                }
                (Some(&x), y) if y.is_none_or(|&y| x < y) => {
                    self.hit_state[x as usize] = 0;
                    self.stamp(x as usize, false);
                    a += 1;
                }
                (_, Some(&y)) => {
                    self.hit_state[y as usize] = blocked::OCCUPIED;
                    self.stamp(y as usize, true);
                    b += 1;
                }
                (_, None) => unreachable!("loop condition"),
            }
        }
        self.hits = new;
        self.scratch = old;
    }

    /// Adds (`add`) or removes one dynamic hit's band disk and refreshes every cell it touches.
    /// The last stamp touching a cell sees its final counter and hit flag, so the order of
    /// removals and additions does not matter.
    fn stamp(&mut self, k: usize, add: bool) {
        let g = self.layer.grid.geom;
        let (w, h) = (g.width as i32, g.height as i32);
        let (ci, cj) = ((k % g.width) as i32, (k / g.width) as i32);
        let stat = &self.layer.inflated.cells;
        let delta = if add { 1u16 } else { u16::MAX };
        // A disk clear of the borders (and a window that fits in the storage): every row is one
        // window from column ci - r with its own lanes, no clipping.
        let (r, rj) = (
            self.rows.iter().map(|&(_, hw)| hw).max().unwrap_or(0),
            self.rows.last().map_or(0, |&(dj, _)| dj),
        );
        let last = ((cj + rj) as usize * g.width + (ci - r).max(0) as usize) + LANES;
        if 2 * r < LANES as i32
            && ci >= r
            && ci + r < w
            && cj >= rj
            && cj + rj < h
            && last <= self.cover.len()
        {
            for (&(dj, _), lanes) in self.rows.iter().zip(&self.row_lanes) {
                let start = (cj + dj) as usize * g.width + (ci - r) as usize;
                stamp_window(
                    &mut self.cover,
                    &mut self.grid.cells,
                    stat,
                    &self.hit_state,
                    start,
                    lanes,
                    delta,
                );
            }
            return;
        }
        for &(dj, hw) in &self.rows {
            let j = cj + dj;
            if j < 0 || j >= h {
                continue;
            }
            let lo = (ci - hw).max(0) as usize;
            let hi = (ci + hw).min(w - 1) as usize;
            let start = j as usize * g.width + lo;
            let n = hi + 1 - lo;
            stamp_row(
                &mut self.cover,
                &mut self.grid.cells,
                stat,
                &self.hit_state,
                start,
                n,
                delta,
            );
        }
    }

    /// The oracle: inflate static + hits from scratch with a full distance transform.
    pub fn rebuild_from_scratch(layer: &StaticLayer, hits: &[Cell]) -> BlockedGrid {
        let g = layer.grid.geom;
        let mut m = layer.grid.clone();
        for &c in hits {
            if c.i < g.width && c.j < g.height && m.get(c) == occ::FREE {
                m.set(c, occ::OCCUPIED);
            }
        }
        let dist = DistanceField::from_grid(&m);
        inflate_with_field(&m, &dist, layer.band_max_d2)
    }
}

/// Width of the fixed windows a disk row is stamped with.
const LANES: usize = 32;

/// Adds `delta & lanes[x]` to the counter of cell `start + x` for x < LANES and refreshes the
/// outputs (unchanged where the lane is zero).
#[inline]
fn stamp_window(
    cover: &mut [u16],
    out: &mut [u8],
    st: &[u8],
    hs: &[u8],
    start: usize,
    lanes: &[u16; LANES],
    delta: u16,
) {
    let window = start..start + LANES;
    let cover: &mut [u16; LANES] = (&mut cover[window.clone()]).try_into().unwrap();
    let out: &mut [u8; LANES] = (&mut out[window.clone()]).try_into().unwrap();
    let st: &[u8; LANES] = st[window.clone()].try_into().unwrap();
    let hs: &[u8; LANES] = hs[window].try_into().unwrap();
    for x in 0..LANES {
        let c = cover[x].wrapping_add(delta & lanes[x]);
        cover[x] = c;
        out[x] = st[x].max(hs[x]).max((c != 0) as u8);
    }
}

/// Adds `delta` to the counters of cells `start..start + n` and refreshes their output.
/// Every cell's output is always max(static, hit flag, counter != 0), so a row is done as
/// one fixed window of `LANES` cells (the compiler keeps it in vector registers) whose
/// cells past `n` get a zero increment and an unchanged output.
#[inline]
fn stamp_row(
    cover: &mut [u16],
    out: &mut [u8],
    st: &[u8],
    hs: &[u8],
    start: usize,
    n: usize,
    delta: u16,
) {
    // ONES[LANES - n..][..LANES] is all-ones in its first n lanes
    const ONES: [u16; 2 * LANES] = {
        let mut m = [0; 2 * LANES];
        let mut x = 0;
        while x < LANES {
            m[x] = u16::MAX;
            x += 1;
        }
        m
    };
    if n <= LANES && start + LANES <= cover.len() {
        let lanes: &[u16; LANES] = ONES[LANES - n..2 * LANES - n].try_into().unwrap();
        stamp_window(cover, out, st, hs, start, lanes, delta);
        return;
    }
    let cells = start..start + n;
    let cover = &mut cover[cells.clone()];
    let out = &mut out[cells.clone()];
    let (st, hs) = (&st[cells.clone()], &hs[cells]);
    for x in 0..n {
        let c = cover[x].wrapping_add(delta);
        cover[x] = c;
        out[x] = st[x].max(hs[x]).max((c != 0) as u8);
    }
}

/// A disk of offsets with di^2 + dj^2 <= max_d2, as rows (dj, half width).
fn disk_rows(max_d2: u64) -> Vec<(i32, i32)> {
    let r = (max_d2 as f64).sqrt().floor() as i64;
    (-r..=r)
        .filter_map(|dj| {
            let rest = max_d2 as i64 - dj * dj;
            (rest >= 0).then(|| {
                let mut hw = (rest as f64).sqrt().floor() as i64;
                while hw * hw > rest {
                    hw -= 1;
                }
                while (hw + 1) * (hw + 1) <= rest {
                    hw += 1;
                }
                (dj as i32, hw as i32)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridGeometry;
    use crate::inflation::inflate_brute;
    use crate::pillars::pillar_map;
    use proptest::prelude::*;

    #[test]
    fn band_counts_and_fast_path_equal_brute_force() {
        for (n, band) in [(9, 14_148), (16, 18_752), (25, 19_300)] {
            let m = pillar_map(n).unwrap();
            let layer = StaticLayer::new(m.clone());
            assert_eq!(layer.band_max_d2, 120);
            assert_eq!(layer.inflated.band_count(), band, "{n} pillars");
            assert_eq!(layer.inflated, inflate_brute(&m, 120), "{n} pillars");
        }
    }

    #[test]
    fn disk_rows_match_disk_offsets() {
        for d2 in [0, 1, 2, 80, 120, 143] {
            let n: i32 = disk_rows(d2).iter().map(|&(_, hw)| 2 * hw + 1).sum();
            assert_eq!(n as usize, crate::inflation::disk_offsets(d2).len(), "{d2}");
        }
    }

    #[test]
    fn hits_on_pillars_add_nothing_and_free_hits_inflate() {
        let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
        let mut cm = Costmap::new(layer.clone());
        cm.update(&[Cell::new(30, 30)]); // inside a pillar
        assert_eq!(cm.grid(), &layer.inflated);
        cm.update(&[Cell::new(60, 60)]);
        assert_eq!(
            cm.grid().cells[layer.grid.geom.idx(Cell::new(60, 60))],
            blocked::OCCUPIED
        );
        assert_eq!(
            cm.grid().band_count(),
            18_752 + crate::inflation::disk_offsets(120).len() - 1
        );
        cm.update(&[]);
        assert_eq!(cm.grid(), &layer.inflated);
    }

    fn random_grid(w: usize, h: usize, seed: u64) -> OccupancyGrid {
        let geom = GridGeometry {
            width: w,
            height: h,
            resolution: 0.1,
            origin: crate::Vec2::ZERO,
        };
        let mut g = OccupancyGrid::new_free(geom);
        let mut r = crate::rng::rng_from_u64(seed);
        for k in 0..g.cells.len() {
            let u = crate::rng::uniform01(&mut r);
            g.cells[k] = if u < 0.01 {
                occ::UNKNOWN
            } else if u < 0.03 {
                occ::OCCUPIED
            } else {
                occ::FREE
            };
        }
        g
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn incremental_equals_rebuild(w in 5usize..60, h in 5usize..60, seed in any::<u64>(),
                                      steps in 1usize..8) {
            let layer = Arc::new(StaticLayer::new(random_grid(w, h, seed)));
            let mut cm = Costmap::new(layer.clone());
            let mut r = crate::rng::rng_from_u64(seed ^ 0x55);
            // Hit clusters that drift like obstacles: each step moves the blobs by up to a cell
            // and re-draws part of their cells.
            let mut blobs: Vec<(i64, i64)> = (0..3)
                .map(|_| (crate::rng::below(&mut r, w as u64) as i64, crate::rng::below(&mut r, h as u64) as i64))
                .collect();
            for _ in 0..steps {
                let mut hits = Vec::new();
                for b in blobs.iter_mut() {
                    b.0 += crate::rng::below(&mut r, 3) as i64 - 1;
                    b.1 += crate::rng::below(&mut r, 3) as i64 - 1;
                    for _ in 0..crate::rng::below(&mut r, 12) {
                        let i = b.0 + crate::rng::below(&mut r, 5) as i64 - 2;
                        let j = b.1 + crate::rng::below(&mut r, 5) as i64 - 2;
                        // Off-grid cells (negative wraps to huge) must be ignored.
                        hits.push(Cell::new(i as usize, j as usize));
                    }
                }
                cm.update(&hits);
                prop_assert_eq!(cm.grid(), &Costmap::rebuild_from_scratch(&layer, &hits));
            }
        }
    }
}
