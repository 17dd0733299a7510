//! Counterfactual replay and the hindsight oracle on real episodes: the replay does not change
//! the played episode, reusing the played future equals playing the taken branch again, the
//! thread count changes nothing, the oracle has zero regret against its own continuation and
//! never ends worse than it, and on a toy corridor it replans exactly when the blocking
//! obstacle comes into view.

use std::sync::Arc;

mod common;

use common::blocked_corridor;
use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_eval::counterfactual::{
    CounterfactualConfig, CounterfactualEpisode, DecisionRow, run_counterfactual,
};
use replan_eval::{Actor, Cell, EpisodeRun, ForkError, Oracle, Outcome, run_cell, run_oracle_cell};
use replan_pomdp::{EnvConfig, ReplanPolicy};
use replan_strategies::{OracleSpec, build_rule};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn layer(n: u32) -> Arc<StaticLayer> {
    Arc::new(StaticLayer::new(pillar_map(n).unwrap()))
}

fn cell<'a>(sc: &'a Scenario, n: u32, strategy: &str) -> Cell<'a> {
    Cell {
        map_label: n.to_string(),
        scenario: sc,
        layer: layer(n),
        env: EnvConfig::default(),
        strategy: strategy.to_owned(),
    }
}

fn rule(name: &str) -> impl Fn() -> Box<dyn ReplanPolicy> + Sync + '_ {
    move || build_rule(name).unwrap()
}

fn replay(
    cell: &Cell<'_>,
    strategy: &str,
    continue_with: &str,
    cfg: &CounterfactualConfig,
    seeds: &[u64],
    threads: usize,
) -> Vec<CounterfactualEpisode> {
    let actor = || -> Result<Actor, ForkError> {
        match OracleSpec::parse(strategy) {
            Some(spec) => {
                let spec = spec.unwrap();
                Oracle::new(&spec, build_rule(&spec.continuation).unwrap()).map(Actor::Oracle)
            }
            None => Ok(Actor::Policy(build_rule(strategy).unwrap())),
        }
    };
    run_counterfactual(
        cell,
        &actor,
        &rule(continue_with),
        continue_with,
        cfg,
        seeds,
        &pool(threads),
        &|| {},
    )
    .unwrap()
}

fn rows(eps: &[CounterfactualEpisode]) -> Vec<DecisionRow> {
    eps.iter().flat_map(|e| e.decisions.clone()).collect()
}

/// The return of a played episode: its SGT when it reached the goal without collision, else 0.
fn episode_return(r: &EpisodeRun) -> f64 {
    if r.record.outcome == Outcome::Success && !r.record.collided {
        r.record.sgt
    } else {
        0.0
    }
}

#[test]
fn replay_leaves_the_played_episode_unchanged() {
    let sc = Scenario::builtin_for_pillars(16).unwrap();
    let c = cell(&sc, 16, "distance-based");
    let seeds = [0, 1, 2];
    let plain = run_cell(&c, &rule("distance-based"), &seeds, &pool(1), &|| {}).unwrap();
    let cfg = CounterfactualConfig {
        horizon: Some(4),
        ..CounterfactualConfig::default()
    };
    let cf = replay(&c, "distance-based", "distance-based", &cfg, &seeds, 1);
    for (p, e) in plain.iter().zip(&cf) {
        assert_eq!(p.record, e.run.record);
        assert_eq!(e.regret.decisions as usize, e.decisions.len());
    }
}

