//! The lookahead strategies against the oracle: with the true state and no horizon the lookahead
//! plays the oracle's episodes exactly, and on a toy corridor the visible-truth rung differs
//! from the truth rung exactly while the blocking obstacle is out of the lidar's view.

use std::sync::Arc;

mod common;

use common::blocked_corridor;
use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_eval::{Cell, run_cell, run_oracle_cell};
use replan_pomdp::{EnvConfig, ReplanEnv, ReplanPolicy};
use replan_strategies::lookahead::Lookahead;
use replan_strategies::{OracleSpec, StrategySpec, build_rule};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn cell<'a>(sc: &'a Scenario, n: u32, strategy: &str) -> Cell<'a> {
    Cell {
        map_label: n.to_string(),
        scenario: sc,
        layer: Arc::new(StaticLayer::new(pillar_map(n).unwrap())),
        env: EnvConfig::default(),
        strategy: strategy.to_owned(),
    }
}

fn strategy(name: &str) -> Box<dyn ReplanPolicy> {
    name.parse::<StrategySpec>().unwrap().build().unwrap()
}

#[test]
fn truth_to_the_end_plays_the_oracles_episodes() {
    let sc = Scenario::builtin_for_pillars(16).unwrap();
    let spec = OracleSpec::parse("oracle").unwrap().unwrap();
    let seeds = [0, 1, 2, 3, 4, 5];
    let continuation = || build_rule("time-based").unwrap();
    let c = cell(&sc, 16, "same");
    let oracle = run_oracle_cell(&c, &spec, &continuation, &seeds, &pool(2), &|| {}).unwrap();
    let name = "lookahead:belief=truth:horizon=end";
    let look = run_cell(&c, &|| strategy(name), &seeds, &pool(2), &|| {}).unwrap();
    for (o, l) in oracle.iter().zip(&look) {
        assert_eq!(o.record, l.record, "seed {}", o.record.seed);
    }
}

#[test]
fn lookahead_episodes_do_not_depend_on_the_thread_count() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let name = "lookahead:belief=tracked:samples=2:horizon=2";
    let c = cell(&sc, 9, name);
    let seeds = [7, 8, 9];
    let one = run_cell(&c, &|| strategy(name), &seeds, &pool(1), &|| {}).unwrap();
    let two = run_cell(&c, &|| strategy(name), &seeds, &pool(2), &|| {}).unwrap();
    let records =
        |v: &[replan_eval::EpisodeRun]| v.iter().map(|r| r.record.clone()).collect::<Vec<_>>();
    assert_eq!(records(&one), records(&two));
}

fn look(name: &str) -> Lookahead {
    match name.parse::<StrategySpec>().unwrap() {
        StrategySpec::Lookahead(spec) => {
            Lookahead::new(*spec.clone(), build_rule(&spec.continuation).unwrap()).unwrap()
        }
        _ => unreachable!(),
    }
}

#[test]
fn visible_truth_differs_from_truth_only_while_the_obstacle_is_hidden() {
    let sc = blocked_corridor();
    let layer = Arc::new(StaticLayer::new(pillar_map(4).unwrap()));
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer).unwrap();
    env.try_reset(0).unwrap();
    let mut truth = look("lookahead:belief=truth:horizon=end:continue=no-replan");
    let mut visible = look("lookahead:belief=visible:memory=0:horizon=end:continue=no-replan");
    truth.reset(0);
    visible.reset(0);
    let (mut hidden, mut shown) = (0, 0);
    while !env.is_done() {
        let ctx = env.policy_context();
        let in_view = replan_strategies::lookahead::seen_by_scan(
            env.simulator().obstacles(),
            ctx.costmap.hits,
            &ctx.costmap.layer.grid,
            env.simulator().merged().radius_px(),
        )[0];
        let a = truth.act(&ctx);
        let _ = visible.act(&ctx);
        let (st, sv) = (
            truth.last_decision().unwrap().scores,
            visible.last_decision().unwrap().scores,
        );
        if in_view {
            assert_eq!(st, sv, "the obstacle is in view: one world");
            shown += 1;
        } else if shown == 0 {
            // Blind: truth knows both branches fail (the planner cannot see the obstacle yet);
            // the visible rung sees an empty corridor that both branches cross.
            assert!(sv[0] > 0.0 && st[0] == 0.0, "{st:?} {sv:?}");
            hidden += 1;
        }
        env.step_action(a);
    }
    assert!(hidden > 0 && shown > 0, "hidden {hidden} shown {shown}");
}
