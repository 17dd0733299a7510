//! Counterfactual replay: at every decision of a strategy S, fork the episode, play both actions
//! (keep, replan) each followed by a continuation policy P, and score both branches; the regret
//! of the decision is the best branch's value minus the taken branch's.
//!
//! P runs beside the episode from its start (it sees every context, its actions are discarded),
//! so at a branch it has the state it would have had if it had been asked all along. When P is S
//! itself, the taken branch is the played episode, so its value is read off the played future
//! instead of being played again (`reuse_played`; the result is the same, the tests check it).
//! Values are returns (see [`BranchValue`]).
//!
//! This folder owns everything that forks an episode: the branches and their values (`branch`),
//! the per-decision regret (this module's items, `regret.rs`), the hindsight oracle ([`oracle`]),
//! its dataset files (`dataset`) and the opt-in replanning metrics ([`replan_metrics`]).

mod branch;
mod dataset;
pub mod oracle;
mod regret;
pub mod replan_metrics;

pub use self::branch::{BranchEnd, BranchValue, ForkError, clone_policy, fork_branch, play_branch};
pub use self::dataset::{DatasetFormat, write_dataset};
pub use self::regret::{
    CF_EPISODES_FILE, CounterfactualConfig, CounterfactualEpisode, CounterfactualLabels,
    DECISIONS_FILE, DecisionRow, EpisodeRegret, RegretSummary, run_counterfactual,
    run_counterfactual_episode, summarise_regret,
};
