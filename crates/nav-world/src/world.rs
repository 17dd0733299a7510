//! The ground truth merged map M = static + moving-obstacle disks (docs/original-behaviour.md §1.3,
//! 3.1), and the
//! robot's collision test on it (docs/original-behaviour.md §4.3).
//!
//! Disks are kept as per-cell coverage counters and moved by row-span differences, so a step
//! touches only the cells an obstacle enters or leaves; the grid is never cleared.

use std::sync::Arc;

use crate::costmap::{ROBOT_RADIUS_M, SPAWN_CLEARANCE_M, StaticLayer};
use crate::distance::NO_SOURCE;
use crate::grid::{Cell, GridGeometry, OccupancyGrid, occ};
use crate::inflation::collision_max_d2;
use crate::math::Vec2;

/// Radius of every moving obstacle in the paper's scenarios, metres (drawn as 14 px at 0.1 m).
pub const OBSTACLE_RADIUS_M: f64 = 1.5;

/// The merged map the lidar and the collision test see.
#[derive(Debug, Clone)]
pub struct MergedMap {
    layer: Arc<StaticLayer>,
    /// 1 on cells of M that are occupied (static obstacle, unknown, or under a disk), else 0.
    merged: Vec<u8>,
    static_obs: Vec<u8>,
    /// Number of disks covering the cell.
    cover: Vec<u16>,
    /// Current disk centre cells, one per obstacle.
    centres: Vec<Cell>,
    radius_px: usize,
    /// Half width of the disk per row offset dj = index - radius_px.
    half_width: Vec<i64>,
    robot_d2: u64,
    spawn_d2: u64,
}

impl MergedMap {
    /// A merged map without obstacles, with obstacle radius `OBSTACLE_RADIUS_M`.
    pub fn new(layer: Arc<StaticLayer>) -> Self {
        Self::with_obstacle_radius(layer, OBSTACLE_RADIUS_M)
    }

    /// A merged map whose disks have radius `int(radius_m / res)` pixels
    /// (docs/original-behaviour.md §3.1).
    pub fn with_obstacle_radius(layer: Arc<StaticLayer>, radius_m: f64) -> Self {
        let g = layer.grid.geom;
        let radius_px = g.metres_to_pixels(radius_m);
        let r = radius_px as i64;
        // scikit-image `disk`: cells with di^2 + dj^2 < r^2, strictly.
        let half_width = (-r..=r)
            .map(|dj| {
                let mut hw = -1;
                while (hw + 1) * (hw + 1) + dj * dj < r * r {
                    hw += 1;
                }
                hw
            })
            .collect();
        let static_obs: Vec<u8> = layer
            .grid
            .cells
            .iter()
            .map(|&c| (c != occ::FREE) as u8)
            .collect();
        Self {
            merged: static_obs.clone(),
            static_obs,
            cover: vec![0; g.len()],
            centres: Vec::new(),
            radius_px,
            half_width,
            robot_d2: collision_max_d2(g.resolution, ROBOT_RADIUS_M),
            spawn_d2: collision_max_d2(g.resolution, SPAWN_CLEARANCE_M),
            layer,
        }
    }

    pub fn geom(&self) -> GridGeometry {
        self.layer.grid.geom
    }

    pub fn layer(&self) -> &Arc<StaticLayer> {
        &self.layer
    }

    /// Disk radius in pixels (14 for 1.5 m at 0.1 m).
    pub fn radius_px(&self) -> usize {
        self.radius_px
    }

    /// Current disk centre cells (clipped, docs/original-behaviour.md §3.1 border-sticking QUIRK).
    pub fn centres(&self) -> &[Cell] {
        &self.centres
    }

    /// Occupancy of M at storage index `geom.idx(cell)`: 1 occupied, 0 free.
    #[inline]
    pub fn cells(&self) -> &[u8] {
        &self.merged
    }

    #[inline]
    pub fn is_occupied(&self, c: Cell) -> bool {
        self.merged[self.geom().idx(c)] != 0
    }

    /// M as an occupancy grid (static unknown cells stay unknown).
    pub fn to_occupancy_grid(&self) -> OccupancyGrid {
        let mut g = self.layer.grid.clone();
        for (k, c) in g.cells.iter_mut().enumerate() {
            if *c == occ::FREE && self.merged[k] != 0 {
                *c = occ::OCCUPIED;
            }
        }
        g
    }

    /// Places the obstacles at world positions `centres` (metres). Each disk is centred on the
    /// clipped cell of its position, so an obstacle off the map is drawn at the border (QUIRK,
    /// docs/original-behaviour.md §3.1). Only disks whose centre cell changed are repainted.
    pub fn set_obstacles(&mut self, centres: &[Vec2]) {
        let g = self.geom();
        let n = self.centres.len().max(centres.len());
        for k in 0..n {
            let old = self.centres.get(k).copied();
            let new = centres.get(k).map(|&p| g.world_to_cell(p));
            if old != new {
                self.move_disk(old, new);
            }
        }
        self.centres.clear();
        self.centres
            .extend(centres.iter().map(|&p| g.world_to_cell(p)));
    }

