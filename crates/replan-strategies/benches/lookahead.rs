//! The cost of one lookahead decision on one core (issue budget: a rung-3 decision at its
//! default settings at most 10 ms; a control step is 100 ms). The states are the decisions
//! 20..=60 (every 10th) of time-based episodes of seeds 0..4 on 16 pillars; each sample asks a
//! copy of the strategy, as it stood at that decision, for one action, at every state; the
//! median divided by the state count is the cost of a decision.

use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_pomdp::{EnvConfig, ReplanEnv, ReplanPolicy};
use replan_strategies::StrategySpec;

fn main() {
    divan::main();
}

/// (environment, the strategy's state) at recorded decisions, with the default planners.
fn states(name: &str) -> Vec<(ReplanEnv, Box<dyn ReplanPolicy>)> {
    states_with(name, EnvConfig::default())
}

/// [`states`] with the planners of `cfg`.
fn states_with(name: &str, cfg: EnvConfig) -> Vec<(ReplanEnv, Box<dyn ReplanPolicy>)> {
    let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
    let sc = Scenario::builtin_for_pillars(16).unwrap();
    let mut env = ReplanEnv::new(cfg, &sc, layer).unwrap();
    let spec: StrategySpec = name.parse().unwrap();
    let mut out = Vec::new();
    for seed in 0..4 {
        let mut look = spec.build().unwrap();
        let mut drive = replan_strategies::build_rule("time-based").unwrap();
        look.reset(seed);
        drive.reset(seed);
        env.try_reset(seed).unwrap();
        let mut k = 0;
        while !env.is_done() && k <= 60 {
            if k >= 20 && k % 10 == 0 {
                out.push((env.fork(), look.box_clone().unwrap()));
            }
            // The lookahead sees every decision (its tracker needs the scans); time-based drives.
            let _ = look.act(&env.policy_context());
            let a = drive.act(&env.policy_context());
            env.step_action(a);
            k += 1;
        }
    }
    out
}

#[divan::bench(args = [
    "lookahead:belief=tracked",
    "lookahead:belief=tracked:horizon=5",
    "lookahead:belief=visible",
    "lookahead:belief=truth",
    "lookahead:belief=tracked:samples=4",
    "lookahead:belief=tracked:continue=stuck-based",
    "lookahead:belief=tracked:continue=time-based",
], sample_count = 10, sample_size = 1)]
fn one_decision(bencher: divan::Bencher<'_, '_>, name: &str) {
    decide(bencher, name, states(name));
}

/// One `preview` decision (docs/metrics.md §6.3: one plan of the robot's own global planner)
/// with each global planner and DWA, at the same recorded decisions.
#[divan::bench(args = ["dijkstra", "prm", "rrt-star"], sample_count = 10, sample_size = 1)]
fn one_preview(bencher: divan::Bencher<'_, '_>, global: &str) {
    decide_with(bencher, "preview", global);
}

/// One tracked-rung decision with RRT\* + DWA, by the continuation its branches play (the
/// default no-replan plans at most once per branch; time-based replans RRT\* once a second in
/// each branch).
#[divan::bench(args = [
    "lookahead:belief=tracked",
    "lookahead:belief=tracked:continue=stuck-based",
    "lookahead:belief=tracked:continue=time-based",
], sample_count = 10, sample_size = 1)]
fn one_tracked_rrt_star(bencher: divan::Bencher<'_, '_>, name: &str) {
    decide_with(bencher, name, "rrt-star");
}

/// One tracked-rung decision with PRM + DWA (the replan branch builds a roadmap), by the
/// continuation its branches play.
#[divan::bench(args = [
    "lookahead:belief=tracked",
    "lookahead:belief=tracked:continue=time-based",
], sample_count = 10, sample_size = 1)]
fn one_tracked_prm(bencher: divan::Bencher<'_, '_>, name: &str) {
    decide_with(bencher, name, "prm");
}

/// `name`'s decisions with the global planner `global` and DWA.
fn decide_with(bencher: divan::Bencher<'_, '_>, name: &str, global: &str) {
    let cfg = EnvConfig {
        global: global.parse().unwrap(),
        ..EnvConfig::default()
    };
    decide(bencher, name, states_with(name, cfg));
}

fn decide(
    bencher: divan::Bencher<'_, '_>,
    name: &str,
    states: Vec<(ReplanEnv, Box<dyn ReplanPolicy>)>,
) {
    eprintln!("{name}: {} recorded decisions per sample", states.len());
    bencher.bench_local(|| {
        let mut acts = 0;
        for (env, policy) in &states {
            let mut p = policy.box_clone().unwrap();
            let _ = p.act(&env.policy_context());
            acts += 1;
        }
        acts
    });
}
