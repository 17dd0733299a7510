//! Per-decision regret of a strategy (docs/metrics.md): the played episode, both branches at
//! every decision, and the regret summary.

use std::time::Instant;

use replan_pomdp::{Action, ReplanEnv, ReplanPolicy};
use serde::Serialize;

use super::branch::{
    BranchEnd, BranchValue, ForkError, action_name, episode_run, fork_branch, par_episodes,
};
use super::oracle::{Actor, ActorFactory};
use crate::episode::Outcome;
use crate::episode::{Cell, EpisodeRun, PolicyFactory};

/// Per-decision rows.
pub const DECISIONS_FILE: &str = "counterfactual_decisions.csv";
/// Per-episode rows.
pub const CF_EPISODES_FILE: &str = "counterfactual_episodes.csv";

/// How branches are played.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CounterfactualConfig {
    /// POMDP steps per branch, the forced first step included; `None`: to the episode's end.
    pub horizon: Option<u32>,
    /// When the continuation is the strategy itself, read the taken branch off the played
    /// episode instead of playing it again (same values, half the work).
    pub reuse_played: bool,
}

impl Default for CounterfactualConfig {
    fn default() -> Self {
        Self {
            horizon: None,
            reuse_played: true,
        }
    }
}

/// One decision: a row of `counterfactual_decisions.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecisionRow {
    pub seed: u64,
    /// Decision index in the episode (0 = the first POMDP step after reset).
    pub decision: u32,
    /// Control steps elapsed before the decision.
    pub control_step: u32,
    /// The action S took: keep | replan.
    pub taken: &'static str,
    /// What the continuation P would have chosen here.
    pub continuation: &'static str,
    pub keep_value: f64,
    pub keep_end: BranchEnd,
    /// Distance to the goal where the keep branch ended, metres.
    pub keep_togo_m: f64,
    /// Control steps the keep branch ran.
    pub keep_steps: u32,
    pub replan_value: f64,
    pub replan_end: BranchEnd,
    pub replan_togo_m: f64,
    pub replan_steps: u32,
    /// keep | replan | tie.
    pub best: &'static str,
    /// Best branch value minus the taken branch's (>= 0).
    pub regret: f64,
}

/// One episode: a row of `counterfactual_episodes.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeRegret {
    pub seed: u64,
    pub map: String,
    pub strategy: String,
    pub continue_with: String,
    /// Empty: branches run to the episode's end.
    pub horizon: Option<u32>,
    /// The played episode's outcome, SGT and return.
    pub outcome: Outcome,
    pub sgt: f64,
    pub episode_return: f64,
    pub decisions: u32,
    /// Decisions where the other action's branch was worth strictly more.
    pub other_better: u32,
    /// Of those, where S replanned and keeping was better.
    pub keep_better: u32,
    /// Of those, where S kept and replanning was better.
    pub replan_better: u32,
    pub regret_sum: f64,
    pub regret_max: f64,
}

/// A counterfactually replayed episode.
#[derive(Debug, Clone, PartialEq)]
pub struct CounterfactualEpisode {
    pub regret: EpisodeRegret,
    pub decisions: Vec<DecisionRow>,
    /// The played episode, as the plain runner records it.
    pub run: EpisodeRun,
}

/// Labels of a counterfactual cell.
#[derive(Debug, Clone, Copy)]
pub struct CounterfactualLabels<'a> {
    pub map: &'a str,
    pub strategy: &'a str,
    pub continue_with: &'a str,
}

/// A decision whose branches are valued (the taken one later, when read off the played future).
struct Partial {
    decision: u32,
    control_step: u32,
    taken: Action,
    continuation: Action,
    values: [Option<BranchValue>; 2],
}

/// Replays one episode of `seed`.
///
/// # Errors
/// Reset failures, [`ForkError::NotForkable`], and [`ForkError::NotReplayable`] when the played
/// future was reused and S disagreed with its own copy.
pub fn run_counterfactual_episode(
    env: &mut ReplanEnv,
    actor: &mut Actor,
    continuation: &mut dyn ReplanPolicy,
    cfg: &CounterfactualConfig,
    seed: u64,
    labels: CounterfactualLabels<'_>,
) -> Result<CounterfactualEpisode, ForkError> {
    let t0 = Instant::now();
    let reuse = cfg.reuse_played
        && matches!(actor, Actor::Policy(_))
        && labels.strategy == labels.continue_with;
    actor.reset(seed);
    continuation.reset(seed);
    env.try_reset(seed)?;
    let mut partial: Vec<Partial> = Vec::new();
    // The value after each played step, for the reused taken branches.
    let mut played: Vec<BranchValue> = Vec::new();
    let mut decide = std::time::Duration::ZERO;
    while !env.is_done() {
        let decision = env.info().decisions;
        let control_step = env.info().control_steps;
        let t = Instant::now();
        let taken = actor.decide(env)?;
        decide += t.elapsed();
        let p = continuation.act(&env.policy_context());
        if reuse && p != taken {
            return Err(ForkError::NotReplayable {
                strategy: labels.strategy.to_owned(),
                seed,
                decision,
            });
        }
        let mut values: [Option<BranchValue>; 2] = [None, None];
        for a in [Action::Keep, Action::Replan] {
            if !(reuse && a == taken) {
                values[a.index()] = Some(fork_branch(env, a, &*continuation, cfg.horizon)?);
            }
        }
        partial.push(Partial {
            decision,
            control_step,
            taken,
            continuation: p,
            values,
        });
        env.step_action(taken);
        played.push(BranchValue::of(env));
    }
    let last = played.len().saturating_sub(1);
    let rows: Vec<DecisionRow> = partial
        .into_iter()
        .enumerate()
        .map(|(k, d)| {
            // Reused: the branch of step k ends H - 1 played steps later, or at the episode's end.
            let end = cfg
                .horizon
                .map_or(last, |h| (k + h.max(1) as usize - 1).min(last));
            let values = d.values.map(|v| v.unwrap_or(played[end]));
            decision_row(
                seed,
                d.decision,
                d.control_step,
                d.taken,
                d.continuation,
                values,
            )
        })
        .collect();
    let run = episode_run(env, seed, labels.map, labels.strategy, t0, decide);
    let played_return = played.last().map_or(0.0, |v| v.value);
    let regret = episode_regret(&rows, played_return, &run, cfg, seed, labels);
    Ok(CounterfactualEpisode {
        regret,
        decisions: rows,
        run,
    })
}

