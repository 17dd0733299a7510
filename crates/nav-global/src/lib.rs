//! Global planners: the `GlobalPlanner` trait, Dijkstra, PRM and RRT*, as the original runs
//! them (docs/original-behaviour.md §6), with named options that fix the original's bugs.
//!
//! Planners see only the map they are given (a `BlockedGrid`: pillars plus scan hits, inflated by
//! 1.1 m) and own their random stream, keyed by the seed given at construction or `reseed`. A
//! failed search is a normal result (`Plan::path` empty or one point), not an error.
//!
//! ```
//! use nav_global::{build_global, GlobalConfig, GlobalPlannerKind};
//! use nav_world::{inflate_brute, pillar_map, Vec2};
//!
//! let map = inflate_brute(&pillar_map(16).unwrap(), 120);
//! let mut planner = build_global(GlobalPlannerKind::Dijkstra, &GlobalConfig::original(), 7);
//! let plan = planner.plan(&map, Vec2::new(1.0, 24.0), Vec2::new(24.0, 1.0));
//! assert!(plan.success());
//! let l = nav_global::smoothed_length(&plan.path);
//! assert!((l - 35.73).abs() < 0.2, "{l}");
//! ```

mod buckets;
mod dijkstra;
mod kind;
mod planner;
mod prm;
mod reachability;
mod resample;
mod rrt_star;
mod segment;
mod smoothing;
#[cfg(test)]
mod testutil;
mod tie_break;

pub use crate::dijkstra::{Dijkstra, DijkstraConfig};
pub use crate::kind::{GlobalConfig, GlobalPlannerKind, UnknownPlanner, build_global};
pub use crate::planner::{GlobalPlanner, GlobalPlannerClone, Plan};
pub use crate::prm::{Prm, PrmConfig};
pub use crate::reachability::{Regions, reachable};
pub use crate::resample::{RESAMPLE_STEP_M, downsample, interpolate, resample};
pub use crate::rrt_star::{NEAR_GAMMA, RrtStar, RrtStarConfig};
pub use crate::segment::{SEGMENT_CHECK_POINTS, segment_free};
pub use crate::smoothing::{SMOOTHING_HALF_WINDOW, path_length, smooth, smoothed_length};
pub use crate::tie_break::{TieBreak, TiePick};
