//! Metrics of the replanning itself, from a traced episode (docs/metrics.md has every formula):
//! plan flips, the discrete Frechet distance between consecutive plans, commitment time, the
//! minimum continuous clearance (parry2d distance queries between the robot's disc and the
//! pillars' boxes and obstacles' discs) and the trajectory's RMS jerk.
//!
//! They are opt-in (`replan eval --replan-metrics`) and go to `replanning.csv`, so
//! `episodes.csv` and the paper's table keep their columns.

use std::time::Instant;

use nav_world::{Cell, OccupancyGrid, Vec2};
use parry2d_f64::math::Pose;
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Cuboid, Shape};
use replan_pomdp::{EpisodeTrace, ReplanEnv};
use serde::Serialize;

use super::branch::{ForkError, episode_run, par_episodes};
use super::oracle::{Actor, ActorFactory};
use crate::episode::{Cell as EvalCell, EpisodeRun};

/// Per-episode replanning metrics.
pub const REPLANNING_FILE: &str = "replanning.csv";

/// The replanning metrics of one episode: a row of `replanning.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ReplanningMetrics {
    pub seed: u64,
    pub map: String,
    pub strategy: String,
    /// Successful replans (each compared with the plan before it).
    pub new_plans: u32,
    /// Of those, plans that pass some pillar or obstacle on the other side than the old plan.
    pub plan_flips: u32,
    /// Mean discrete Frechet distance between each new plan and the rest of the old one, metres
    /// (0 without a new plan).
    pub frechet_mean_m: f64,
    /// Mean age of the followed plan over the control steps, seconds.
    pub commitment_s: f64,
    /// Smallest signed distance between the robot's disc and any pillar box or obstacle disc,
    /// metres (negative: penetration depth).
    pub min_clearance_m: f64,
    /// Control steps with the robot's disc touching or overlapping a pillar or obstacle.
    pub contact_steps: u32,
    /// Root mean square jerk of the robot's position, m/s^3.
    pub jerk_rms: f64,
    /// Time in the global planner over the episode, milliseconds (its thread's wall time, so
    /// CPU time on an unloaded core). Printed, not written: files hold no clock readings
    /// (`timings.csv` has it as `plan_ms`).
    #[serde(skip)]
    pub replan_ms: Option<f64>,
}

/// The winding number of the closed polygon `poly` (last vertex joined to the first) around `p`.
pub fn winding_number(poly: &[Vec2], p: Vec2) -> i32 {
    let n = poly.len();
    let mut w = 0;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let left = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
        if a.y <= p.y {
            if b.y > p.y && left > 0.0 {
                w += 1;
            }
        } else if b.y <= p.y && left < 0.0 {
            w -= 1;
        }
    }
    w
}

/// The part of `old` still ahead of a robot at `from`: from the old point nearest `from` (the
/// first of equals) to the end.
pub fn remaining(old: &[Vec2], from: Vec2) -> &[Vec2] {
    let mut best = (f64::INFINITY, 0usize);
    for (k, q) in old.iter().enumerate() {
        let d = q.distance_squared(from);
        if d < best.0 {
            best = (d, k);
        }
    }
    &old[best.1.min(old.len())..]
}

/// True when `new` passes one of `points` on the other side than `old` does: the closed loop
/// `new`, then `old` (from the point nearest `new`'s start) backwards, winds around the point.
/// Both plans end at the same goal.
pub fn plan_flip(old: &[Vec2], new: &[Vec2], points: &[Vec2]) -> bool {
    let (Some(&start), true) = (new.first(), old.len() >= 2) else {
        return false;
    };
    let ahead = remaining(old, start);
    let mut poly: Vec<Vec2> = new.to_vec();
    poly.extend(ahead.iter().rev());
    points.iter().any(|&p| winding_number(&poly, p) != 0)
}

/// The discrete Frechet distance between two polylines (Eiter and Mannila 1994), metres;
/// infinite when one is empty.
pub fn discrete_frechet(a: &[Vec2], b: &[Vec2]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    // One row of the coupling table at a time: row[j] = c(i, j).
    let mut row = vec![0.0f64; b.len()];
    for (i, p) in a.iter().enumerate() {
        let mut diag = 0.0f64;
        for (j, q) in b.iter().enumerate() {
            let d = p.distance(*q);
            let up = row[j];
            let v = match (i, j) {
                (0, 0) => d,
                (0, _) => row[j - 1].max(d),
                (_, 0) => up.max(d),
                _ => diag.min(up).min(row[j - 1]).max(d),
            };
            diag = up;
            row[j] = v;
        }
    }
    row[b.len() - 1]
}

