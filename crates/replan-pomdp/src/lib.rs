//! The replanning POMDP: simulator stepping, the scenario feasibility loop, the Gymnasium-style
//! environment, the 62-value observation, the reward and the [`ReplanPolicy`] interface. The
//! strategies themselves (rules, Nav2 triggers, behaviour trees) are `replan-strategies`'.
//!
//! [`ReplanEnv`] is the entry point: [`ReplanEnv::try_reset`] draws a feasible scenario for a
//! seed and makes the reset plan; [`ReplanEnv::step_action`] runs one POMDP step, 1 control step
//! for [`Action::Keep`] or K for [`Action::Replan`] (docs/original-behaviour.md §6.5). Policies
//! get a [`PolicyContext`] (the observation plus the rule strategies' inputs) before each step.
//! The defaults of [`EnvConfig`] and [`Fidelity`] are the original's behaviour, quirks included.
//!
//! One time-based episode on the built-in 16-pillar map:
//!
//! ```
//! use std::sync::Arc;
//!
//! use nav_agents::Scenario;
//! use nav_world::{StaticLayer, pillar_map};
//! use replan_pomdp::{Action, EnvConfig, EpisodeEnd, OBS_DIM, ReplanEnv};
//!
//! let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
//! let scenario = Scenario::builtin_for_pillars(16).unwrap();
//! let mut env = ReplanEnv::new(EnvConfig::default(), &scenario, layer).unwrap();
//!
//! let seed = 3;
//! let first = env.try_reset(seed).unwrap();
//! assert_eq!(first.len(), OBS_DIM);
//! // The time-based rule: replan at every POMDP step (replan-strategies has it as a policy).
//! while !env.is_done() {
//!     env.step_action(Action::Replan);
//! }
//! let info = env.info();
//! assert!(matches!(
//!     info.end,
//!     Some(EpisodeEnd::Success | EpisodeEnd::Collision | EpisodeEnd::Timeout)
//! ));
//! // Each replan lasts 10 control steps.
//! assert_eq!(info.replans, info.decisions);
//! assert!(info.control_steps <= 500 + 9);
//! assert!(info.ol_m >= 25.0, "the feasibility loop only accepts paths of 25 m or more");
//! ```

mod config;
mod env;
mod env_access;
mod env_api;
mod error;
pub mod observation;
mod outcome;
mod policy;
pub mod reward;
mod rollout;
mod setting;
mod sim;
mod spec;
mod stuck;
mod trace;

pub use crate::config::{CONTROL_DT_S, EnvConfig, Fidelity, RngSource, UnknownRngSource};
pub use crate::env::{Accepted, EpisodeInfo, ReplanEnv, StepOutcome, TimedScan};
pub use crate::env_access::EnvAccess;
pub use crate::env_api::{Action, Env, OBS_DIM, Step};
pub use crate::error::{EnvError, RejectRule, Rejections};
pub use crate::outcome::EpisodeEnd;
pub use crate::policy::{CostmapView, PolicyContext, ReplanPolicy};
pub use crate::rollout::{
    BranchEnd, BranchValue, ForkError, clone_policy, fork_branch, play_branch, play_branch_until,
};
pub use crate::setting::{SettingError, spell_refs};
pub use crate::sim::{SimObservation, Simulator};
pub use crate::spec::{
    DEFAULT_PILLARS, EnvLayer, EnvSpec, EnvSpecError, EnvText, LoadedMap, Preset, ResolvedEnv,
    derived_scenario, load_map_setting, map_label, map_ref_from_arg, map_text,
};
pub use crate::stuck::{StuckConfig, StuckDetector};
pub use crate::trace::{EpisodeTrace, ReplanMark};
