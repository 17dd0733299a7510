//! The 62-value observation in the original's order and frames (docs/original-behaviour.md §9.3):
//! `[goal (2), scan (40), past trajectory (10), reference path (10)]`, metres, robot frame.

use crate::env_api::OBS_DIM;
use nav_world::math::to_robot_frame;
use nav_world::{Pose, Vec2};

/// Trajectory points kept for the observation (the original's deque of 50).
pub const TRAJECTORY_WINDOW: usize = 50;
/// Reference-path points looked at from the nearest one (150).
pub const PATH_WINDOW: usize = 150;
/// Points per down-sampled trajectory / path block.
pub const BLOCK_POINTS: usize = 5;

/// Index ranges of the blocks, for documentation and the checkpoint metadata.
pub const LAYOUT: &str =
    "goal[0..2] scan[2..42] trajectory[42..52] path[52..62]; robot frame, metres";

/// Builds the observation from the pose it describes, the goal, the down-sampled scan (already
/// in the robot frame), the last trajectory positions (oldest first, newest last) and the path.
pub fn build_observation(
    pose: &Pose,
    goal: Vec2,
    scan: &[f32; 40],
    trajectory: &[Vec2],
    path: &[Vec2],
) -> [f32; OBS_DIM] {
    let mut obs = [0f32; OBS_DIM];
    let pos = pose.pos();
    let g = to_robot_frame(goal - pos, pose.yaw);
    obs[0] = g.x as f32;
    obs[1] = g.y as f32;
    obs[2..42].copy_from_slice(scan);
    let traj = trajectory_points(trajectory, pos);
    write_block(&mut obs[42..52], &traj, pose.yaw);
    let refp = path_points(path, pos);
    write_block(&mut obs[52..62], &refp, pose.yaw);
    obs
}

fn write_block(out: &mut [f32], pts: &[Vec2; BLOCK_POINTS], yaw: f64) {
    for (k, p) in pts.iter().enumerate() {
        let r = to_robot_frame(*p, yaw);
        out[2 * k] = r.x as f32;
        out[2 * k + 1] = r.y as f32;
    }
}

/// Past trajectory: the last up-to-50 positions minus `pos`; N > 5 picks N-1, N-1-w, ..., N-1-4w
/// with w = N / 5 (newest first); N < 5 keeps them oldest first, padded with the last one.
fn trajectory_points(trajectory: &[Vec2], pos: Vec2) -> [Vec2; BLOCK_POINTS] {
    let t = &trajectory[trajectory.len().saturating_sub(TRAJECTORY_WINDOW)..];
    let n = t.len();
    let mut out = [Vec2::ZERO; BLOCK_POINTS];
    if n == 0 {
        return out;
    }
    if n > BLOCK_POINTS {
        let w = n / BLOCK_POINTS;
        for (k, o) in out.iter_mut().enumerate() {
            *o = t[n - 1 - k * w] - pos;
        }
    } else {
        for (k, o) in out.iter_mut().enumerate() {
            *o = t[k.min(n - 1)] - pos;
        }
    }
    out
}

/// Index of the first path point nearest to `pos`.
pub fn nearest_index(path: &[Vec2], pos: Vec2) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (k, p) in path.iter().enumerate() {
        let d = (*p - pos).length_squared();
        if d < best.0 {
            best = (d, k);
        }
    }
    best.1
}

/// Reference path: up to 150 points from the nearest one, minus `pos`; N > 5 picks 0, w, ..., 4w
/// with w = N / 5; N < 5 is front-padded with point 0.
fn path_points(path: &[Vec2], pos: Vec2) -> [Vec2; BLOCK_POINTS] {
    let mut out = [Vec2::ZERO; BLOCK_POINTS];
    if path.is_empty() {
        return out;
    }
    let n0 = nearest_index(path, pos);
    let p = &path[n0..(n0 + PATH_WINDOW).min(path.len())];
    let n = p.len();
    if n > BLOCK_POINTS {
        let w = n / BLOCK_POINTS;
        for (k, o) in out.iter_mut().enumerate() {
            *o = p[k * w] - pos;
        }
    } else {
        let pad = BLOCK_POINTS - n;
        for (k, o) in out.iter_mut().enumerate() {
            *o = p[k.saturating_sub(pad)] - pos;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_is_newest_first_with_stride() {
        let t: Vec<Vec2> = (0..60).map(|k| Vec2::new(k as f64, 0.0)).collect();
        let pts = trajectory_points(&t, Vec2::ZERO);
        // the last 50 are 10..59; indices 49, 39, 29, 19, 9 of that window
        let xs: Vec<f64> = pts.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![59.0, 49.0, 39.0, 29.0, 19.0]);
        let short = [Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0)];
        let xs: Vec<f64> = trajectory_points(&short, Vec2::ZERO)
            .iter()
            .map(|p| p.x)
            .collect();
        assert_eq!(xs, vec![1.0, 2.0, 2.0, 2.0, 2.0]);
    }

    #[test]
    fn path_block_from_nearest_point_with_front_padding() {
        let path: Vec<Vec2> = (0..400).map(|k| Vec2::new(0.1 * k as f64, 0.0)).collect();
        let pts = path_points(&path, Vec2::new(2.0, 1.0));
        // nearest index 20; window 20..170; w = 30
        let xs: Vec<f64> = pts.iter().map(|p| (p.x * 10.0).round() / 10.0).collect();
        assert_eq!(xs, vec![0.0, 3.0, 6.0, 9.0, 12.0]);
        assert!(pts.iter().all(|p| p.y == -1.0));
        let short = [
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(3.0, 0.0),
        ];
        let xs: Vec<f64> = path_points(&short, Vec2::ZERO)
            .iter()
            .map(|p| p.x)
            .collect();
        assert_eq!(xs, vec![1.0, 1.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn goal_is_rotated_into_the_robot_frame() {
        let pose = Pose::new(1.0, 1.0, std::f64::consts::FRAC_PI_2);
        let obs = build_observation(&pose, Vec2::new(1.0, 3.0), &[0.0; 40], &[], &[]);
        assert!((obs[0] - 2.0).abs() < 1e-6 && obs[1].abs() < 1e-6);
    }
}
