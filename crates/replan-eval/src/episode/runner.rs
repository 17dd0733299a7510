//! The episode runner: N seeded episodes of one (map, planners, strategy) cell, in parallel,
//! with results in seed order whatever the thread count.

use std::sync::Arc;
use std::time::Instant;

use nav_agents::Scenario;
use nav_world::StaticLayer;
use rayon::prelude::*;
use replan_pomdp::{EnvConfig, EnvError, ReplanEnv, ReplanPolicy};

use crate::episode::{EpisodeRecord, RawEpisode, TimingRecord};

/// Episodes per cell when none are given (evaluations, experiments, tuning, Python).
pub const DEFAULT_EPISODES: u64 = 100;

/// Builds a fresh policy for a worker thread.
pub type PolicyFactory<'a> = dyn Fn() -> Box<dyn ReplanPolicy> + Sync + 'a;

/// One evaluation cell.
#[derive(Clone)]
pub struct Cell<'a> {
    /// Map label in the tables (`9`, `16`, or the YAML's stem).
    pub map_label: String,
    pub scenario: &'a Scenario,
    pub layer: Arc<StaticLayer>,
    pub env: EnvConfig,
    /// Strategy label in the tables.
    pub strategy: String,
}

/// One finished episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRun {
    pub record: EpisodeRecord,
    pub timing: TimingRecord,
}

/// Runs one episode of `seed` to its end.
///
/// # Errors
/// When the environment finds no feasible scenario for the seed.
pub fn run_episode(
    env: &mut ReplanEnv,
    policy: &mut dyn ReplanPolicy,
    seed: u64,
    map_label: &str,
    strategy: &str,
) -> Result<EpisodeRun, EnvError> {
    let t0 = Instant::now();
    policy.reset(seed);
    env.try_reset(seed)?;
    let mut decide = std::time::Duration::ZERO;
    while !env.is_done() {
        let t = Instant::now();
        let action = policy.act(&env.policy_context());
        decide += t.elapsed();
        env.step_action(action);
    }
    let info = env.info();
    let timing = TimingRecord {
        seed,
        strategy: strategy.to_owned(),
        wall_ms: t0.elapsed().as_secs_f64() * 1e3,
        plan_ms: env.plan_wall_time().as_secs_f64() * 1e3,
        control_steps: info.control_steps as u64,
        decisions: u64::from(info.decisions),
        decide_ms: decide.as_secs_f64() * 1e3,
    };
    Ok(EpisodeRun {
        record: episode_record(env, map_label, strategy),
        timing,
    })
}

/// The record of the episode `env` holds (finished or not: an unfinished one reads as a
/// time-out), the one place that turns an environment's counters into an [`EpisodeRecord`].
pub fn episode_record(env: &ReplanEnv, map_label: &str, strategy: &str) -> EpisodeRecord {
    let info = env.info();
    let cfg = env.config();
    let raw = RawEpisode {
        seed: info.seed,
        map: map_label.to_owned(),
        global: cfg.global.to_string(),
        local: cfg.local.to_string(),
        strategy: strategy.to_owned(),
        reached_goal: info.reached_goal,
        collided: info.collision,
        control_steps: info.control_steps as u64,
        ot_s: info.ot_s,
        ol_m: info.ol_m,
        al_m: info.al_m,
        nr: info.replans as u64,
        failed_plans: info.failed_plans as u64,
    };
    EpisodeRecord::with_elapsed(raw, info.at_s)
}

/// Runs the episodes of `seeds` on `pool`; `on_episode` is called after each (progress bars).
///
/// # Errors
/// The first environment error, in seed order.
pub fn run_cell(
    cell: &Cell<'_>,
    policy: &PolicyFactory<'_>,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeRun>, EnvError> {
    let make_env = || ReplanEnv::new(cell.env.clone(), cell.scenario, cell.layer.clone());
    // Fail fast on a bad scenario before spawning work.
    drop(make_env()?);
    let results: Vec<Result<EpisodeRun, EnvError>> = pool.install(|| {
        seeds
            .par_iter()
            .map_init(
                || (make_env().map_err(|e| e.to_string()), policy()),
                |(env, pol), &seed| {
                    let env = env.as_mut().map_err(|msg| EnvError::Build(msg.clone()))?;
                    let run = run_episode(env, pol.as_mut(), seed, &cell.map_label, &cell.strategy);
                    on_episode();
                    run
                },
            )
            .collect()
    });
    results.into_iter().collect()
}
