//! Behaviour of DWA and MPC through the public API: windows, candidate order, fallbacks, goal
//! test, corridor following, determinism, and bit-exact agreement with plain reference
//! implementations of docs/original-behaviour.md §7.1 / 7.2 (which proves the pruning changes no
//! result).

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;

use nav_local::{
    Dwa, DwaConfig, DynamicWindow, LocalContext, LocalOutput, LocalPlanner, Mpc, MpcConfig,
};
use nav_world::math::{norm, wrap_angle};
use nav_world::rng::{self, stream};
use nav_world::{
    BlockedGrid, Cell, GridGeometry, Pose, Twist, Vec2, blocked, inflate_brute, pillar_map,
};

fn pillars16() -> &'static BlockedGrid {
    static MAP: OnceLock<BlockedGrid> = OnceLock::new();
    MAP.get_or_init(|| inflate_brute(&pillar_map(16).unwrap(), 120))
}

/// Points from `a` to `b` (inclusive) in steps of `step` metres.
fn segment(a: Vec2, b: Vec2, step: f64) -> Vec<Vec2> {
    let n = (norm(b - a) / step).round().max(1.0) as usize;
    (0..=n)
        .map(|k| a + (b - a) * (k as f64 / n as f64))
        .collect()
}

/// The free corridor between the first and second pillar columns of the 16-pillar map
/// (free cells i = 52 ..= 72, so x in [5.2, 7.3)), followed north.
fn corridor_path() -> Vec<Vec2> {
    segment(Vec2::new(6.25, 1.0), Vec2::new(6.25, 24.0), 0.1)
}

/// An L-shaped, Dijkstra-like path: north up the corridor, a short diagonal, then east along
/// the corridor between the second and third pillar rows (free j = 115 ..= 135).
fn l_path() -> Vec<Vec2> {
    let mut p = segment(Vec2::new(6.25, 1.0), Vec2::new(6.25, 12.05), 0.1);
    p.pop();
    let mut d = segment(Vec2::new(6.25, 12.05), Vec2::new(6.75, 12.55), 0.1414);
    d.pop();
    p.extend(d);
    p.extend(segment(Vec2::new(6.75, 12.55), Vec2::new(24.0, 12.55), 0.1));
    p
}

fn ctx<'a>(
    map: &'a BlockedGrid,
    pose: Pose,
    velocity: Twist,
    path: &'a [Vec2],
) -> LocalContext<'a> {
    LocalContext {
        map,
        pose,
        velocity,
        goal: *path.last().unwrap_or(&Vec2::ZERO),
        path,
    }
}

/// The simulator's kinematics (docs/original-behaviour.md §4.1), written out independently.
fn integrate(p: Pose, u: Twist, dt: f64) -> Pose {
    let (s, c) = (libm::sin(p.yaw), libm::cos(p.yaw));
    Pose::new(
        p.x + (c * u.vx - s * u.vy) * dt,
        p.y + (s * u.vx + c * u.vy) * dt,
        wrap_angle(p.yaw + u.omega * dt),
    )
}

fn free_map(w: usize, h: usize) -> BlockedGrid {
    BlockedGrid::new_free(GridGeometry {
        width: w,
        height: h,
        resolution: 0.1,
        origin: Vec2::ZERO,
    })
}

/// Everything blocked except the cell of `free`.
fn pocket(free: Vec2) -> BlockedGrid {
    let mut m = free_map(40, 40);
    m.cells.fill(blocked::BAND);
    let c = m.geom.world_to_cell(free);
    let k = m.geom.idx(c);
    m.cells[k] = blocked::FREE;
    m
}

// ----------------------------------------------------------------------------------------------
// DWA
// ----------------------------------------------------------------------------------------------

