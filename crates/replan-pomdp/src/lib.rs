//! The replanning POMDP: simulator stepping, the scenario feasibility loop, the Gymnasium-style
//! environment, the 62-value observation, the reward, and the rule-based replanning policies.
//!
//! `ReplanEnv` is the entry point: `try_reset(seed)` draws a feasible scenario and makes the
//! reset plan; `step_action(Keep | Replan)` runs 1 or K control steps (spec 6.5). Policies get a
//! [`PolicyContext`] (observation plus the rule strategies' inputs) before each step.

mod config;
mod env;
mod env_api;
mod error;
pub mod observation;
mod outcome;
mod policy;
pub mod reward;
mod sim;
mod spec;
pub mod strategies;
mod stuck;
mod trace;

pub use crate::config::{CONTROL_DT_S, EnvConfig, Fidelity};
pub use crate::env::{EpisodeInfo, ReplanEnv, StepOutcome};
pub use crate::env_api::{Action, Env, OBS_DIM, Step};
pub use crate::error::EnvError;
pub use crate::outcome::EpisodeEnd;
pub use crate::policy::{PolicyContext, ReplanPolicy};
pub use crate::sim::{SimObservation, Simulator};
pub use crate::spec::{
    DEFAULT_PILLARS, EnvSpec, LoadedMap, Preset, ResolvedEnv, RngKind, SpecError, derived_scenario,
    map_label, map_ref_from_arg,
};
pub use crate::strategies::{ALL_BUILTIN, RULE_STRATEGIES, build_rule};
pub use crate::stuck::{StuckDetector, StuckParams};
pub use crate::trace::{EpisodeTrace, ReplanMark};
