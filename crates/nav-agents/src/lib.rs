//! The unforeseen obstacles of replan and the scenarios they are drawn from.
//!
//! - [`Obstacle`] with its three [`MotionModel`]s (docs/original-behaviour.md §3): point mass (zero
//!   velocity = the
//!   "unforeseen static" obstacle), social force, reactive stop; [`step_all`] advances them
//!   after the robot has moved.
//! - [`Scenario`]: the TOML scenario format (docs/original-behaviour.md §2.1) and the paper's
//!   built-in scenarios.
//! - [`ScenarioSampler`]: the raw seeded draw of start, goal and obstacles
//!   (docs/original-behaviour.md §2.2). The
//!   feasibility loop (docs/original-behaviour.md §2.4) needs a planner and lives in replan-pomdp.
//!
//! All maths goes through libm (via nav-world's helpers), all randomness through
//! `nav_world::rng` streams, so the same seed gives the same bytes on every platform.

mod builtin;
mod error;
mod map_ref;
mod numpy_sampler;
mod obstacle;
mod point_mass;
mod reactive_stop;
mod sampler;
mod scenario;
mod scenario_set;
mod social_force;

pub use crate::builtin::BUILTIN_SCENARIOS;
pub use crate::error::ScenarioError;
pub use crate::map_ref::MapRef;
pub use crate::numpy_sampler::NumpySampler;
pub use crate::obstacle::{MotionConfig, MotionModel, Obstacle, step_all, step_all_with};
pub use crate::point_mass::point_mass_step;
pub use crate::reactive_stop::{ReactiveStopConfig, reactive_stop_step};
pub use crate::sampler::{Draw, ScenarioSampler};
pub use crate::scenario::{MAX_OBSTACLES, ObstacleSpec, Scenario};
pub use crate::scenario_set::{
    MAX_SET_BYTES, MAX_SET_EPISODES, MapBounds, ScenarioSet, SetEpisode, SetObstacle,
    map_fingerprint,
};
pub use crate::social_force::{SocialForceConfig, SocialForceState, social_force_step};
