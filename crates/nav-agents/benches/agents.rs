//! One control step of the paper's ten obstacles (mixed models), as the simulator runs it.
//! The output is checked, so a broken model cannot make the bench look fast.

use nav_agents::{MotionModel, Obstacle, Scenario, ScenarioSampler, step_all};
use nav_world::Vec2;
use nav_world::rng::{stream, stream_rng};

fn main() {
    divan::main();
}

/// Ten seeded obstacles of the 16-pillar scenario, with every model present.
fn obstacles() -> Vec<Obstacle> {
    let s = ScenarioSampler::new(&Scenario::builtin("sixteen_pillar").expect("builtin"))
        .expect("valid");
    let mut seed = 0;
    loop {
        let obs = s.sample_obstacles(&mut stream_rng(seed, stream::SCENARIO));
        if MotionModel::ALL
            .iter()
            .all(|m| obs.iter().any(|o| o.model == *m))
        {
            return obs;
        }
        seed += 1;
    }
}

#[divan::bench]
fn step_ten_obstacles(bencher: divan::Bencher<'_, '_>) {
    let start = obstacles();
    let robot = Vec2::new(12.4, 12.4);
    // The reference result, computed once outside the timed loop.
    let mut expected = start.clone();
    step_all(&mut expected, robot, 0.1);
    assert!(
        expected.iter().zip(&start).any(|(a, b)| a.pos != b.pos),
        "nothing moved"
    );
    bencher
        .with_inputs(|| start.clone())
        .bench_local_values(|mut obs| {
            step_all(divan::black_box(&mut obs), divan::black_box(robot), 0.1);
            assert_eq!(obs, expected);
            obs
        });
}