#[test]
fn reused_taken_branch_equals_playing_it_again() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let c = cell(&sc, 9, "time-based");
    for horizon in [Some(3), None] {
        let seeds: &[u64] = if horizon.is_some() { &[0, 1] } else { &[0] };
        let reuse = CounterfactualConfig {
            horizon,
            reuse_played: true,
        };
        let again = CounterfactualConfig {
            horizon,
            reuse_played: false,
        };
        let a = replay(&c, "time-based", "time-based", &reuse, seeds, 2);
        let b = replay(&c, "time-based", "time-based", &again, seeds, 2);
        assert!(!rows(&a).is_empty());
        assert_eq!(rows(&a), rows(&b), "horizon {horizon:?}");
        assert_eq!(
            a.iter().map(|e| e.regret.clone()).collect::<Vec<_>>(),
            b.iter().map(|e| e.regret.clone()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn thread_count_changes_nothing() {
    let sc = Scenario::builtin_for_pillars(16).unwrap();
    let c = cell(&sc, 16, "no-replan");
    let cfg = CounterfactualConfig {
        horizon: Some(5),
        ..CounterfactualConfig::default()
    };
    let seeds = [3, 4];
    let one = replay(&c, "no-replan", "time-based", &cfg, &seeds, 1);
    let two = replay(&c, "no-replan", "time-based", &cfg, &seeds, 2);
    // Everything but the wall-clock timings.
    let key = |eps: &[CounterfactualEpisode]| -> Vec<_> {
        eps.iter()
            .map(|e| (e.regret.clone(), e.decisions.clone(), e.run.record.clone()))
            .collect()
    };
    assert_eq!(key(&one), key(&two));
    // With a different continuation, the taken action is played, never reused, and the
    // regret is still never negative.
    assert!(rows(&one).iter().all(|r| r.regret >= 0.0));
}

#[test]
fn oracle_has_zero_regret_against_its_continuation() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    for (name, horizon) in [
        ("oracle:continue=time-based", None),
        ("oracle:continue=distance-based:horizon=6", Some(6)),
    ] {
        let spec = OracleSpec::parse(name).unwrap().unwrap();
        let c = cell(&sc, 9, name);
        let cfg = CounterfactualConfig {
            horizon,
            ..CounterfactualConfig::default()
        };
        let eps = replay(&c, name, &spec.continuation, &cfg, &[1], 1);
        let r = rows(&eps);
        assert!(!r.is_empty());
        assert!(r.iter().all(|d| d.regret == 0.0), "{name}");
        assert_eq!(eps[0].regret.other_better, 0);
    }
}

#[test]
fn oracle_never_ends_worse_than_its_continuation() {
    let sc = Scenario::builtin_for_pillars(16).unwrap();
    let spec = OracleSpec::parse("oracle:continue=time-based")
        .unwrap()
        .unwrap();
    let c = cell(&sc, 16, &spec.name());
    let seeds = [0, 1, 2, 3];
    let p = rule("time-based");
    let oracle = run_oracle_cell(&c, &spec, &p, &seeds, &pool(2), &|| {}).unwrap();
    let plain = run_cell(&c, &p, &seeds, &pool(2), &|| {}).unwrap();
    for (o, t) in oracle.iter().zip(&plain) {
        assert_eq!(o.record.strategy, "oracle:continue=time-based");
        assert!(
            episode_return(o) >= episode_return(t),
            "seed {}: oracle {} < time-based {}",
            o.record.seed,
            episode_return(o),
            episode_return(t)
        );
    }
}

#[test]
fn oracle_replans_when_the_blocking_obstacle_comes_into_view() {
    let sc = blocked_corridor();
    let spec = OracleSpec::parse("oracle:continue=no-replan")
        .unwrap()
        .unwrap();
    let c = cell(&sc, 4, &spec.name());
    let never = run_cell(&c, &rule("no-replan"), &[0], &pool(1), &|| {}).unwrap();
    assert_ne!(
        never[0].record.outcome,
        Outcome::Success,
        "the toy must block no-replan"
    );
    let cfg = CounterfactualConfig::default();
    let eps = replay(&c, &spec.name(), "no-replan", &cfg, &[0], 1);
    let e = &eps[0];
    assert_eq!(e.run.record.outcome, Outcome::Success);
    let first = e
        .decisions
        .iter()
        .position(|d| d.taken == "replan")
        .expect("the oracle replans");
    // Blind decisions: both branches end the same (the replan sees nothing new), so the tie
    // goes to the continuation's keep; the first replan is the first decision it pays off.
    for d in &e.decisions[..first] {
        assert_eq!((d.taken, d.best), ("keep", "tie"));
        assert_eq!(d.keep_value, 0.0);
    }
    let d = &e.decisions[first];
    assert_eq!(d.best, "replan");
    assert!(d.replan_value > 0.0 && d.keep_value == 0.0);
}
