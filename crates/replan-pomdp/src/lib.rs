//! The replanning POMDP: simulator stepping, the scenario feasibility loop, the Gymnasium-style
//! environment, the 62-value observation, the reward, and the rule-based replanning policies.

mod env_api;
mod policy;
pub mod strategies;
mod stuck;

pub use crate::env_api::{Action, Env, Step, OBS_DIM};
pub use crate::policy::{PolicyContext, ReplanPolicy};
pub use crate::strategies::{build_rule, ALL_BUILTIN, RULE_STRATEGIES};
pub use crate::stuck::{StuckDetector, StuckParams};