/// Mean age of the followed plan in seconds over control steps 1..=`control_steps`. A plan that
/// took effect at control step s (0: the reset plan) is followed from step s + 1 on; `starts`
/// are the successful replans' steps in increasing order.
pub fn commitment_time(starts: &[u32], control_steps: u32, dt: f64) -> f64 {
    if control_steps == 0 {
        return 0.0;
    }
    let mut current = 0u32;
    let mut next = starts.iter().peekable();
    let mut sum = 0u64;
    for k in 1..=control_steps {
        while let Some(&&s) = next.peek() {
            if s < k {
                current = s;
                next.next();
            } else {
                break;
            }
        }
        sum += u64::from(k - current);
    }
    sum as f64 / f64::from(control_steps) * dt
}

/// Root mean square of the third finite difference of `positions` (one per `dt`), m/s^3;
/// 0 for fewer than four positions.
pub fn jerk_rms(positions: &[Vec2], dt: f64) -> f64 {
    if positions.len() < 4 {
        return 0.0;
    }
    let dt3 = dt * dt * dt;
    let sum: f64 = positions
        .windows(4)
        .map(|w| ((w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]) / dt3).length_squared())
        .sum();
    (sum / (positions.len() - 3) as f64).sqrt()
}

/// An axis-aligned box of the static map, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapBox {
    pub min: Vec2,
    pub max: Vec2,
}

