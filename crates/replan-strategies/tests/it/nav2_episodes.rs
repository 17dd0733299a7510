//! Nav2 strategies in whole episodes: deterministic, and their parameters act as they should.

use replan_pomdp::EnvConfig;
use replan_strategies::StrategySpec;

use crate::common;

fn replans(strategy: &str, seeds: std::ops::Range<u64>) -> Vec<u32> {
    let mut p = strategy.parse::<StrategySpec>().unwrap().build().unwrap();
    let mut env = common::env(16, EnvConfig::default());
    seeds
        .map(|s| {
            common::run(&mut env, p.as_mut(), s);
            env.info().replans
        })
        .collect()
}

#[test]
fn every_nav2_strategy_is_deterministic() {
    for s in [
        "nav2-rate",
        "nav2-distance",
        "nav2-speed",
        "nav2-path-expiring",
        "nav2-path-invalid",
        "nav2-consistent",
    ] {
        assert_eq!(replans(s, 0..2), replans(s, 0..2), "{s}");
    }
}

#[test]
fn faster_rates_and_shorter_timers_replan_more() {
    let total = |s: &str| replans(s, 0..3).iter().sum::<u32>();
    let (slow, fast) = (total("nav2-rate:hz=0.2"), total("nav2-rate:hz=10"));
    assert!(fast > 2 * slow, "hz=10: {fast}, hz=0.2: {slow}");
    let (long, short) = (
        total("nav2-path-expiring:seconds=20"),
        total("nav2-path-expiring:seconds=2"),
    );
    assert!(short > 2 * long, "2 s: {short}, 20 s: {long}");
}
