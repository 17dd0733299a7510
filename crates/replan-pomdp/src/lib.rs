//! The replanning POMDP: simulator stepping, the scenario feasibility loop, the Gymnasium-style
//! environment, the 62-value observation, the reward, the rule-based replanning policies, Nav2's
//! replanning triggers and an importer of Nav2 behaviour trees.
//!
//! `ReplanEnv` is the entry point: `try_reset(seed)` draws a feasible scenario and makes the
//! reset plan; `step_action(Keep | Replan)` runs 1 or K control steps (spec 6.5). Policies get a
//! [`PolicyContext`] (observation plus the rule strategies' inputs) before each step.

pub mod bt;
mod config;
mod env;
mod env_api;
mod error;
pub mod nav2;
pub mod observation;
mod policy;
pub mod reward;
mod sim;
pub mod strategies;
pub mod strategy_spec;
mod stuck;
mod trace;

pub use crate::config::{EnvConfig, Fidelity, RngSource, UnknownRngSource};
pub use crate::env::{Accepted, EpisodeEnd, EpisodeInfo, ReplanEnv, StepOutcome};
pub use crate::env_api::{Action, Env, OBS_DIM, Step};
pub use crate::error::{EnvError, RejectRule, Rejections};
pub use crate::policy::{CostmapView, PolicyContext, ReplanPolicy};
pub use crate::sim::{SimObservation, Simulator};
pub use crate::strategies::{ALL_BUILTIN, RULE_STRATEGIES, build_rule};
pub use crate::strategy_spec::{Prepared, SpecError, StrategySpec};
pub use crate::stuck::{StuckDetector, StuckParams};
pub use crate::trace::{EpisodeTrace, ReplanMark};
