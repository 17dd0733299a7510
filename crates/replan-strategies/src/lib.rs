//! Replanning strategies for the replanning POMDP of `replan-pomdp`: the paper's rule-based
//! triggers (`rules`), Nav2's replanning triggers (`nav2`, one node per file), an importer of
//! Nav2 behaviour trees (`bt`), [`StrategySpec`], the one parser of strategy strings with
//! parameters, the oracle's name ([`OracleSpec`]), and [`parse_strategy_list`], the one parser
//! of strategy lists that every front end (CLI, experiment files, Python) uses.
//!
//! Every strategy is a [`replan_pomdp::ReplanPolicy`]; the POMDP core knows none of them.
//!
//! One time-based episode on the built-in 16-pillar map:
//!
//! ```
//! use std::sync::Arc;
//!
//! use nav_agents::Scenario;
//! use nav_world::{StaticLayer, pillar_map};
//! use replan_pomdp::{EnvConfig, ReplanEnv};
//! use replan_strategies::build_rule;
//!
//! let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
//! let scenario = Scenario::builtin_for_pillars(16).unwrap();
//! let mut env = ReplanEnv::new(EnvConfig::default(), &scenario, layer).unwrap();
//! let mut policy = build_rule("time-based").unwrap();
//! policy.reset(3);
//! env.try_reset(3).unwrap();
//! while !env.is_done() {
//!     let action = policy.act(&env.policy_context());
//!     env.step_action(action);
//! }
//! // The time-based rule replans at every POMDP step.
//! assert_eq!(env.info().replans, env.info().decisions);
//! ```

pub mod bt;
mod list;
pub mod lookahead;
pub mod nav2;
mod oracle_spec;
pub mod rules;
pub mod spec;

pub use crate::list::{STRATEGY_SETTING, parse_strategy_list, spec_setting_error};
pub use crate::oracle_spec::{DEFAULT_CONTINUATION, OracleSpec};
pub use crate::rules::{ALL_BUILTIN, RULE_STRATEGIES, build_rule, build_rule_with, rule_params};
pub use crate::spec::{Prepared, SpecError, StrategySpec, split_strategies, written_params};