/// The obstacle cells of `grid` as boxes: runs of obstacle cells along x, merged with the run
/// of the row below when they span the same columns. On the pillar maps each box is a pillar.
pub fn obstacle_boxes(grid: &OccupancyGrid) -> Vec<MapBox> {
    let g = grid.geom;
    let res = g.res();
    // Open boxes: (i0, i1, j0) spanning cells i0..=i1 from row j0 to the current row.
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    let mut out = Vec::new();
    let to_box = |(i0, i1, j0): (usize, usize, usize), j1: usize| MapBox {
        min: g.origin + Vec2::new(i0 as f64 * res, j0 as f64 * res),
        max: g.origin + Vec2::new((i1 + 1) as f64 * res, (j1 + 1) as f64 * res),
    };
    for j in 0..=g.height {
        let mut runs = Vec::new();
        if j < g.height {
            let mut i = 0;
            while i < g.width {
                if grid.is_obstacle(Cell::new(i, j)) {
                    let i0 = i;
                    while i < g.width && grid.is_obstacle(Cell::new(i, j)) {
                        i += 1;
                    }
                    runs.push((i0, i - 1));
                } else {
                    i += 1;
                }
            }
        }
        let mut still = Vec::new();
        for b in open.drain(..) {
            if runs.contains(&(b.0, b.1)) {
                still.push(b);
            } else {
                out.push(to_box(b, j - 1));
            }
        }
        for r in runs {
            if !still.iter().any(|b| (b.0, b.1) == r) {
                still.push((r.0, r.1, j));
            }
        }
        open = still;
    }
    out.sort_by(|a, b| {
        (a.min.x, a.min.y)
            .partial_cmp(&(b.min.x, b.min.y))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// Signed distance between a disc and a box or disc (parry2d; negative inside).
fn signed_distance(robot: &Pose, disc: &Ball, other_pose: &Pose, other: &dyn Shape) -> f64 {
    match query::distance(robot, disc, other_pose, other) {
        Ok(d) if d.distance > 0.0 => d.distance,
        _ => query::contact(robot, disc, other_pose, other, 0.0)
            .ok()
            .flatten()
            .map_or(0.0, |c| c.dist.min(0.0)),
    }
}

/// The clearance of each traced control step: the smallest signed distance between the robot
/// disc and the boxes and obstacle discs.
pub fn clearances(trace: &EpisodeTrace, boxes: &[MapBox], robot_radius_m: f64) -> Vec<f64> {
    let disc = Ball::new(robot_radius_m);
    let obstacle = Ball::new(trace.obstacle_radius_m);
    let shapes: Vec<(Pose, Cuboid)> = boxes
        .iter()
        .map(|b| {
            let c = (b.min + b.max) * 0.5;
            (
                Pose::translation(c.x, c.y),
                Cuboid::new((b.max - b.min) * 0.5),
            )
        })
        .collect();
    trace
        .robot
        .iter()
        .zip(&trace.obstacles)
        .map(|(r, obs)| {
            let rp = Pose::translation(r.x, r.y);
            let reach = robot_radius_m.max(trace.obstacle_radius_m);
            let mut best = f64::INFINITY;
            for (p, s) in &shapes {
                // An exact lower bound first: the distance to the box minus the disc radius.
                let c = p.translation;
                let gap = ((r.pos() - c).abs() - s.half_extents)
                    .max(Vec2::ZERO)
                    .length();
                if gap - reach < best {
                    best = best.min(signed_distance(&rp, &disc, p, s));
                }
            }
            for &o in obs {
                best = best.min(signed_distance(
                    &rp,
                    &disc,
                    &Pose::translation(o.x, o.y),
                    &obstacle,
                ));
            }
            best
        })
        .collect()
}

/// Computes every metric of a traced episode; `points` are the pillar box centres (obstacle
/// centres of the replan's step are added per plan).
pub fn metrics_of_trace(
    trace: &EpisodeTrace,
    boxes: &[MapBox],
    robot_radius_m: f64,
    dt: f64,
    labels: (u64, &str, &str),
) -> ReplanningMetrics {
    let pillars: Vec<Vec2> = boxes.iter().map(|b| (b.min + b.max) * 0.5).collect();
    let mut new_plans = 0u32;
    let mut flips = 0u32;
    let mut frechet = 0.0;
    let mut starts = Vec::new();
    for (k, mark) in trace.replans.iter().enumerate() {
        if !mark.success {
            continue;
        }
        let (Some(old), Some(new)) = (trace.paths.get(k), trace.paths.get(k + 1)) else {
            continue;
        };
        starts.push(mark.control_step);
        new_plans += 1;
        let mut points = pillars.clone();
        if let Some(obs) = trace.obstacles.get(mark.control_step as usize) {
            points.extend(obs.iter().copied());
        }
        flips += u32::from(plan_flip(old, new, &points));
        if let Some(&s) = new.first() {
            frechet += discrete_frechet(remaining(old, s), new);
        }
    }
    let control_steps = trace.robot.len().saturating_sub(1) as u32;
    let clear = clearances(trace, boxes, robot_radius_m);
    let positions: Vec<Vec2> = trace.robot.iter().map(|p| p.pos()).collect();
    ReplanningMetrics {
        seed: labels.0,
        map: labels.1.to_owned(),
        strategy: labels.2.to_owned(),
        new_plans,
        plan_flips: flips,
        frechet_mean_m: if new_plans > 0 {
            frechet / f64::from(new_plans)
        } else {
            0.0
        },
        commitment_s: commitment_time(&starts, control_steps, dt),
        min_clearance_m: clear.iter().copied().fold(f64::INFINITY, f64::min),
        contact_steps: clear.iter().filter(|&&c| c <= 0.0).count() as u32,
        jerk_rms: jerk_rms(&positions, dt),
        replan_ms: None,
    }
}

/// Runs the episodes of `seeds` with traces on and returns each episode with its metrics, in
/// seed order.
///
/// # Errors
/// The first error in seed order.
pub fn run_cell_with_metrics(
    cell: &EvalCell<'_>,
    actor: &ActorFactory<'_>,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    on_episode: &(dyn Fn() + Sync),
) -> Result<Vec<(EpisodeRun, ReplanningMetrics)>, ForkError> {
    let boxes = obstacle_boxes(&cell.layer.grid);
    par_episodes(
        cell,
        seeds,
        pool,
        actor,
        &|env, actor, seed| traced_episode(env, actor, seed, cell, &boxes),
        on_episode,
    )
}

fn traced_episode(
    env: &mut ReplanEnv,
    actor: &mut Actor,
    seed: u64,
    cell: &EvalCell<'_>,
    boxes: &[MapBox],
) -> Result<(EpisodeRun, ReplanningMetrics), ForkError> {
    let t0 = Instant::now();
    env.enable_trace(true);
    actor.reset(seed);
    env.try_reset(seed)?;
    let mut decide = std::time::Duration::ZERO;
    while !env.is_done() {
        let t = Instant::now();
        let a = actor.decide(env)?;
        decide += t.elapsed();
        env.step_action(a);
    }
    let run = episode_run(env, seed, &cell.map_label, &cell.strategy, t0, decide);
    let cfg = env.config();
    let mut m = match env.trace() {
        Some(t) => metrics_of_trace(
            t,
            boxes,
            cfg.robot_radius_m,
            replan_pomdp::CONTROL_DT_S,
            (seed, &cell.map_label, &cell.strategy),
        ),
        None => metrics_of_trace(
            &EpisodeTrace::default(),
            boxes,
            cfg.robot_radius_m,
            replan_pomdp::CONTROL_DT_S,
            (seed, &cell.map_label, &cell.strategy),
        ),
    };
    m.replan_ms = Some(run.timing.plan_ms);
    Ok((run, m))
}

/// Reads `replanning.csv` back (the planner times are not in it).
///
/// # Errors
/// I/O and CSV errors naming the file.
pub fn read_replanning_csv(path: &std::path::Path) -> crate::Result<Vec<ReplanningMetrics>> {
    let bytes = std::fs::read(path).map_err(|source| crate::Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    csv::Reader::from_reader(bytes.as_slice())
        .deserialize()
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|source| crate::Error::Csv {
            path: path.to_path_buf(),
            source,
        })
}

/// A Markdown table of per-(map, strategy) means, in order of first appearance: new plans and
/// flips per episode, Frechet change, commitment time, the mean and the worst of the episodes'
/// minimum clearances, the share of episodes with contact, RMS jerk, time in the global planner
/// per episode.
pub fn replanning_table(rows: &[ReplanningMetrics]) -> String {
    let mut groups: Vec<((&str, &str), Vec<&ReplanningMetrics>)> = Vec::new();
    for r in rows {
        let key = (r.map.as_str(), r.strategy.as_str());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    let mut out = String::from(
        "| Map | Strategy | New plans | Flips | Frechet (m) | Commitment (s) | Min clearance (m) | Worst clearance (m) | Contact episodes (%) | Jerk RMS (m/s^3) | Replan CPU (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for ((map, strategy), v) in groups {
        let n = v.len() as f64;
        let mean = |f: &dyn Fn(&ReplanningMetrics) -> f64| v.iter().map(|r| f(r)).sum::<f64>() / n;
        let worst = v
            .iter()
            .map(|r| r.min_clearance_m)
            .fold(f64::INFINITY, f64::min);
        let contact = v.iter().filter(|r| r.contact_steps > 0).count() as f64 / n * 100.0;
        out.push_str(&format!(
            "| {map} | {strategy} | {:.2} | {:.2} | {:.3} | {:.2} | {:.3} | {:.3} | {:.1} | {:.2} | {} |\n",
            mean(&|r| f64::from(r.new_plans)),
            mean(&|r| f64::from(r.plan_flips)),
            mean(&|r| r.frechet_mean_m),
            mean(&|r| r.commitment_s),
            mean(&|r| r.min_clearance_m),
            worst,
            contact,
            mean(&|r| r.jerk_rms),
            match v.iter().map(|r| r.replan_ms).sum::<Option<f64>>() {
                Some(ms) => format!("{:.1}", ms / n),
                None => "-".to_owned(),
            },
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn winding_of_a_square() {
        let sq = [v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)];
        assert_eq!(winding_number(&sq, v(1.0, 1.0)), 1);
        let rev: Vec<Vec2> = sq.iter().rev().copied().collect();
        assert_eq!(winding_number(&rev, v(1.0, 1.0)), -1);
        assert_eq!(winding_number(&sq, v(3.0, 1.0)), 0);
    }

    #[test]
    fn flip_when_the_new_plan_passes_on_the_other_side() {
        // Old plan passes below the pillar at (5, 0), the new one above; a second pillar at
        // (5, 10) is passed below by both.
        let old = [v(0.0, 0.0), v(5.0, -2.0), v(10.0, 0.0)];
        let above = [v(1.0, -0.2), v(5.0, 2.0), v(10.0, 0.0)];
        let below = [v(1.0, -0.2), v(5.0, -3.0), v(10.0, 0.0)];
        assert!(plan_flip(&old, &above, &[v(5.0, 0.0)]));
        assert!(!plan_flip(&old, &below, &[v(5.0, 0.0)]));
        assert!(!plan_flip(&old, &above, &[v(5.0, 10.0)]));
        assert!(!plan_flip(&old, &old, &[v(5.0, 0.0)]));
    }

    #[test]
    fn frechet_of_hand_made_curves() {
        let a = [v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)];
        let b = [v(0.0, 1.0), v(1.0, 1.0), v(2.0, 1.0)];
        assert_eq!(discrete_frechet(&a, &b), 1.0);
        assert_eq!(discrete_frechet(&a, &a), 0.0);
        // A detour of 3 m at the middle; the end points match.
        let c = [v(0.0, 0.0), v(1.0, 3.0), v(2.0, 0.0)];
        assert_eq!(discrete_frechet(&a, &c), 3.0);
        // Different sampling of the same segment: the coupling may repeat points.
        let d = [v(0.0, 0.0), v(2.0, 0.0)];
        assert_eq!(discrete_frechet(&a, &d), 1.0);
        assert_eq!(discrete_frechet(&a, &[]), f64::INFINITY);
    }

    #[test]
    fn commitment_of_hand_made_replans() {
        // No replan: ages 1..=10 steps, mean 5.5 steps.
        assert!((commitment_time(&[], 10, 0.1) - 0.55).abs() < 1e-12);
        // A new plan at step 5: ages 1..5 then 1..5, mean 3 steps.
        assert!((commitment_time(&[5], 10, 0.1) - 0.3).abs() < 1e-12);
        assert_eq!(commitment_time(&[], 0, 0.1), 0.0);
    }

    #[test]
    fn jerk_of_hand_made_trajectories() {
        // Constant velocity and constant acceleration have no jerk.
        let line: Vec<Vec2> = (0..10).map(|k| v(k as f64 * 0.2, 0.0)).collect();
        assert!(jerk_rms(&line, 0.1) < 1e-9);
        let parabola: Vec<Vec2> = (0..10)
            .map(|k| v(0.5 * (k as f64 * 0.1).powi(2), 0.0))
            .collect();
        assert!(jerk_rms(&parabola, 0.1) < 1e-6);
        // x = t^3 / 6 has jerk 1 everywhere.
        let cubic: Vec<Vec2> = (0..10)
            .map(|k| v((k as f64 * 0.1).powi(3) / 6.0, 0.0))
            .collect();
        assert!((jerk_rms(&cubic, 0.1) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn boxes_of_the_pillar_maps_are_the_pillars() {
        for n in [4, 9, 16, 25] {
            let g = nav_world::pillar_map(n).unwrap();
            let b = obstacle_boxes(&g);
            assert_eq!(b.len(), n as usize, "{n} pillars");
        }
        let g = nav_world::pillar_map(4).unwrap();
        let b = obstacle_boxes(&g)[0];
        assert!((b.min - v(3.2, 3.2)).length() < 1e-6, "{b:?}");
        assert!((b.max - v(9.3, 9.3)).length() < 1e-6, "{b:?}");
    }

    #[test]
    fn clearance_of_a_disc_beside_a_box_and_a_disc() {
        let boxes = [MapBox {
            min: v(0.0, 0.0),
            max: v(2.0, 2.0),
        }];
        let trace = EpisodeTrace {
            robot: vec![
                nav_world::Pose::new(4.0, 1.0, 0.0),
                nav_world::Pose::new(2.5, 1.0, 0.0),
            ],
            obstacles: vec![vec![v(4.0, 5.0)], vec![v(2.5, 10.0)]],
            obstacle_radius_m: 1.5,
            ..EpisodeTrace::default()
        };
        let c = clearances(&trace, &boxes, 1.0);
        // Step 0: box at 2 - 1 = 1.0, obstacle at 4 - 2.5 = 1.5. Step 1: 0.5 into the box.
        assert!((c[0] - 1.0).abs() < 1e-9, "{c:?}");
        assert!((c[1] + 0.5).abs() < 1e-9, "{c:?}");
    }
}