fn decision_row(
    seed: u64,
    decision: u32,
    control_step: u32,
    taken: Action,
    continuation: Action,
    values: [BranchValue; 2],
) -> DecisionRow {
    let [k, r] = values;
    let best = if k.value > r.value {
        "keep"
    } else if r.value > k.value {
        "replan"
    } else {
        "tie"
    };
    let regret = k.value.max(r.value) - values[taken.index()].value;
    DecisionRow {
        seed,
        decision,
        control_step,
        taken: action_name(taken),
        continuation: action_name(continuation),
        keep_value: k.value,
        keep_end: k.end,
        keep_togo_m: k.togo_m,
        keep_steps: k.end_control_step - control_step,
        replan_value: r.value,
        replan_end: r.end,
        replan_togo_m: r.togo_m,
        replan_steps: r.end_control_step - control_step,
        best,
        regret,
    }
}

fn episode_regret(
    rows: &[DecisionRow],
    played_return: f64,
    run: &EpisodeRun,
    cfg: &CounterfactualConfig,
    seed: u64,
    labels: CounterfactualLabels<'_>,
) -> EpisodeRegret {
    let worse: Vec<&DecisionRow> = rows.iter().filter(|r| r.regret > 0.0).collect();
    EpisodeRegret {
        seed,
        map: labels.map.to_owned(),
        strategy: labels.strategy.to_owned(),
        continue_with: labels.continue_with.to_owned(),
        horizon: cfg.horizon,
        outcome: run.record.outcome,
        sgt: run.record.sgt,
        episode_return: played_return,
        decisions: rows.len() as u32,
        other_better: worse.len() as u32,
        keep_better: worse.iter().filter(|r| r.taken == "replan").count() as u32,
        replan_better: worse.iter().filter(|r| r.taken == "keep").count() as u32,
        regret_sum: rows.iter().map(|r| r.regret).sum(),
        regret_max: rows.iter().map(|r| r.regret).fold(0.0, f64::max),
    }
}

/// Replays the episodes of `seeds` on `pool`, in seed order whatever the thread count.
///
/// # Errors
/// The first error in seed order.
pub fn run_counterfactual(
    cell: &Cell<'_>,
    actor: &ActorFactory<'_>,
    continuation: &PolicyFactory<'_>,
    continue_with: &str,
    cfg: &CounterfactualConfig,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<CounterfactualEpisode>, ForkError> {
    let labels = CounterfactualLabels {
        map: &cell.map_label,
        strategy: &cell.strategy,
        continue_with,
    };
    par_episodes(
        cell,
        seeds,
        pool,
        &|| Ok((actor()?, continuation())),
        &|env, (actor, cont), seed| {
            run_counterfactual_episode(env, actor, cont.as_mut(), cfg, seed, labels)
        },
        on_episode,
    )
}

/// Aggregates over episodes: decisions, the share where the other action was better, the mean
/// regret per decision and per episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegretSummary {
    pub strategy: String,
    pub continue_with: String,
    pub episodes: u32,
    pub decisions: u64,
    pub other_better: u64,
    /// other_better / decisions.
    pub other_better_share: f64,
    pub keep_better: u64,
    pub replan_better: u64,
    /// Mean regret per decision.
    pub regret_per_decision: f64,
    /// Mean summed regret per episode.
    pub regret_per_episode: f64,
    /// Mean SGT of the played episodes.
    pub sgt: f64,
}

/// Sums the episodes of one (strategy, continuation) run.
pub fn summarise_regret(episodes: &[CounterfactualEpisode]) -> Option<RegretSummary> {
    let first = episodes.first()?;
    let decisions: u64 = episodes.iter().map(|e| u64::from(e.regret.decisions)).sum();
    let other: u64 = episodes
        .iter()
        .map(|e| u64::from(e.regret.other_better))
        .sum();
    let regret: f64 = episodes.iter().map(|e| e.regret.regret_sum).sum();
    let n = episodes.len() as f64;
    Some(RegretSummary {
        strategy: first.regret.strategy.clone(),
        continue_with: first.regret.continue_with.clone(),
        episodes: episodes.len() as u32,
        decisions,
        other_better: other,
        other_better_share: other as f64 / decisions.max(1) as f64,
        keep_better: episodes
            .iter()
            .map(|e| u64::from(e.regret.keep_better))
            .sum(),
        replan_better: episodes
            .iter()
            .map(|e| u64::from(e.regret.replan_better))
            .sum(),
        regret_per_decision: regret / decisions.max(1) as f64,
        regret_per_episode: regret / n,
        sgt: episodes.iter().map(|e| e.regret.sgt).sum::<f64>() / n,
    })
}
