//! The hindsight oracle: at every decision it forks the episode, plays both actions followed by a
//! named continuation policy P, and takes the action whose branch ends better (ties go to P's
//! own choice). It sees the future of the obstacles, so no deployable trigger can use it; it is
//! a strong reachable reference for what a trigger could gain, not a proof of optimality: a
//! better continuation, a longer lookahead or a sequence of actions can beat it.
//!
//! With an unlimited horizon and a deterministic episode, the oracle is a rollout policy in
//! Bertsekas' sense and never ends an episode worse than P alone: at each decision the chosen
//! branch is worth at least P's own branch, and the chosen branch is what the next decision's
//! P-branch continues. The runner's tests check this episode by episode.
//!
//! Name syntax: `oracle[:continue=P][:horizon=H]`, P a strategy name (default `time-based`),
//! H POMDP steps per branch (default: to the episode's end). `:` separates the options because
//! `--strategy` lists are split at commas; P's own parameters follow it
//! (`oracle:continue=stuck-based:stuck_time=5:horizon=50`).

use std::time::Instant;

use replan_pomdp::{Action, ReplanEnv, ReplanPolicy};
use replan_strategies::OracleSpec;
use replan_strategies::lookahead::TrackFeatures;

use super::branch::{BranchValue, ForkError, clone_policy, episode_run, fork_branch, par_episodes};
use crate::episode::{Cell, EpisodeRun, PolicyFactory};

/// The oracle as a decision maker on an environment. The continuation P runs beside the episode
/// (it sees every decision's context and its action is discarded), so its state at a branch is
/// the state it would have had if it had been asked all along.
pub struct Oracle {
    name: String,
    shadow: Box<dyn ReplanPolicy>,
    horizon: Option<u32>,
    /// With no horizon: the branch chosen last time, which is exactly P's branch now.
    carried: Option<BranchValue>,
    last: Option<OracleDecision>,
}

/// One decision of the oracle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OracleDecision {
    pub action: Action,
    /// The continuation's own choice (taken on ties).
    pub continuation_action: Action,
    /// Branch values, indexed by `Action::index` (keep, replan).
    pub values: [BranchValue; 2],
}

