//! Grid geometry and the two grids every layer speaks: occupancy and "blocked" (band or occupied).
//!
//! Index convention of the original (pymap2d): a cell is (i, j) with **i along x** and **j along
//! y**. Storage is row-major in j (`idx = j * width + i`), which is also ROS's OccupancyGrid order.

use crate::math::Vec2;

/// A cell index (i along x, j along y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Cell {
    pub i: usize,
    pub j: usize,
}

impl Cell {
    pub const fn new(i: usize, j: usize) -> Self {
        Self { i, j }
    }
}

/// Size, resolution and origin of a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Metres per cell, stored as float32 as the original does (0.1 reads back as 0.10000000149).
    pub resolution: f32,
    /// World position of the lower-left corner of cell (0, 0), metres.
    pub origin: Vec2,
}

impl GridGeometry {
    /// The original's 250 x 250 floor of 0.1 m cells at the origin.
    pub const fn floor_25m() -> Self {
        Self {
            width: 250,
            height: 250,
            resolution: 0.1,
            origin: Vec2::ZERO,
        }
    }

    /// Resolution as the double the original reads back (0.10000000149011612 for 0.1).
    pub fn res(&self) -> f64 {
        self.resolution as f64
    }

    pub fn len(&self) -> usize {
        self.width * self.height
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn idx(&self, c: Cell) -> usize {
        c.j * self.width + c.i
    }

    pub fn cell_of_idx(&self, idx: usize) -> Cell {
        Cell::new(idx % self.width, idx / self.width)
    }

    /// Float cell coordinates (x - ox) / res in float32, not truncated, not clipped.
    pub fn world_to_cell_f32(&self, p: Vec2) -> (f32, f32) {
        let fi = (p.x as f32 - self.origin.x as f32) / self.resolution;
        let fj = (p.y as f32 - self.origin.y as f32) / self.resolution;
        (fi, fj)
    }

    /// World -> cell as pymap2d: trunc toward zero in float32, then clip to the grid.
    pub fn world_to_cell(&self, p: Vec2) -> Cell {
        let (fi, fj) = self.world_to_cell_f32(p);
        Cell::new(clip_index(fi, self.width), clip_index(fj, self.height))
    }

    /// World -> cell without clipping; `None` outside the grid.
    pub fn world_to_cell_checked(&self, p: Vec2) -> Option<Cell> {
        let (fi, fj) = self.world_to_cell_f32(p);
        let (i, j) = (fi.trunc(), fj.trunc());
        // trunc toward zero keeps (-1, 0) in cell 0, exactly as the original's int cast.
        if fi.is_nan() || fj.is_nan() || i < 0.0 || j < 0.0 {
            return None;
        }
        let (i, j) = (i as usize, j as usize);
        (i < self.width && j < self.height).then_some(Cell::new(i, j))
    }

    /// Cell centre in world coordinates, in float64 with the float32 resolution (pymap2d `ij_to_xy`).
    pub fn cell_center(&self, c: Cell) -> Vec2 {
        let r = self.res();
        Vec2::new(
            (c.i as f64 + 0.5) * r + self.origin.x,
            (c.j as f64 + 0.5) * r + self.origin.y,
        )
    }

    /// Width and height of the floor in metres.
    pub fn extent_m(&self) -> Vec2 {
        Vec2::new(
            self.width as f64 * self.res(),
            self.height as f64 * self.res(),
        )
    }

    /// Metres to whole pixels as the original: int(m / res) with the float32 resolution (1.5 m -> 14).
    pub fn metres_to_pixels(&self, m: f64) -> usize {
        (m / self.res()).max(0.0) as usize
    }
}

fn clip_index(f: f32, n: usize) -> usize {
    if f.is_nan() || f < 0.0 {
        0
    } else {
        (f.trunc() as usize).min(n - 1)
    }
}

/// Cell states of an occupancy grid.
pub mod occ {
    pub const FREE: u8 = 0;
    pub const OCCUPIED: u8 = 1;
    /// Unknown cells count as occupied for every purpose of the simulation.
    pub const UNKNOWN: u8 = 2;
}

/// A static occupancy grid: the map the planners know.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    pub geom: GridGeometry,
    /// `occ::FREE`, `occ::OCCUPIED` or `occ::UNKNOWN`, at `geom.idx(cell)`.
    pub cells: Vec<u8>,
}

