//! The world vocabulary of replan: grids with the original's index convention, the built-in
//! pillar floors, clearance rules in cells, and named random streams.
//!
//! Knows nothing about planning, learning or tensors.

mod grid;
mod inflation;
pub mod math;
mod pillars;
pub mod rng;

pub use crate::grid::{blocked, occ, BlockedGrid, Cell, GridGeometry, OccupancyGrid};
pub use crate::inflation::{collision_max_d2, disk_offsets, inflate_brute, inflation_max_d2};
pub use crate::math::{Pose, Twist, Vec2};
pub use crate::pillars::{original_map_dir, pillar_map, pillar_ranges, PILLAR_COUNTS};