#[test]
fn dynamic_window_bounds_at_several_velocities() {
    let cfg = DwaConfig::default();
    let cases = [
        (
            Twist::new(0.0, 0.0, 0.0),
            [0.0, 0.25],
            [-0.1, 0.1],
            [-0.4, 0.4],
        ),
        (
            Twist::new(1.0, 0.0, 0.2),
            [0.75, 1.25],
            [-0.1, 0.1],
            [-0.2, 0.6],
        ),
        (
            Twist::new(1.9, 0.05, 1.8),
            [1.65, 2.0],
            [-0.1, 0.1],
            [1.4, 2.0],
        ),
        (
            Twist::new(0.1, -0.1, -1.9),
            [0.0, 0.35],
            [-0.1, 0.1],
            [-2.0, -1.5],
        ),
    ];
    for (v, vx, vy, om) in cases {
        let w = DynamicWindow::new(&cfg, v);
        for (got, want) in [(w.vx, vx), (w.vy, vy), (w.omega, om)] {
            assert!(
                (got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12,
                "{v:?}: {got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn candidate_index_is_omega_slowest_vy_fastest() {
    let mut dwa = Dwa::default();
    let v = Twist::new(1.0, 0.02, -0.3);
    let w = dwa.window(v);
    let lin = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i == n - 1 {
                    hi
                } else {
                    i as f64 * ((hi - lo) / (n - 1) as f64) + lo
                }
            })
            .collect()
    };
    let (vxs, vys, oms) = (
        lin(w.vx[0], w.vx[1], 5),
        lin(w.vy[0], w.vy[1], 3),
        lin(w.omega[0], w.omega[1], 8),
    );
    let cands = dwa.candidates(v);
    assert_eq!(cands.len(), 120);
    for (iom, &om) in oms.iter().enumerate() {
        for (ivx, &vx) in vxs.iter().enumerate() {
            for (ivy, &vy) in vys.iter().enumerate() {
                let idx = iom * 15 + ivx * 3 + ivy;
                assert_eq!(cands[idx], Twist::new(vx, vy, om), "index {idx}");
                assert_eq!(dwa.decode(idx), (ivx, ivy, iom));
            }
        }
    }
    assert_eq!(cands[0], Twist::new(w.vx[0], w.vy[0], w.omega[0]));
    assert_eq!(cands[119], Twist::new(w.vx[1], w.vy[1], w.omega[1]));
}

#[test]
fn tied_candidates_resolve_to_the_first_index() {
    // Degenerate yaw-rate and lateral windows: the 8 x 3 candidates sharing a vx are exact
    // duplicates, so the best vx (the fastest, toward the sub-goal) ties 24 times. The first
    // minimum is i_omega = 0, i_vy = 0, i.e. index 4 * 3 = 12 (it would be 96 if vx were slowest).
    let cfg = DwaConfig {
        vy_limits: [0.0, 0.0],
        omega_limits: [0.0, 0.0],
        ..DwaConfig::default()
    };
    let mut dwa = Dwa::new(cfg).unwrap();
    let map = free_map(250, 40);
    let path = segment(Vec2::new(1.0, 2.0), Vec2::new(20.0, 2.0), 0.1);
    let out = dwa.step(&ctx(
        &map,
        Pose::new(1.0, 2.0, 0.0),
        Twist::default(),
        &path,
    ));
    assert_eq!(dwa.last_best_index(), Some(12));
    assert_eq!(out.command, Twist::new(0.25, 0.0, 0.0));
    assert!(out.feasible && !out.goal_reached);
}

#[test]
fn dwa_all_infeasible_commands_the_window_minimum() {
    let start = Vec2::new(2.05, 2.05);
    let map = pocket(start);
    let path = segment(start, Vec2::new(3.5, 2.05), 0.1);
    let mut dwa = Dwa::default();
    let out = dwa.step(&ctx(
        &map,
        Pose::new(start.x, start.y, 0.3),
        Twist::new(1.0, 0.0, 0.2),
        &path,
    ));
    assert!(!out.feasible && !out.goal_reached);
    assert_eq!(dwa.last_best_index(), Some(0));
    assert_eq!(
        out.command,
        Twist::new(1.0 - 2.5 * 0.1, -0.1, 0.2 - 4.0 * 0.1)
    );
    let c = out.command;
    assert!(
        (c.vx - 0.75).abs() < 1e-15 && c.vy == -0.1 && (c.omega + 0.2).abs() < 1e-15,
        "{c:?}"
    );
    // Above 0.4 rad/s the fallback keeps turning counter-clockwise, slower.
    let out = dwa.step(&ctx(
        &map,
        Pose::new(start.x, start.y, 0.3),
        Twist::new(1.0, 0.05, 1.0),
        &path,
    ));
    assert!(!out.feasible);
    assert_eq!(out.command, Twist::new(0.75, -0.1, 1.0 - 4.0 * 0.1));
}

#[test]
fn goal_test_and_empty_path_stop_both_planners() {
    let map = free_map(100, 100);
    let path = segment(Vec2::new(1.0, 5.0), Vec2::new(8.0, 5.0), 0.1);
    let goal = Vec2::new(8.0, 5.0);
    let mut planners: Vec<Box<dyn LocalPlanner>> = vec![
        Box::new(Dwa::default()),
        Box::new(Mpc::new(MpcConfig::default(), 1).unwrap()),
    ];
    for p in &mut planners {
        let near = Pose::new(goal.x - 0.999, goal.y, 0.0);
        let out = p.step(&LocalContext {
            goal,
            ..ctx(&map, near, Twist::new(1.0, 0.0, 0.5), &path)
        });
        assert_eq!(
            out,
            LocalOutput {
                command: Twist::default(),
                goal_reached: true,
                sub_goal_index: 0,
                feasible: true
            }
        );
        // Exactly 1 m away is not reached (strict <).
        let at = Pose::new(goal.x - 1.0, goal.y, 0.0);
        let out = p.step(&LocalContext {
            goal,
            ..ctx(&map, at, Twist::new(1.0, 0.0, 0.0), &path)
        });
        assert!(
            !out.goal_reached && out.feasible && out.command.vx > 0.0,
            "{} {out:?}",
            p.name()
        );
        // The original's None-path shortcut.
        let out = p.step(&ctx(&map, Pose::new(2.0, 2.0, 0.0), Twist::default(), &[]));
        assert!(out.goal_reached && out.command == Twist::default());
    }
}

/// Drives `planner` with the original's kinematics (docs/original-behaviour.md §4.1); returns
/// the steps to the goal. Panics if a pose enters a blocked cell or the goal is not reached
/// within `max_steps`.
fn drive(
    planner: &mut dyn LocalPlanner,
    map: &BlockedGrid,
    path: &[Vec2],
    start: Pose,
    max_steps: usize,
) -> usize {
    let (mut pose, mut vel) = (start, Twist::default());
    for step in 0..max_steps {
        assert!(
            !map.is_blocked_world(pose.pos()),
            "{} entered a blocked cell at step {step}: {pose:?}",
            planner.name()
        );
        let out = planner.step(&ctx(map, pose, vel, path));
        if out.goal_reached {
            assert!(norm(pose.pos() - *path.last().unwrap()) < 1.0);
            return step;
        }
        vel = out.command;
        pose = integrate(pose, vel, 0.1);
    }
    panic!(
        "{} did not reach the goal in {max_steps} steps: {pose:?}",
        planner.name()
    );
}

#[test]
fn dwa_follows_the_corridor_to_the_goal() {
    let path = corridor_path();
    let steps = drive(
        &mut Dwa::default(),
        pillars16(),
        &path,
        Pose::new(6.25, 1.0, FRAC_PI_2),
        300,
    );
    // 22 m at up to 2 m/s: at least 110 steps.
    assert!((110..200).contains(&steps), "{steps}");
}

#[test]
fn dwa_turns_the_corner_of_an_l_path() {
    let path = l_path();
    let steps = drive(
        &mut Dwa::default(),
        pillars16(),
        &path,
        Pose::new(6.25, 1.0, 0.0),
        400,
    );
    assert!(steps > 100, "{steps}");
}

#[test]
fn dwa_rejects_bad_configs_with_the_field_name() {
    let err = Dwa::new(DwaConfig {
        samples: [5, 0, 8],
        ..DwaConfig::default()
    })
    .unwrap_err();
    assert_eq!(err.field, "samples");
    let err = Dwa::new(DwaConfig {
        vx_limits: [1.0, 0.0],
        ..DwaConfig::default()
    })
    .unwrap_err();
    assert!(
        err.to_string().starts_with("dwa config: field `vx_limits`"),
        "{err}"
    );
    let err = Dwa::new(DwaConfig {
        sub_goal_angle_bias: -1.0,
        ..DwaConfig::default()
    })
    .unwrap_err();
    assert_eq!(err.field, "sub_goal_angle_bias");
}

// ----------------------------------------------------------------------------------------------
// MPC
// ----------------------------------------------------------------------------------------------

#[test]
fn mpc_without_valid_samples_rotates_in_place() {
    let map = free_map(60, 60);
    let mut on_blocked = map.clone();
    let c = on_blocked.geom.idx(Cell::new(20, 20));
    on_blocked.cells[c] = blocked::OCCUPIED;
    let path = segment(Vec2::new(2.05, 2.05), Vec2::new(5.0, 2.05), 0.1);
    let mut mpc = Mpc::new(MpcConfig::default(), 4).unwrap();
    // Standing on a blocked cell: state 0 is part of every prediction.
    let out = mpc.step(&ctx(
        &on_blocked,
        Pose::new(2.05, 2.05, 0.0),
        Twist::new(1.0, 0.0, 0.0),
        &path,
    ));
    assert_eq!(out.command, Twist::new(0.0, 0.0, 2.0));
    assert!(!out.feasible && !out.goal_reached);
    // Enclosed in a one-cell pocket: every prediction leaves it (vx(0) ~ N(4, sqrt 2) clipped).
    let out = mpc.step(&ctx(
        &pocket(Vec2::new(2.05, 2.05)),
        Pose::new(2.05, 2.05, 0.0),
        Twist::default(),
        &path,
    ));
    assert_eq!(out.command, Twist::new(0.0, 0.0, 2.0));
    assert!(!out.feasible);
    // The same start on the free map is feasible.
    let out = mpc.step(&ctx(
        &map,
        Pose::new(2.05, 2.05, 0.0),
        Twist::default(),
        &path,
    ));
    assert!(out.feasible && out.command.vx > 0.0, "{out:?}");
}

#[test]
fn mpc_follows_the_corridor_to_the_goal() {
    let path = corridor_path();
    let mut mpc = Mpc::new(MpcConfig::default(), 11).unwrap();
    let steps = drive(
        &mut mpc,
        pillars16(),
        &path,
        Pose::new(6.25, 1.0, FRAC_PI_2),
        300,
    );
    assert!(steps >= 55, "{steps}"); // 22 m at <= 4 m/s
}

#[test]
fn mpc_is_deterministic_per_seed_and_reseed_restarts_the_stream() {
    let path = corridor_path();
    let run = |mpc: &mut Mpc| -> Vec<Twist> {
        let (mut pose, mut vel) = (Pose::new(6.25, 1.0, FRAC_PI_2), Twist::default());
        (0..15)
            .map(|_| {
                let out = mpc.step(&ctx(pillars16(), pose, vel, &path));
                vel = out.command;
                pose = integrate(pose, vel, 0.1);
                vel
            })
            .collect()
    };
    let mut a = Mpc::new(MpcConfig::default(), 7).unwrap();
    let mut b = Mpc::new(MpcConfig::default(), 7).unwrap();
    let first = run(&mut a);
    assert_eq!(first, run(&mut b));
    a.reseed(7);
    assert_eq!(first, run(&mut a));
    let mut c = Mpc::new(MpcConfig::default(), 8).unwrap();
    assert_ne!(first, run(&mut c));
}

#[test]
fn mpc_rejects_bad_configs_with_the_field_name() {
    let err = Mpc::new(
        MpcConfig {
            horizon_steps: 1,
            ..MpcConfig::default()
        },
        0,
    )
    .unwrap_err();
    assert_eq!(err.field, "horizon_steps");
    let err = Mpc::new(
        MpcConfig {
            top_k: 0,
            ..MpcConfig::default()
        },
        0,
    )
    .unwrap_err();
    assert_eq!(err.field, "top_k");
    let err = Mpc::new(
        MpcConfig {
            path_weight: -1.0,
            ..MpcConfig::default()
        },
        0,
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("mpc config: field `path_weight`"),
        "{err}"
    );
}

// ----------------------------------------------------------------------------------------------
// Reference implementations: docs/original-behaviour.md §7.1 / 7.2 written plainly, no pruning, no
// sharing.
// ----------------------------------------------------------------------------------------------

fn first_nearest(path: &[Vec2], q: Vec2) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, p) in path.iter().enumerate() {
        let d = norm(*p - q);
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

fn walk(path: &[Vec2], n0: usize, ahead: f64, next: bool) -> usize {
    let mut acc = 0.0;
    for k in n0..path.len() - 1 {
        acc += norm(path[k + 1] - path[k]);
        if acc > ahead {
            return if next { k + 1 } else { k };
        }
    }
    path.len() - 1
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let step = (hi - lo) / (n - 1) as f64;
    let mut v: Vec<f64> = (0..n).map(|i| i as f64 * step + lo).collect();
    v[n - 1] = hi;
    v
}

fn reference_dwa(cfg: &DwaConfig, c: &LocalContext<'_>) -> LocalOutput {
    let pos = c.pose.pos();
    if c.path.is_empty() || norm(pos - c.goal) < 1.0 {
        return LocalOutput {
            command: Twist::default(),
            goal_reached: true,
            sub_goal_index: 0,
            feasible: true,
        };
    }
    let (n0, _) = first_nearest(c.path, pos);
    let sub_idx = walk(c.path, n0, c.velocity.vx * 3.0 + 2.0, true);
    let sub = c.path[sub_idx];
    let w = DynamicWindow::new(cfg, c.velocity);
    let (vxs, vys, oms) = (
        linspace(w.vx[0], w.vx[1], 5),
        linspace(w.vy[0], w.vy[1], 3),
        linspace(w.omega[0], w.omega[1], 8),
    );
    let mut costs = Vec::new();
    let mut targets = Vec::new();
    for &om in &oms {
        for &vx in &vxs {
            for &vy in &vys {
                let target = [vx, vy, om];
                let mut v = [c.velocity.vx, c.velocity.vy, c.velocity.omega];
                let mut p = c.pose;
                let mut ok = true;
                for _ in 0..10 {
                    for d in 0..3 {
                        let a = cfg.accel[d] * 0.1;
                        v[d] = if target[d] > v[d] {
                            (v[d] + a).min(target[d])
                        } else {
                            (v[d] - a).max(target[d])
                        };
                    }
                    p = integrate(p, Twist::new(v[0], v[1], v[2]), 0.1);
                    ok &= !c.map.is_blocked_world(p.pos());
                }
                let cost = if ok {
                    let to_sub = sub - p.pos();
                    let angle = wrap_angle(libm::atan2(to_sub.y, to_sub.x) - p.yaw).abs();
                    (1.0 * norm(to_sub) + 0.0001 * angle) + 1.0 * first_nearest(c.path, p.pos()).1
                } else {
                    f64::INFINITY
                };
                costs.push(cost);
                targets.push(Twist::new(vx, vy, om));
            }
        }
    }
    let mut best = 0;
    for (i, &k) in costs.iter().enumerate() {
        if k < costs[best] {
            best = i;
        }
    }
    LocalOutput {
        command: targets[best],
        goal_reached: false,
        sub_goal_index: sub_idx,
        feasible: costs[best] < f64::INFINITY,
    }
}

struct ReferenceMpc {
    rng: rng::SimRng,
}

impl ReferenceMpc {
    fn step(&mut self, c: &LocalContext<'_>) -> LocalOutput {
        let pos = c.pose.pos();
        if c.path.is_empty() || norm(pos - c.goal) < 1.0 {
            return LocalOutput {
                command: Twist::default(),
                goal_reached: true,
                sub_goal_index: 0,
                feasible: true,
            };
        }
        let (n, h) = (300, 50);
        let lims = [[0.0, 4.0], [-0.1, 0.1], [-2.0, 2.0f64]];
        let mut w = vec![[[0.0; 4]; 300]; 3];
        for d in 0..3 {
            let (mean, sd) = (
                (lims[d][1] + lims[d][0]) / 2.0,
                (lims[d][1] - lims[d][0]) / 4.0,
            );
            for s in 0..n {
                for b in 0..4 {
                    w[d][s][b] = rng::normal(&mut self.rng, mean, sd);
                }
            }
        }
        let theta = linspace(0.0, 2.0 * PI, h);
        let (n0, _) = first_nearest(c.path, pos);
        let sub_idx = walk(c.path, n0, c.velocity.vx * 3.0 + 1.0, false);
        let sub = c.path[sub_idx];
        let mut scored: Vec<(f64, [f64; 3])> = Vec::new();
        for s in 0..n {
            let u: Vec<[f64; 3]> = theta
                .iter()
                .map(|&t| {
                    let basis = [
                        libm::cos(t),
                        libm::cos(2.0 * t),
                        libm::sin(t),
                        libm::sin(2.0 * t),
                    ];
                    let mut u = [0.0; 3];
                    for d in 0..3 {
                        let ws = w[d][s];
                        let v = ws[0] * basis[0]
                            + ws[1] * basis[1]
                            + ws[2] * basis[2]
                            + ws[3] * basis[3];
                        u[d] = v.max(lims[d][0]).min(lims[d][1]);
                    }
                    u
                })
                .collect();
            let mut states = vec![c.pose];
            for t in 0..h - 1 {
                let last = *states.last().unwrap();
                states.push(integrate(last, Twist::new(u[t][0], u[t][1], u[t][2]), 0.1));
            }
            if states.iter().any(|p| c.map.is_blocked_world(p.pos())) {
                continue;
            }
            let mut cost = 0.0;
            for t in 1..h - 1 {
                let (near, d) = first_nearest(c.path, states[t].pos());
                let path_term = if near > 0 { 1.0 * d } else { 0.0 };
                cost += (1.0 * norm(states[t].pos() - sub) + path_term) - 0.1 * u[t][0] * u[t][0];
            }
            cost += 10.0 * norm(states[h - 1].pos() - sub);
            scored.push((cost, u[0]));
        }
        if scored.is_empty() {
            return LocalOutput {
                command: Twist::new(0.0, 0.0, 2.0),
                goal_reached: false,
                sub_goal_index: sub_idx,
                feasible: false,
            };
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0)); // stable: ties keep sample order
        let top = &scored[..scored.len().min(5)];
        let mut sum = [0.0; 3];
        for (_, u0) in top {
            for d in 0..3 {
                sum[d] += u0[d];
            }
        }
        let k = top.len() as f64;
        LocalOutput {
            command: Twist::new(sum[0] / k, sum[1] / k, sum[2] / k),
            goal_reached: false,
            sub_goal_index: sub_idx,
            feasible: true,
        }
    }
}

