//! The world vocabulary of replan: grids with the original's index convention, the built-in
//! pillar floors, ROS map I/O, the distance field, static and incremental inflation, the merged
//! ground-truth map with moving-obstacle disks, the lidar, robot kinematics and clearance rules
//! in cells, and named random streams.
//!
//! Knows nothing about planning, learning or tensors.

mod atomic;
mod costmap;
mod distance;
mod f32_steps;
mod grid;
mod inflation;
mod lidar;
pub mod math;
pub mod numpy;
mod pillars;
mod ray_table;
pub mod rng;
mod robot;
mod ros_map;
mod stats;
mod world;

pub use crate::atomic::write_atomic;
pub use crate::costmap::{
    Costmap, INFLATION_RADIUS_M, ROBOT_RADIUS_M, SPAWN_CLEARANCE_M, StaticLayer, inflate_with_field,
};
pub use crate::distance::{DistanceField, NO_SOURCE};
pub use crate::grid::{BlockedGrid, Cell, GridGeometry, OccupancyGrid, blocked, occ};
pub use crate::inflation::{collision_max_d2, disk_offsets, inflate_brute, inflation_max_d2};
pub use crate::lidar::{Lidar, SCAN_POINTS, downsample_scan, scan_points};
pub use crate::math::{Pose, Twist, Vec2};
pub use crate::pillars::{PILLAR_COUNTS, original_map_dir, pillar_map, pillar_ranges};
pub use crate::robot::{CONTROL_DT_S, RobotState};
pub use crate::ros_map::{MapError, MapMode, RosMap, load_ros_map, save_ros_map};
pub use crate::stats::{MapStats, map_stats};
pub use crate::world::{MergedMap, OBSTACLE_RADIUS_M};
