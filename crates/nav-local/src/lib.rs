//! Local planners: the `LocalPlanner` trait, DWA and the sampling-based MPC.

mod planner;

pub use crate::planner::{LocalContext, LocalOutput, LocalPlanner};
