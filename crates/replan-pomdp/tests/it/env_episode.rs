use replan_pomdp::{EnvConfig, EpisodeEnd, Fidelity};
use replan_strategies::build_rule;

use crate::common::{env, run};

/// docs/original-behaviour.md §12.3: a collision during a replan's 9 old-path steps is "lost" when
/// the extra control
/// step leaves the collision zone. Seed 56 (16 pillars, time-based) is such an episode: it goes
/// on to reach the goal in the original, and ends in a collision with the option off.
#[test]
fn collision_lost_in_a_replan_step() {
    let mut p = build_rule("time-based").unwrap();
    let mut e = env(16, EnvConfig::default());
    run(&mut e, p.as_mut(), 56);
    assert_eq!(e.info().lost_collisions, 1);
    assert_eq!(e.info().end, Some(EpisodeEnd::Success));
    let fidelity = Fidelity {
        replan_collision_lost: false,
        ..Fidelity::original()
    };
    let mut e = env(
        16,
        EnvConfig {
            fidelity,
            ..EnvConfig::default()
        },
    );
    run(&mut e, p.as_mut(), 56);
    assert_eq!(e.info().lost_collisions, 0);
    assert_eq!(e.info().end, Some(EpisodeEnd::Collision));
}

/// Same seed, same episode; a different seed, a different one.
#[test]
fn episodes_are_deterministic() {
    let mut p = build_rule("distance-based").unwrap();
    let mut e = env(9, EnvConfig::default());
    run(&mut e, p.as_mut(), 4);
    let a = (e.info().clone(), *e.observation());
    run(&mut e, p.as_mut(), 5);
    let b = e.info().clone();
    let mut e2 = env(9, EnvConfig::default());
    run(&mut e2, p.as_mut(), 4);
    assert_eq!(a, (e2.info().clone(), *e2.observation()));
    assert_ne!(a.0, b);
}