/// Deterministic test states: along the L path, pushed sideways toward the pillars, with
/// assorted velocities and headings (some near blocked cells, so candidates are infeasible).
fn probe_states() -> Vec<(Pose, Twist)> {
    let mut r = rng::stream_rng(2024, 1000);
    let path = l_path();
    (0..40)
        .map(|k| {
            let p = path[(k * 7) % path.len()];
            let off = Vec2::new(
                rng::uniform(&mut r, -0.9, 0.9),
                rng::uniform(&mut r, -0.9, 0.9),
            );
            let yaw = rng::uniform(&mut r, -PI, PI);
            let v = Twist::new(
                rng::uniform(&mut r, 0.0, 2.0),
                rng::uniform(&mut r, -0.1, 0.1),
                rng::uniform(&mut r, -2.0, 2.0),
            );
            (Pose::new(p.x + off.x, p.y + off.y, yaw), v)
        })
        .collect()
}

#[test]
fn dwa_equals_the_plain_reference_bit_for_bit() {
    let path = l_path();
    let cfg = DwaConfig::default();
    let mut dwa = Dwa::default();
    let (mut infeasible, mut feasible) = (0, 0);
    for (pose, v) in probe_states() {
        let c = ctx(pillars16(), pose, v, &path);
        let (got, want) = (dwa.step(&c), reference_dwa(&cfg, &c));
        assert_eq!(got, want, "{pose:?} {v:?}");
        if got.feasible {
            feasible += 1
        } else {
            infeasible += 1
        }
    }
    assert!(feasible > 10 && infeasible > 0, "{feasible} {infeasible}");
    // And along a driven trajectory.
    let (mut pose, mut v) = (Pose::new(6.25, 1.0, 0.0), Twist::default());
    for _ in 0..150 {
        let c = ctx(pillars16(), pose, v, &path);
        let got = dwa.step(&c);
        assert_eq!(got, reference_dwa(&cfg, &c), "{pose:?} {v:?}");
        v = got.command;
        pose = integrate(pose, v, 0.1);
    }
}

#[test]
fn mpc_equals_the_plain_reference_bit_for_bit() {
    let path = l_path();
    let seed = 99;
    let mut mpc = Mpc::new(MpcConfig::default(), seed).unwrap();
    let mut reference = ReferenceMpc {
        rng: rng::stream_rng(seed, stream::MPC),
    };
    for (pose, v) in probe_states().into_iter().take(6) {
        let c = ctx(pillars16(), pose, v, &path);
        assert_eq!(mpc.step(&c), reference.step(&c), "{pose:?} {v:?}");
    }
    let (mut pose, mut v) = (Pose::new(6.25, 1.0, FRAC_PI_2), Twist::default());
    for _ in 0..6 {
        let c = ctx(pillars16(), pose, v, &path);
        let got = mpc.step(&c);
        assert_eq!(got, reference.step(&c), "{pose:?} {v:?}");
        assert!(got.feasible && !got.goal_reached, "{got:?}");
        v = got.command;
        pose = integrate(pose, v, 0.1);
    }
}
