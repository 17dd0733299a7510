//! Global planners: the `GlobalPlanner` trait, Dijkstra, PRM and RRT*.
//!
//! Planners see only the map they are given (a `BlockedGrid`: pillars plus scan hits, inflated by
//! 1.1 m) and own their random stream. A failed search is a normal result (`Plan::path` empty or
//! one point), not an error.

mod planner;

pub use crate::planner::{GlobalPlanner, Plan};