impl Oracle {
    /// An oracle continuing with `continuation`.
    ///
    /// # Errors
    /// [`ForkError::NotForkable`] when the continuation cannot be copied.
    pub fn new(
        spec: &OracleSpec,
        continuation: Box<dyn ReplanPolicy>,
    ) -> Result<Oracle, ForkError> {
        drop(clone_policy(continuation.as_ref())?);
        Ok(Oracle {
            name: spec.name(),
            shadow: continuation,
            horizon: spec.horizon,
            carried: None,
            last: None,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn reset(&mut self, seed: u64) {
        self.shadow.reset(seed);
        self.carried = None;
        self.last = None;
    }

    /// The action for `env`'s current state (`env` is only forked, never stepped).
    ///
    /// # Errors
    /// [`ForkError::NotForkable`] (checked at construction, so not in practice).
    pub fn decide(&mut self, env: &ReplanEnv) -> Result<Action, ForkError> {
        let p = self.shadow.act(&env.policy_context());
        let carried = self.carried.take();
        let value = |a: Action| match carried {
            Some(v) if a == p => Ok(v),
            _ => fork_branch(env, a, self.shadow.as_ref(), self.horizon),
        };
        let values = [value(Action::Keep)?, value(Action::Replan)?];
        let other = match p {
            Action::Keep => Action::Replan,
            Action::Replan => Action::Keep,
        };
        let action = choose(
            p,
            values[p.index()].value,
            values[other.index()].value,
            other,
        );
        if self.horizon.is_none() {
            self.carried = Some(values[action.index()]);
        }
        let d = OracleDecision {
            action,
            continuation_action: p,
            values,
        };
        self.last = Some(d);
        Ok(action)
    }

    /// The last decision with both branch values (for datasets).
    pub fn last_decision(&self) -> Option<&OracleDecision> {
        self.last.as_ref()
    }
}

/// The oracle's rule: the other action only when its branch is worth strictly more.
fn choose(p: Action, p_value: f64, other_value: f64, other: Action) -> Action {
    if other_value > p_value { other } else { p }
}

/// Who acts in an episode: a plain policy or the oracle.
pub enum Actor {
    Policy(Box<dyn ReplanPolicy>),
    Oracle(Oracle),
}

/// Builds one actor per worker thread.
pub type ActorFactory<'a> = dyn Fn() -> Result<Actor, ForkError> + Sync + 'a;

impl Actor {
    /// The strategy label.
    pub fn name(&self) -> String {
        match self {
            Actor::Policy(p) => p.name(),
            Actor::Oracle(o) => o.name().to_owned(),
        }
    }

    pub fn reset(&mut self, seed: u64) {
        match self {
            Actor::Policy(p) => p.reset(seed),
            Actor::Oracle(o) => o.reset(seed),
        }
    }

    /// The action for `env`'s current state.
    ///
    /// # Errors
    /// See [`Oracle::decide`].
    pub fn decide(&mut self, env: &ReplanEnv) -> Result<Action, ForkError> {
        match self {
            Actor::Policy(p) => Ok(p.act(&env.policy_context())),
            Actor::Oracle(o) => o.decide(env),
        }
    }
}

/// An actor factory: the oracle of `spec` continued by `policy`'s policies, or `policy` itself.
pub fn actor_factory<'a>(
    spec: Option<&'a OracleSpec>,
    policy: &'a PolicyFactory<'a>,
) -> impl Fn() -> Result<Actor, ForkError> + Sync + 'a {
    move || match spec {
        Some(s) => Oracle::new(s, policy()).map(Actor::Oracle),
        None => Ok(Actor::Policy(policy())),
    }
}

/// An actor factory for the oracle of `spec` with continuations from `continuation`.
pub fn oracle_factory<'a>(
    spec: &'a OracleSpec,
    continuation: &'a PolicyFactory<'a>,
) -> impl Fn() -> Result<Actor, ForkError> + Sync + 'a {
    move || Oracle::new(spec, continuation()).map(Actor::Oracle)
}

/// Runs one episode of `seed` with `actor`.
///
/// # Errors
/// Reset failures and [`ForkError::NotForkable`].
pub fn run_actor_episode(
    env: &mut ReplanEnv,
    actor: &mut Actor,
    seed: u64,
    map_label: &str,
    strategy: &str,
) -> Result<EpisodeRun, ForkError> {
    let t0 = Instant::now();
    actor.reset(seed);
    env.try_reset(seed)?;
    let mut decide = std::time::Duration::ZERO;
    while !env.is_done() {
        let t = Instant::now();
        let a = actor.decide(env)?;
        decide += t.elapsed();
        env.step_action(a);
    }
    Ok(episode_run(env, seed, map_label, strategy, t0, decide))
}

/// The oracle's evaluation of one cell: the same records as [`crate::run_cell`], in seed order.
///
/// # Errors
/// The first error in seed order.
pub fn run_oracle_cell(
    cell: &Cell<'_>,
    spec: &OracleSpec,
    continuation: &PolicyFactory<'_>,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<EpisodeRun>, ForkError> {
    let factory = oracle_factory(spec, continuation);
    par_episodes(
        cell,
        seeds,
        pool,
        &factory,
        &|env, actor, seed| run_actor_episode(env, actor, seed, &cell.map_label, &cell.strategy),
        on_episode,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_continuation() {
        use Action::{Keep, Replan};
        assert_eq!(choose(Keep, 0.5, 0.5, Replan), Keep);
        assert_eq!(choose(Replan, 0.0, 0.0, Keep), Replan);
        assert_eq!(choose(Keep, 0.5, 0.6, Replan), Replan);
        assert_eq!(choose(Replan, 0.7, 0.6, Keep), Replan);
    }
}

/// One oracle decision as a training example: the observation the decision was made on, the
/// oracle's label and both branch values.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledDecision {
    pub seed: u64,
    pub decision: u32,
    pub obs: [f32; replan_pomdp::OBS_DIM],
    pub decision_info: OracleDecision,
    /// The robot's own track summary at the decision
    /// ([`replan_strategies::lookahead::TrackFeatures`]), or empty when not asked for.
    pub tracks: Vec<f32>,
}

