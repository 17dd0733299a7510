//! Branches of a forked episode: one forced action, then a continuation policy for the rest of
//! the episode or a horizon of POMDP steps, and the value of where the branch ends. The rollout
//! itself (`play_branch`, `fork_branch`, `BranchValue`) is `replan-pomdp`'s (`rollout.rs`), so that
//! strategies can look ahead too; this module runs episodes of them in parallel.
//!
//! The value of a branch is the POMDP's return over it: the code's SGT,
//! OT / clip(AT, OT, 4 OT), when the branch reaches the goal without the collision flag, and 0
//! otherwise (collision, time-out, or cut by the horizon first). It is the quantity the DQN
//! maximises, so regrets and the oracle speak the reward's language (docs/metrics.md).

use std::time::Instant;

use replan_pomdp::{Action, EnvError, ReplanEnv};

use rayon::prelude::*;

use crate::episode::{Cell, EpisodeRun};
use crate::episode::{EpisodeRecord, RawEpisode, TimingRecord};

pub use replan_pomdp::{BranchEnd, BranchValue, ForkError, clone_policy, fork_branch, play_branch};

/// The `episodes.csv` row and the timing of a finished episode (the same fields as the plain
/// runner's).
pub(crate) fn episode_run(
    env: &ReplanEnv,
    seed: u64,
    map_label: &str,
    strategy: &str,
    started: Instant,
    decide: std::time::Duration,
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
        decisions: u64::from(info.decisions),
        decide_ms: decide.as_secs_f64() * 1e3,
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
