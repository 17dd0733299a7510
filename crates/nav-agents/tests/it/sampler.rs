//! The seeded sampler: ranges, the static fraction, determinism and draw order.

use nav_agents::{MotionModel, Scenario, ScenarioSampler, step_all};
use nav_world::rng::{stream, stream_rng};
use nav_world::{Pose, Vec2};

fn sampler(name: &str) -> ScenarioSampler {
    ScenarioSampler::new(&Scenario::builtin(name).unwrap()).unwrap()
}

#[test]
fn a_third_are_static_and_everything_lies_in_range() {
    let s = sampler("sixteen_pillar");
    let [ylo, yhi] = Scenario::builtin("sixteen_pillar").unwrap().obstacles.yaw;
    let mut rng = stream_rng(42, stream::SCENARIO);
    let mut n = 0usize;
    let mut stat = 0usize;
    let mut counts = [0usize; 3];
    while n < 10_000 {
        for o in s.sample_obstacles(&mut rng) {
            n += 1;
            assert!(
                (1.0..24.0).contains(&o.pos.x) && (1.0..24.0).contains(&o.pos.y),
                "{}",
                o.pos
            );
            assert!((ylo..yhi).contains(&o.yaw));
            assert_eq!(o.radius, 1.5);
            assert_eq!(o.vel, o.target_vel);
            counts[MotionModel::ALL.iter().position(|&m| m == o.model).unwrap()] += 1;
            if o.model == MotionModel::PointMass {
                assert!(o.is_static(), "{o:?}");
                stat += 1;
            } else {
                let v = o.target_vel;
                assert!((-1.0..1.0).contains(&v.x) && (-1.0..1.0).contains(&v.y));
                assert!((-1.0..1.0).contains(&o.omega));
                assert!(v != Vec2::ZERO && o.omega != 0.0);
            }
        }
    }
    let frac = stat as f64 / n as f64;
    assert!((frac - 1.0 / 3.0).abs() < 0.02, "static fraction {frac}");
    assert!(counts.iter().all(|&c| c > 3000), "{counts:?}");
}

#[test]
fn same_seed_same_draws_other_seed_other_draws() {
    let s = sampler("twenty_five_pillar");
    let a = s.sample(&mut stream_rng(7, stream::SCENARIO));
    let b = s.sample(&mut stream_rng(7, stream::SCENARIO));
    let c = s.sample(&mut stream_rng(8, stream::SCENARIO));
    assert_eq!(a, b);
    assert_ne!(a.obstacles, c.obstacles);
    assert_eq!(a.obstacles.len(), 10);
}

#[test]
fn starts_and_goals_are_candidates_with_all_of_them_drawn() {
    let sc = Scenario::builtin("nine_pillar").unwrap();
    let s = ScenarioSampler::new(&sc).unwrap();
    let mut rng = stream_rng(3, stream::SCENARIO);
    let (mut seen_s, mut seen_g) = ([0u32; 4], [0u32; 4]);
    for _ in 0..400 {
        let st = s.sample_start(&mut rng);
        let k = sc
            .start_candidates
            .iter()
            .position(|&[x, y, yaw]| Pose::new(x, y, yaw) == st)
            .unwrap();
        seen_s[k] += 1;
        let g = s.sample_goal(&mut rng);
        let k = sc
            .goal_candidates
            .iter()
            .position(|&[x, y]| Vec2::new(x, y) == g)
            .unwrap();
        seen_g[k] += 1;
    }
    assert!(
        seen_s.iter().chain(&seen_g).all(|&c| c > 60),
        "{seen_s:?} {seen_g:?}"
    );
}

#[test]
fn sample_draws_start_then_obstacles_then_goal() {
    let s = sampler("sixteen_pillar");
    let draw = s.sample(&mut stream_rng(11, stream::SCENARIO));
    let mut rng = stream_rng(11, stream::SCENARIO);
    let start = s.sample_start(&mut rng);
    let obstacles = s.sample_obstacles(&mut rng);
    let goal = s.sample_goal(&mut rng);
    assert_eq!(
        (draw.start, draw.goal, draw.obstacles),
        (start, goal, obstacles)
    );
}

#[test]
fn variants_draw_only_their_models() {
    let mut rng = stream_rng(5, stream::SCENARIO);
    for o in sampler("sixteen_pillar_static").sample_obstacles(&mut rng) {
        assert!(o.is_static());
    }
    for o in sampler("sixteen_pillar_dynamic").sample_obstacles(&mut rng) {
        assert_ne!(o.model, MotionModel::PointMass);
    }
    assert!(
        sampler("sixteen_pillar_obs0")
            .sample_obstacles(&mut rng)
            .is_empty()
    );
}

#[test]
fn sampler_rejects_a_hand_built_invalid_scenario() {
    let mut sc = Scenario::builtin("sixteen_pillar").unwrap();
    sc.obstacles.models.clear();
    assert!(ScenarioSampler::new(&sc).is_err());
}

#[test]
fn sampled_static_obstacles_stay_put_in_a_run() {
    let s = sampler("sixteen_pillar");
    let mut obs = s.sample_obstacles(&mut stream_rng(9, stream::SCENARIO));
    let before = obs.clone();
    for k in 0..300 {
        step_all(
            &mut obs,
            Vec2::new(1.0 + 0.07 * k as f64, 1.0 + 0.07 * k as f64),
            0.1,
        );
    }
    for (a, b) in before.iter().zip(&obs) {
        // The yaw of a static obstacle still goes through atan2(sin, cos) every step, as in
        // the original, which may move it by an ulp; the position is exact.
        let still = a.pos == b.pos && (a.yaw - b.yaw).abs() < 1e-12;
        assert_eq!(a.is_static(), still, "{a:?} -> {b:?}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// Whatever valid ranges a file gives, every drawn value lies inside them.
    #[test]
    fn draws_stay_inside_arbitrary_ranges(
        seed in 0u64..1_000_000,
        ranges in proptest::collection::vec((-50.0f64..50.0, 0.0f64..10.0), 6),
        count in 0u32..20,
    ) {
        let mut sc = Scenario::builtin("sixteen_pillar").unwrap();
        let r: Vec<[f64; 2]> = ranges.iter().map(|&(lo, w)| [lo, lo + w]).collect();
        let o = &mut sc.obstacles;
        (o.x, o.y, o.yaw, o.vx, o.vy, o.omega, o.count) = (r[0], r[1], r[2], r[3], r[4], r[5], count);
        o.models = vec![MotionModel::SocialForce, MotionModel::ReactiveStop];
        let s = ScenarioSampler::new(&sc).unwrap();
        let obs = s.sample_obstacles(&mut stream_rng(seed, stream::SCENARIO));
        proptest::prop_assert_eq!(obs.len(), count as usize);
        let inside = |v: f64, [lo, hi]: [f64; 2]| lo <= v && v <= hi;
        for ob in obs {
            proptest::prop_assert!(inside(ob.pos.x, r[0]) && inside(ob.pos.y, r[1]) && inside(ob.yaw, r[2]));
            proptest::prop_assert!(inside(ob.target_vel.x, r[3]) && inside(ob.target_vel.y, r[4]));
            proptest::prop_assert!(inside(ob.omega, r[5]));
        }
    }
}