/// The track summary of one episode's decisions, when asked for.
fn track_summary(on: bool) -> Option<TrackFeatures> {
    on.then(TrackFeatures::new)
}

/// Plays the oracle's episodes of `seeds` and returns every decision with its observation, in
/// seed then decision order.
///
/// # Errors
/// The first error in seed order.
pub fn oracle_dataset(
    cell: &Cell<'_>,
    spec: &OracleSpec,
    continuation: &PolicyFactory<'_>,
    seeds: &[u64],
    track_features: bool,
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<LabelledDecision>, ForkError> {
    let make_oracle = || Oracle::new(spec, continuation());
    let episodes = par_episodes(
        cell,
        seeds,
        pool,
        &make_oracle,
        &|env, oracle, seed| {
            oracle.reset(seed);
            env.try_reset(seed)?;
            let mut tracks = track_summary(track_features);
            let mut out = Vec::new();
            while !env.is_done() {
                let obs = *env.observation();
                let decision = env.info().decisions;
                let summary = tracks.as_mut().map(|t| t.observe(&env.policy_context()));
                let a = oracle.decide(env)?;
                if let Some(d) = oracle.last_decision() {
                    out.push(LabelledDecision {
                        seed,
                        decision,
                        obs,
                        decision_info: *d,
                        tracks: summary.map(|s| s.to_vec()).unwrap_or_default(),
                    });
                }
                env.step_action(a);
            }
            Ok(out)
        },
        on_episode,
    )?;
    Ok(episodes.into_iter().flatten().collect())
}

/// Plays `policy`'s episodes of `seeds` and returns every decision with its observation and the
/// action taken (in seed then decision order), for imitating a strategy that is not the oracle
/// (a lookahead, a rule). Branch values are the policy's own scores where it gives them (a
/// lookahead's, [`ReplanPolicy::branch_values`]), else NaN; their ends are `horizon`.
///
/// # Errors
/// The first error in seed order.
pub fn policy_dataset(
    cell: &Cell<'_>,
    policy: &PolicyFactory<'_>,
    seeds: &[u64],
    track_features: bool,
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<LabelledDecision>, ForkError> {
    let unknown = BranchValue {
        end: replan_pomdp::BranchEnd::Horizon,
        value: f64::NAN,
        togo_m: f64::NAN,
        end_control_step: 0,
        end_decision: 0,
    };
    let episodes = par_episodes(
        cell,
        seeds,
        pool,
        &|| Ok(policy()),
        &|env, p, seed| {
            p.reset(seed);
            env.try_reset(seed)?;
            let mut tracks = track_summary(track_features);
            let mut out = Vec::new();
            while !env.is_done() {
                let obs = *env.observation();
                let decision = env.info().decisions;
                let summary = tracks.as_mut().map(|t| t.observe(&env.policy_context()));
                let a = p.act(&env.policy_context());
                let values = p.branch_values().map_or([unknown; 2], |v| {
                    v.map(|value| BranchValue { value, ..unknown })
                });
                out.push(LabelledDecision {
                    seed,
                    decision,
                    obs,
                    decision_info: OracleDecision {
                        action: a,
                        continuation_action: a,
                        values,
                    },
                    tracks: summary.map(|s| s.to_vec()).unwrap_or_default(),
                });
                env.step_action(a);
            }
            Ok(out)
        },
        on_episode,
    )?;
    Ok(episodes.into_iter().flatten().collect())
}