    /// Clipped inclusive i-span of a disk centred at `c` in absolute row `j`, if any.
    fn span(&self, c: Option<Cell>, j: i64) -> Option<(i64, i64)> {
        let c = c?;
        let r = self.radius_px as i64;
        let dj = j - c.j as i64;
        if dj.abs() > r {
            return None;
        }
        let hw = self.half_width[(dj + r) as usize];
        let lo = (c.i as i64 - hw).max(0);
        let hi = (c.i as i64 + hw).min(self.geom().width as i64 - 1);
        (lo <= hi && hw >= 0).then_some((lo, hi))
    }

    fn move_disk(&mut self, old: Option<Cell>, new: Option<Cell>) {
        let g = self.geom();
        let r = self.radius_px as i64;
        let js = [old, new].into_iter().flatten().map(|c| c.j as i64);
        let (jmin, jmax) = (
            js.clone().min().unwrap_or(0) - r,
            js.max().unwrap_or(-1) + r,
        );
        for j in jmin.max(0)..=jmax.min(g.height as i64 - 1) {
            let (a, b) = (self.span(old, j), self.span(new, j));
            for (lo, hi) in minus(a, b) {
                self.paint(j, lo, hi, false);
            }
            for (lo, hi) in minus(b, a) {
                self.paint(j, lo, hi, true);
            }
        }
    }

    fn paint(&mut self, j: i64, lo: i64, hi: i64, add: bool) {
        let base = j as usize * self.geom().width;
        for k in base + lo as usize..=base + hi as usize {
            self.cover[k] = if add {
                self.cover[k] + 1
            } else {
                self.cover[k] - 1
            };
            self.merged[k] = self.static_obs[k] | (self.cover[k] != 0) as u8;
        }
    }

    /// Squared cell distance from `c` to the nearest occupied cell of M (`NO_SOURCE` if none).
    pub fn obstacle_d2(&self, c: Cell) -> u64 {
        let mut best = self.layer.dist.d2(c) as u64;
        for &oc in &self.centres {
            best = best.min(self.disk_d2(oc, c, best));
        }
        best
    }

    /// Squared distance from `c` to the nearest painted cell of the disk at `oc`, or `bound`
    /// when it cannot be below `bound`.
    fn disk_d2(&self, oc: Cell, c: Cell, bound: u64) -> u64 {
        let r = self.radius_px as i64;
        let gap = |a: usize, b: usize| (a.abs_diff(b) as i64 - r).max(0) as u64;
        let (gi, gj) = (gap(c.i, oc.i), gap(c.j, oc.j));
        if gi * gi + gj * gj >= bound {
            return bound;
        }
        let mut best = bound;
        for j in (oc.j as i64 - r).max(0)..=(oc.j as i64 + r).min(self.geom().height as i64 - 1) {
            if let Some((lo, hi)) = self.span(Some(oc), j) {
                let ni = (c.i as i64).clamp(lo, hi);
                let (di, dj) = (
                    (ni - c.i as i64).unsigned_abs(),
                    (j - c.j as i64).unsigned_abs(),
                );
                best = best.min(di * di + dj * dj);
            }
        }
        best
    }

    /// Whether the cell of `d2` clearance `max_d2` collides: d^2 <= max_d2 to an occupied cell.
    pub fn collision_d2(&self, p: Vec2, max_d2: u64) -> bool {
        let c = self.geom().world_to_cell(p);
        let d = self.obstacle_d2(c);
        d != NO_SOURCE as u64 && d <= max_d2
    }

    /// The original's `check_collision(p, radius)` on M: the clipped cell of `p` lies within
    /// d^2 <= collision_max_d2(res, radius) of an occupied cell (robot 1.0 m: 80, spawn 1.3 m: 143).
    pub fn collision(&self, p: Vec2, radius_m: f64) -> bool {
        let max_d2 = if radius_m == ROBOT_RADIUS_M {
            self.robot_d2
        } else if radius_m == SPAWN_CLEARANCE_M {
            self.spawn_d2
        } else {
            collision_max_d2(self.geom().resolution, radius_m)
        };
        self.collision_d2(p, max_d2)
    }
}

