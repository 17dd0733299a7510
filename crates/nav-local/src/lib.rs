//! Local planners: the [`LocalPlanner`] trait, the Dynamic Window Approach ([`Dwa`]) and the
//! sampling-based MPC ([`Mpc`]), both as the original when2replan code runs them.
//!
//! A local planner is called once per 0.1 s control step with a [`LocalContext`]: the inflated
//! local map (a [`nav_world::BlockedGrid`]; "in collision" means the pose's clipped cell is
//! blocked), the robot pose and velocity, the goal and the reference path. It returns a body
//! frame command in a [`LocalOutput`]. The defaults reproduce the original's numbers,
//! including its quirks (DWA's all-infeasible fallback, MPC's rotate-in-place fallback).
//!
//! ```
//! use nav_local::{build_local, LocalContext, LocalPlanner, LocalPlannerKind};
//! use nav_world::{inflate_brute, pillar_map, Pose, Twist, Vec2};
//!
//! let map = inflate_brute(&pillar_map(16).unwrap(), 120);
//! // A free corridor between two pillar columns, followed northwards.
//! let path: Vec<Vec2> = (0..200).map(|k| Vec2::new(6.2, 2.0 + 0.1 * k as f64)).collect();
//! let mut dwa = build_local("dwa".parse::<LocalPlannerKind>().unwrap(), 0);
//! let ctx = LocalContext {
//!     map: &map,
//!     pose: Pose::new(6.2, 2.0, std::f64::consts::FRAC_PI_2),
//!     velocity: Twist::default(),
//!     goal: *path.last().unwrap(),
//!     path: &path,
//! };
//! let out = dwa.step(&ctx);
//! assert!(out.feasible && out.command.vx > 0.0);
//! ```

mod dwa;
mod error;
mod kind;
mod lookup;
mod mpc;
mod path_index;
mod planner;

pub use crate::dwa::{Dwa, DwaConfig, DynamicWindow};
pub use crate::error::{ConfigError, UnknownLocalPlanner};
pub use crate::kind::{LocalPlannerKind, build_local};
pub use crate::mpc::{Mpc, MpcConfig};
pub use crate::planner::{LocalContext, LocalOutput, LocalPlanner, LocalPlannerClone};
