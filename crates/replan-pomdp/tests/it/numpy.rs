//! `rng = "numpy"`: a few of the original's accepted scenarios inlined (the full vectors are
//! checked by scripts/crosscheck.sh), and the bounded feasibility loop.

use std::sync::Arc;

use nav_agents::{MotionModel, Scenario};
use nav_world::{Cell, GridGeometry, OccupancyGrid, StaticLayer, Vec2, occ};
use replan_pomdp::{EnvConfig, EnvError, ReplanEnv, RngSource};

use crate::common::layer;

fn numpy_env(pillars: u32) -> ReplanEnv {
    let sc = Scenario::builtin_for_pillars(pillars).unwrap();
    let cfg = EnvConfig {
        rng: RngSource::NumPy,
        ..EnvConfig::default()
    };
    ReplanEnv::new(cfg, &sc, layer(pillars)).unwrap()
}

/// Sixteen pillars, seed 0 of the original: 7 rejected candidates, then start corner 0, goal
/// corner 1, and these obstacles and OL (bit for bit).
#[test]
fn seed_0_on_16_pillars_is_the_originals_scenario() {
    let mut env = numpy_env(16);
    let found = env.find_scenario(0).unwrap();
    assert_eq!(found.rejected, 7);
    let r = found.rejections;
    assert_eq!(
        (r.start_blocked, r.goal_blocked, r.no_path, r.too_short),
        (2, 2, 2, 1)
    );
    assert_eq!(found.draw.start.pos(), Vec2::new(1.0, 1.0));
    assert_eq!(found.draw.goal, Vec2::new(1.0, 24.0));
    assert_eq!(found.length, 28.48310122170467);
    let o = &found.draw.obstacles;
    assert_eq!(o.len(), 10);
    assert_eq!(o[0].model, MotionModel::SocialForce);
    assert_eq!(o[0].pos, Vec2::new(1.3233589584249725, 3.5701997519700175));
    assert_eq!(o[0].yaw, -2.1276149085702274);
    assert_eq!(
        o[0].target_vel,
        Vec2::new(-0.2926445759611722, -0.9761805233179643)
    );
    assert_eq!(o[0].omega, 0.8598150473273567);
    assert_eq!(o[3].model, MotionModel::PointMass);
    assert_eq!((o[3].target_vel, o[3].omega), (Vec2::ZERO, 0.0));
    assert_eq!(o[7].model, MotionModel::ReactiveStop);
    assert_eq!(o[9].pos, Vec2::new(8.513093455422212, 20.70114889171149));
    // The feasibility path (26 tie words, 308 cells) and the reset step's (26, 308).
    assert_eq!(found.legacy_words_before, Some(0));
    assert_eq!(found.path.len(), 308);
    env.try_reset(0).unwrap();
    assert_eq!(env.numpy_tie_words(), Some(52));
    assert_eq!(env.path().len(), 308);
}

#[test]
fn numpy_and_chacha_draw_different_scenarios_and_numpy_seeds_are_bounded() {
    let mut n = numpy_env(16);
    let mut c = crate::common::env(16, EnvConfig::default());
    let a = n.find_scenario(0).unwrap().draw;
    let b = c.find_scenario(0).unwrap().draw;
    assert_ne!(a.obstacles, b.obstacles);
    assert_eq!(c.numpy_tie_words(), None);
    let e = n.try_reset(1 << 32).unwrap_err();
    assert!(matches!(e, EnvError::NumpySeed { .. }), "{e}");
}

/// A 10 m map cut in two by a wall: the goal is never reachable, so the loop ends with an
/// error that names the rule and the counts.
#[test]
fn an_unreachable_goal_ends_with_the_rule_that_rejected_every_draw() {
    let geom = GridGeometry {
        width: 100,
        height: 100,
        resolution: 0.1,
        origin: Vec2::ZERO,
    };
    let mut grid = OccupancyGrid::new_free(geom);
    for j in 0..100 {
        for i in 48..52 {
            grid.set(Cell::new(i, j), occ::OCCUPIED);
        }
    }
    let mut sc = Scenario::builtin_for_pillars(16).unwrap();
    sc.start_candidates = vec![[2.0, 5.0, 0.0]];
    sc.goal_candidates = vec![[8.0, 5.0], [8.0, 3.0]];
    sc.min_path_length_ratio = 0.0;
    sc.obstacles.count = 0;
    let layer = Arc::new(StaticLayer::new(grid));
    for rng in [RngSource::ChaCha, RngSource::NumPy] {
        let cfg = EnvConfig {
            rng,
            max_reset_attempts: 2000,
            ..EnvConfig::default()
        };
        let mut env = ReplanEnv::new(cfg, &sc, layer.clone()).unwrap();
        let e = env.try_reset(3).unwrap_err();
        let EnvError::Infeasible {
            attempts,
            rejections,
            ..
        } = &e
        else {
            panic!("{e}");
        };
        assert_eq!(*attempts, 2000);
        assert_eq!(rejections.no_path, 2000);
        let msg = e.to_string();
        assert!(msg.starts_with("the input cannot give a scenario"), "{msg}");
        assert!(msg.contains("mostly by rule \"goal unreachable\""), "{msg}");
        assert!(msg.contains("goal unreachable 2000"), "{msg}");
        assert!(!msg.contains('\n'));
    }
}
