//! Whole episodes of the POMDP on one core: the time-based strategy over 20 seeded 16-pillar
//! episodes (replans included), reported per control step by dividing the median by the steps.
//! Budget (docs/design.md §5): <= 100 us per control step (stretch 60 us); the original:
//! ~215 000 us. Measured quiet (docs/results.md, Speed): time-based 56.5 us, no-replan 26.3 us
//! per control step. `examples/profile_episodes.rs` runs the same workload for callgrind.

use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_pomdp::{EnvConfig, ReplanEnv};
use replan_strategies::build_rule;

fn main() {
    divan::main();
}

fn run_seeds(env: &mut ReplanEnv, strategy: &str, seeds: std::ops::Range<u64>) -> u64 {
    let mut policy = build_rule(strategy).unwrap();
    let mut steps = 0;
    for seed in seeds {
        policy.reset(seed);
        env.try_reset(seed).unwrap();
        while !env.is_done() {
            let a = policy.act(&env.policy_context());
            env.step_action(a);
        }
        steps += env.info().control_steps as u64;
    }
    steps
}

fn env16() -> ReplanEnv {
    let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
    ReplanEnv::new(
        EnvConfig::default(),
        &Scenario::builtin_for_pillars(16).unwrap(),
        layer,
    )
    .unwrap()
}

/// 20 episodes (seeds 0..20); the control-step count is fixed by the seeds and asserted.
#[divan::bench(args = ["time-based", "no-replan", "distance-based", "stuck-based", "time-with-patience"], sample_count = 5, sample_size = 1)]
fn twenty_episodes(bencher: divan::Bencher<'_, '_>, strategy: &str) {
    let mut env = env16();
    let expect = run_seeds(&mut env, strategy, 0..20);
    eprintln!("{strategy}: {expect} control steps in 20 episodes");
    bencher.bench_local(|| {
        let steps = run_seeds(&mut env, strategy, 0..20);
        assert_eq!(steps, expect);
        steps
    });
}
