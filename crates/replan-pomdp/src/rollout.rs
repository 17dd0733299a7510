//! Rollouts on a forked environment: play a first action, then a continuation policy, until the
//! episode ends or a horizon, and value the end state with the POMDP's reward. The counterfactual
//! regret, the hindsight oracle (`replan-eval`) and lookahead strategies are built on these.
//! A fork's future under the same actions is bit-identical (`ReplanEnv::fork`).

use serde::Serialize;

use crate::env::ReplanEnv;
use crate::env_api::Action;
use crate::error::EnvError;
use crate::outcome::EpisodeEnd;
use crate::policy::ReplanPolicy;
use crate::reward::reward;

/// Why forking or a counterfactual run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ForkError {
    /// The environment could not be built or reset.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A policy without `ReplanPolicy::box_clone`; branches need copies of it.
    #[error(
        "replan-pomdp: strategy {strategy:?} cannot be copied, so it cannot continue a forked branch"
    )]
    NotForkable { strategy: String },
    /// Reusing the played future as the taken branch assumed the strategy and its continuation
    /// act alike on the same contexts; they did not.
    #[error(
        "replan-pomdp: strategy {strategy:?} acted differently from its own copy at decision {decision} of seed {seed}; it depends on more than its contexts"
    )]
    NotReplayable {
        strategy: String,
        seed: u64,
        decision: u32,
    },
}

/// How a branch ended. Serialised lowercase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BranchEnd {
    Success,
    Collision,
    Timeout,
    /// Cut by the horizon before the episode ended.
    Horizon,
}

impl BranchEnd {
    pub fn as_str(self) -> &'static str {
        match self {
            BranchEnd::Success => "success",
            BranchEnd::Collision => "collision",
            BranchEnd::Timeout => "timeout",
            BranchEnd::Horizon => "horizon",
        }
    }
}

/// Where a branch ended and what it is worth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchValue {
    pub end: BranchEnd,
    /// The return of the branch (see the module docs).
    pub value: f64,
    /// Distance from the robot to the goal at the branch's end, metres.
    pub togo_m: f64,
    /// The episode's control-step count at the branch's end.
    pub end_control_step: u32,
    /// The episode's decision count at the branch's end.
    pub end_decision: u32,
}

impl BranchValue {
    /// The value of `env`'s current state.
    pub fn of(env: &ReplanEnv) -> BranchValue {
        let info = env.info();
        let togo_m = nav_world::math::norm(env.simulator().robot().pose.pos() - env.goal());
        let end = match (env.is_done(), info.end) {
            (true, Some(EpisodeEnd::Success)) => BranchEnd::Success,
            (true, Some(EpisodeEnd::Collision)) => BranchEnd::Collision,
            (true, Some(EpisodeEnd::Timeout)) => BranchEnd::Timeout,
            _ => BranchEnd::Horizon,
        };
        let value = reward(
            env.is_done(),
            info.reached_goal,
            info.collision,
            info.at_s,
            info.ot_s,
        );
        BranchValue {
            end,
            value,
            togo_m,
            end_control_step: info.control_steps,
            end_decision: info.decisions,
        }
    }
}

/// A copy of `policy` for a branch.
///
/// # Errors
/// [`ForkError::NotForkable`] when the policy cannot be copied.
pub fn clone_policy(policy: &dyn ReplanPolicy) -> Result<Box<dyn ReplanPolicy>, ForkError> {
    policy.box_clone().ok_or_else(|| ForkError::NotForkable {
        strategy: policy.name(),
    })
}

/// Plays `first` on `env`, then `continuation` until the episode ends or the branch has taken
/// `horizon` POMDP steps (the first included); returns the value of the end state.
pub fn play_branch(
    env: &mut ReplanEnv,
    first: Action,
    continuation: &mut dyn ReplanPolicy,
    horizon: Option<u32>,
) -> BranchValue {
    let limit = horizon.unwrap_or(u32::MAX).max(1);
    env.step_action(first);
    let mut steps = 1u32;
    while !env.is_done() && steps < limit {
        let a = continuation.act(&env.policy_context());
        env.step_action(a);
        steps += 1;
    }
    BranchValue::of(env)
}

/// Plays `first` on `env`, then `continuation`, until the episode ends or its control-step
/// count reaches `until_control_step` (a horizon in time, so branches whose first actions last
/// 1 and K control steps end at the same time, give or take one POMDP step).
pub fn play_branch_until(
    env: &mut ReplanEnv,
    first: Action,
    continuation: &mut dyn ReplanPolicy,
    until_control_step: u32,
) -> BranchValue {
    env.step_action(first);
    while !env.is_done() && env.info().control_steps < until_control_step {
        let a = continuation.act(&env.policy_context());
        env.step_action(a);
    }
    BranchValue::of(env)
}

/// Forks `env` and plays one branch on the fork; `env` itself is not touched.
///
/// # Errors
/// [`ForkError::NotForkable`] when the continuation cannot be copied.
pub fn fork_branch(
    env: &ReplanEnv,
    first: Action,
    continuation: &dyn ReplanPolicy,
    horizon: Option<u32>,
) -> Result<BranchValue, ForkError> {
    let mut fork = env.fork();
    let mut policy = clone_policy(continuation)?;
    Ok(play_branch(&mut fork, first, policy.as_mut(), horizon))
}