impl OccupancyGrid {
    pub fn new_free(geom: GridGeometry) -> Self {
        Self {
            geom,
            cells: vec![occ::FREE; geom.len()],
        }
    }

    pub fn get(&self, c: Cell) -> u8 {
        self.cells[self.geom.idx(c)]
    }

    pub fn set(&mut self, c: Cell, v: u8) {
        let k = self.geom.idx(c);
        self.cells[k] = v;
    }

    /// Occupied or unknown: a source of distance and an obstacle for rays and collisions.
    pub fn is_obstacle(&self, c: Cell) -> bool {
        self.get(c) != occ::FREE
    }

    pub fn count(&self, v: u8) -> usize {
        self.cells.iter().filter(|&&x| x == v).count()
    }
}

/// Cell states of a blocked grid (the original's inflated map).
pub mod blocked {
    pub const FREE: u8 = 0;
    /// Within the inflation radius of an obstacle cell (the original's value 0.5).
    pub const BAND: u8 = 1;
    pub const OCCUPIED: u8 = 2;
}

/// The inflated map every planner reads: a cell is blocked when it is occupied or in the band.
/// "In collision" for DWA, MPC, PRM and RRT* and the Dijkstra mask all mean `is_blocked`
/// (docs/original-behaviour.md §1.6).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockedGrid {
    pub geom: GridGeometry,
    /// `blocked::FREE`, `blocked::BAND` or `blocked::OCCUPIED` at `geom.idx(cell)`.
    pub cells: Vec<u8>,
}

impl BlockedGrid {
    pub fn new_free(geom: GridGeometry) -> Self {
        Self {
            geom,
            cells: vec![blocked::FREE; geom.len()],
        }
    }

    #[inline]
    pub fn is_blocked(&self, c: Cell) -> bool {
        self.cells[self.geom.idx(c)] != blocked::FREE
    }

    /// Collision test of the planners: the clipped cell of `p` is band or occupied.
    #[inline]
    pub fn is_blocked_world(&self, p: Vec2) -> bool {
        self.is_blocked(self.geom.world_to_cell(p))
    }

    /// Inflated cells (the band only, occupied excluded).
    pub fn band_count(&self) -> usize {
        self.cells.iter().filter(|&&x| x == blocked::BAND).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_to_cell_truncates_and_clips() {
        let g = GridGeometry::floor_25m();
        assert_eq!(g.world_to_cell(Vec2::new(0.05, 24.99)), Cell::new(0, 249));
        assert_eq!(g.world_to_cell(Vec2::new(-3.0, 30.0)), Cell::new(0, 249));
        assert_eq!(g.world_to_cell(Vec2::new(-0.05, 0.15)), Cell::new(0, 1));
        // 12.4 / 0.1f32 = 123.99999...: the float32 resolution moves the cell down by one.
        assert_eq!(g.world_to_cell(Vec2::new(12.4, 12.4)), Cell::new(123, 123));
        assert_eq!(
            g.world_to_cell(Vec2::new(12.45, 12.45)),
            Cell::new(124, 124)
        );
        assert_eq!(g.world_to_cell_checked(Vec2::new(25.01, 1.0)), None);
    }

    #[test]
    fn cell_center_uses_the_float32_resolution() {
        let g = GridGeometry::floor_25m();
        let c = g.cell_center(Cell::new(240, 0));
        assert_eq!(c.x, 240.5 * 0.10000000149011612);
        assert!((c.x - 24.05000036).abs() < 1e-8);
        assert_eq!(g.metres_to_pixels(1.5), 14);
    }
}
