//! One control step of DWA and MPC on the 16-pillar map, following a Dijkstra-like path
//! (docs/design.md §5: DWA <= 20 us per step). Each bench asserts the planner's output first.
//!
//! Run: `cargo bench -p nav-local`.

use std::f64::consts::FRAC_PI_2;

use divan::{Bencher, black_box};
use nav_local::{Dwa, LocalContext, LocalPlanner, Mpc, MpcConfig};
use nav_world::math::wrap_angle;
use nav_world::{BlockedGrid, Pose, Twist, Vec2, inflate_brute, pillar_map};

fn main() {
    divan::main();
}

fn map() -> BlockedGrid {
    inflate_brute(&pillar_map(16).unwrap(), 120)
}

/// North up the free corridor x = 6.25 between the first two pillar columns, 0.1 m steps,
/// then east along y = 12.55 between the second and third pillar rows: 350 points.
fn path() -> Vec<Vec2> {
    let mut p: Vec<Vec2> = (0..=115)
        .map(|k| Vec2::new(6.25, 1.0 + 0.1 * k as f64))
        .collect();
    p.extend((1..=5).map(|k| Vec2::new(6.25 + 0.1 * k as f64, 12.5 + 0.01 * k as f64)));
    p.extend((1..=172).map(|k| Vec2::new(6.75 + 0.1 * k as f64, 12.55)));
    p
}

fn ctx<'a>(
    map: &'a BlockedGrid,
    path: &'a [Vec2],
    pose: Pose,
    velocity: Twist,
) -> LocalContext<'a> {
    LocalContext {
        map,
        pose,
        velocity,
        goal: *path.last().unwrap(),
        path,
    }
}

/// States of a DWA drive along the path (every control step until the goal).
fn driven_states(map: &BlockedGrid, path: &[Vec2]) -> Vec<(Pose, Twist)> {
    let mut dwa = Dwa::default();
    let (mut pose, mut v) = (Pose::new(6.25, 1.0, FRAC_PI_2), Twist::default());
    let mut out = Vec::new();
    for _ in 0..500 {
        let o = dwa.step(&ctx(map, path, pose, v));
        if o.goal_reached {
            return out;
        }
        out.push((pose, v));
        v = o.command;
        let (s, c) = (libm::sin(pose.yaw), libm::cos(pose.yaw));
        pose = Pose::new(
            pose.x + (c * v.vx - s * v.vy) * 0.1,
            pose.y + (s * v.vx + c * v.vy) * 0.1,
            wrap_angle(pose.yaw + v.omega * 0.1),
        );
    }
    panic!("the DWA drive did not reach the goal");
}

/// One DWA step mid-corridor at cruising speed.
#[divan::bench]
fn dwa_step_corridor(bencher: Bencher<'_, '_>) {
    let (map, path) = (map(), path());
    let c = ctx(
        &map,
        &path,
        Pose::new(6.25, 5.0, FRAC_PI_2),
        Twist::new(2.0, 0.0, 0.0),
    );
    let mut dwa = Dwa::default();
    let out = dwa.step(&c);
    assert!(
        out.feasible && !out.goal_reached && out.command.vx > 1.5,
        "{out:?}"
    );
    bencher.bench_local(|| dwa.step(black_box(&c)));
}

/// DWA steps cycling through the states of a whole drive (start, corner, arrival).
#[divan::bench]
fn dwa_step_drive(bencher: Bencher<'_, '_>) {
    let (map, path) = (map(), path());
    let states = driven_states(&map, &path);
    assert!(states.len() > 100, "{}", states.len());
    let mut dwa = Dwa::default();
    let mut k = 0;
    bencher.bench_local(|| {
        let (pose, v) = states[k % states.len()];
        k += 1;
        dwa.step(black_box(&ctx(&map, &path, pose, v)))
    });
}

/// One MPC step mid-corridor (the random stream advances every call).
#[divan::bench]
fn mpc_step_corridor(bencher: Bencher<'_, '_>) {
    let (map, path) = (map(), path());
    let c = ctx(
        &map,
        &path,
        Pose::new(6.25, 5.0, FRAC_PI_2),
        Twist::new(2.0, 0.0, 0.0),
    );
    let mut mpc = Mpc::new(MpcConfig::default(), 1).unwrap();
    let out = mpc.step(&c);
    assert!(
        out.feasible && !out.goal_reached && out.command.vx > 0.5,
        "{out:?}"
    );
    bencher.bench_local(|| mpc.step(black_box(&c)));
}
