use std::collections::BTreeSet;

use nav_agents::Scenario;
use replan_pomdp::{EnvConfig, ReplanEnv};

use crate::common::layer;

/// On the bare 16-pillar map only the three diagonal pairs of docs/original-behaviour.md §2.3 pass
/// the feasibility loop
/// (goal (21,21) is inside a pillar; adjacent corners are below 25 m).
#[test]
fn bare_sixteen_pillar_accepts_only_three_pairs() {
    let mut sc = Scenario::builtin_for_pillars(16).unwrap();
    sc.obstacles.count = 0;
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer(16)).unwrap();
    let mut pairs = BTreeSet::new();
    let mut rejected = 0;
    for seed in 0..40 {
        env.try_reset(seed).unwrap();
        rejected += env.info().rejected_draws;
        let start = env.reset_path()[0];
        let goal = env.goal();
        pairs.insert((start.x as i64, start.y as i64, goal.x as i64, goal.y as i64));
    }
    let expect: BTreeSet<_> = [(24, 24, 1, 1), (1, 24, 24, 1), (24, 1, 1, 24)]
        .into_iter()
        .collect();
    assert_eq!(pairs, expect);
    // 16 ordered pairs are drawn uniformly and 3 pass: most draws are rejected
    assert!(rejected > 40 * 3, "rejected {rejected}");
}

/// Optimal lengths at reset match docs/original-behaviour.md §2.3 within 0.2 m.
#[test]
fn optimal_lengths_of_the_accepted_pairs() {
    let mut sc = Scenario::builtin_for_pillars(16).unwrap();
    sc.obstacles.count = 0;
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer(16)).unwrap();
    for seed in 0..12 {
        env.try_reset(seed).unwrap();
        let ol = env.info().ol_m;
        let g = env.goal();
        let expect = match (g.x as i64, g.y as i64) {
            (1, 1) => 35.39,
            (24, 1) => 35.73,
            (1, 24) => 35.74,
            other => panic!("unexpected goal {other:?}"),
        };
        assert!(
            (ol - expect).abs() < 0.2,
            "seed {seed}: OL {ol} vs {expect}"
        );
        assert!((env.info().ot_s - ol / 4.01f64.sqrt()).abs() < 1e-9);
    }
}