/// Inclusive interval difference a \ b, as up to two intervals.
fn minus(a: Option<(i64, i64)>, b: Option<(i64, i64)>) -> impl Iterator<Item = (i64, i64)> {
    let parts = match (a, b) {
        (None, _) => [None, None],
        (Some(a), None) => [Some(a), None],
        (Some((a0, a1)), Some((b0, b1))) => {
            let left = (a0 <= a1.min(b0 - 1)).then_some((a0, a1.min(b0 - 1)));
            let right = (a0.max(b1 + 1) <= a1).then_some((a0.max(b1 + 1), a1));
            [left, right]
        }
    };
    parts.into_iter().flatten()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::DistanceField;
    use crate::pillars::pillar_map;
    use proptest::prelude::*;

    fn empty_layer() -> Arc<StaticLayer> {
        Arc::new(StaticLayer::new(OccupancyGrid::new_free(
            GridGeometry::floor_25m(),
        )))
    }

    #[test]
    fn disk_has_609_cells_and_clears_when_moved() {
        let mut m = MergedMap::new(empty_layer());
        assert_eq!(m.radius_px(), 14);
        m.set_obstacles(&[Vec2::new(12.5, 12.5)]);
        assert_eq!(m.cells().iter().filter(|&&c| c != 0).count(), 609);
        m.set_obstacles(&[Vec2::new(12.8, 12.25)]);
        assert_eq!(m.cells().iter().filter(|&&c| c != 0).count(), 609);
        m.set_obstacles(&[Vec2::new(12.8, 12.25), Vec2::new(12.8, 12.25)]);
        assert_eq!(m.cells().iter().filter(|&&c| c != 0).count(), 609);
        m.set_obstacles(&[]);
        assert!(m.cells().iter().all(|&c| c == 0));
    }

    #[test]
    fn off_map_obstacle_sticks_to_the_border() {
        let mut m = MergedMap::new(empty_layer());
        m.set_obstacles(&[Vec2::new(-5.0, 30.0)]);
        assert_eq!(m.centres(), &[Cell::new(0, 249)]);
        assert!(m.is_occupied(Cell::new(0, 249)) && m.is_occupied(Cell::new(13, 249)));
        assert!(!m.is_occupied(Cell::new(14, 249)));
        // A quarter disk: cells with di, dj >= 0 and di^2 + dj^2 < 196.
        let quarter = (0..15)
            .flat_map(|a| (0..15).map(move |b| a * a + b * b))
            .filter(|&d| d < 196)
            .count();
        assert_eq!(m.cells().iter().filter(|&&c| c != 0).count(), quarter);
    }

    #[test]
    fn collision_thresholds_at_nine_cells() {
        let mut g = OccupancyGrid::new_free(GridGeometry::floor_25m());
        g.set(Cell::new(100, 100), occ::OCCUPIED);
        let m = MergedMap::new(Arc::new(StaticLayer::new(g)));
        let at = |i: usize, j: usize| Vec2::new(i as f64 * 0.1 + 0.05, j as f64 * 0.1 + 0.05);
        assert!(m.collision(at(108, 100), 1.0)); // 8 cells
        assert!(!m.collision(at(109, 100), 1.0)); // exactly 9 cells is not a collision
        assert!(m.collision(at(108, 104), 1.0)); // d^2 = 80
        assert!(!m.collision(at(105, 108), 1.0)); // d^2 = 89
        assert!(m.collision(at(111, 100), 1.3)); // d^2 = 121 <= 143
        assert!(!m.collision(at(112, 100), 1.3));
        // A disk: its nearest painted cell is 13 cells from the centre along an axis.
        let mut m = MergedMap::new(empty_layer());
        m.set_obstacles(&[Vec2::new(12.05, 12.05)]);
        assert!(m.collision(at(120 + 13 + 8, 120), 1.0));
        assert!(!m.collision(at(120 + 13 + 9, 120), 1.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn incremental_disks_and_collision_match_brute_force(seed in any::<u64>(), n in 0usize..6, steps in 1usize..4) {
            let layer = Arc::new(StaticLayer::new(pillar_map(25).unwrap()));
            let mut m = MergedMap::new(layer.clone());
            let mut r = crate::rng::rng_from_u64(seed);
            let mut pos: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(crate::rng::uniform(&mut r, -2.0, 27.0), crate::rng::uniform(&mut r, -2.0, 27.0)))
                .collect();
            for _ in 0..steps {
                for p in pos.iter_mut() {
                    *p += Vec2::new(crate::rng::uniform(&mut r, -0.6, 0.6), crate::rng::uniform(&mut r, -0.6, 0.6));
                }
                let keep = crate::rng::below(&mut r, n as u64 + 1) as usize;
                m.set_obstacles(&pos[..keep]);
                // Brute-force M: static + freshly painted disks.
                let g = layer.grid.geom;
                let mut truth = layer.grid.clone();
                for p in &pos[..keep] {
                    let c = g.world_to_cell(*p);
                    for k in 0..g.len() {
                        let q = g.cell_of_idx(k);
                        let (di, dj) = (q.i.abs_diff(c.i), q.j.abs_diff(c.j));
                        if di * di + dj * dj < 196 && truth.cells[k] == occ::FREE {
                            truth.cells[k] = occ::OCCUPIED;
                        }
                    }
                }
                prop_assert_eq!(m.to_occupancy_grid(), truth.clone());
                let df = DistanceField::from_grid(&truth);
                for _ in 0..200 {
                    let p = Vec2::new(crate::rng::uniform(&mut r, -1.0, 26.0), crate::rng::uniform(&mut r, -1.0, 26.0));
                    let c = g.world_to_cell(p);
                    prop_assert_eq!(m.obstacle_d2(c), df.d2(c) as u64);
                    let d = df.d2(c) as u64;
                    prop_assert_eq!(m.collision(p, 1.0), d <= 80);
                    prop_assert_eq!(m.collision(p, 1.3), d <= 143);
                }
            }
        }
    }
}
