//! Branches of a forked episode: one forced action, then a continuation policy for the rest of
//! the episode or a horizon of POMDP steps, and the value of where the branch ends.
//!
//! The value of a branch is the POMDP's return over it: the code's SGT,
//! OT / clip(AT, OT, 4 OT), when the branch reaches the goal without the collision flag, and 0
//! otherwise (collision, time-out, or cut by the horizon first). It is the quantity the DQN
//! maximises, so regrets and the oracle speak the reward's language (docs/metrics.md).

use std::time::Instant;

use replan_pomdp::{Action, EnvError, EpisodeEnd, ReplanEnv, ReplanPolicy};
use serde::Serialize;

use replan_pomdp::reward::reward;

use rayon::prelude::*;

use crate::episode::{Cell, EpisodeRun};
use crate::episode::{EpisodeRecord, RawEpisode, TimingRecord};

/// Why forking or a counterfactual run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ForkError {
    /// The environment could not be built or reset.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A policy without `ReplanPolicy::box_clone`; branches need copies of it.
    #[error(
        "replan-eval: strategy {strategy:?} cannot be copied, so it cannot continue a forked branch"
    )]
    NotForkable { strategy: String },
    /// Reusing the played future as the taken branch assumed the strategy and its continuation
    /// act alike on the same contexts; they did not.
    #[error(
        "replan-eval: strategy {strategy:?} acted differently from its own copy at decision {decision} of seed {seed}; it depends on more than its contexts"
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

/// The `episodes.csv` row and the timing of a finished episode (the same fields as the plain
/// runner's).
pub(crate) fn episode_run(
    env: &ReplanEnv,
    seed: u64,
    map_label: &str,
    strategy: &str,
    started: Instant,
) -> EpisodeRun {
    let info = env.info();
    let cfg = env.config();
    let raw = RawEpisode {
        seed,
        map: map_label.to_owned(),
        global: cfg.global.to_string(),
        local: cfg.local.to_string(),
        strategy: strategy.to_owned(),
        reached_goal: info.reached_goal,
        collided: info.collision,
        control_steps: u64::from(info.control_steps),
        ot_s: info.ot_s,
        ol_m: info.ol_m,
        al_m: info.al_m,
        nr: u64::from(info.replans),
        failed_plans: u64::from(info.failed_plans),
    };
    let timing = TimingRecord {
        seed,
        strategy: strategy.to_owned(),
        wall_ms: started.elapsed().as_secs_f64() * 1e3,
        plan_ms: env.plan_wall_time().as_secs_f64() * 1e3,
        control_steps: u64::from(info.control_steps),
    };
    EpisodeRun {
        record: EpisodeRecord::from_outcome(raw),
        timing,
    }
}

pub(crate) fn action_name(a: Action) -> &'static str {
    match a {
        Action::Keep => "keep",
        Action::Replan => "replan",
    }
}

/// Runs `episode` for every seed on `pool`: each worker has its own environment of `cell` and its
/// own state from `worker` (both built once here first, so a bad input fails before any
/// episode); results in seed order whatever the thread count, or the first error in seed order.
pub(crate) fn par_episodes<W, T: Send>(
    cell: &Cell<'_>,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    worker: &(dyn Fn() -> Result<W, ForkError> + Sync),
    episode: &(dyn Fn(&mut ReplanEnv, &mut W, u64) -> Result<T, ForkError> + Sync),
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<T>, ForkError> {
    let make_env = || ReplanEnv::new(cell.env.clone(), cell.scenario, cell.layer.clone());
    drop(make_env()?);
    drop(worker()?);
    let results: Vec<Result<T, ForkError>> = pool.install(|| {
        seeds
            .par_iter()
            .map_init(
                || (make_env(), worker()),
                |(env, w), &seed| {
                    let env = env
                        .as_mut()
                        .map_err(|e| ForkError::Env(EnvError::Build(e.to_string())))?;
                    let w = w.as_mut().map_err(|e| ForkError::NotForkable {
                        strategy: e.to_string(),
                    })?;
                    let r = episode(env, w, seed);
                    on_episode();
                    r
                },
            )
            .collect()
    });
    results.into_iter().collect()
}
