//! The reactive-stop model (docs/original-behaviour.md §3.4): a point mass that freezes while a
//! short point-mass
//! prediction of itself comes too close to the robot.
//!
//! The original predicts only 3 steps (0.3 s at 0.1 s), not the paper's "~3 s" (PAPER != CODE),
//! and compares against the robot's *current* position (the robot is not predicted). The stored
//! velocities are never changed, so the obstacle resumes as soon as the conflict disappears.

use crate::point_mass::point_mass_step;
use nav_world::Vec2;
use nav_world::math::norm;

/// Constants of the reactive-stop model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReactiveStopConfig {
    /// Number of point-mass prediction steps, each of the step's `dt` (default: 3).
    pub horizon_steps: u32,
    /// Robot radius added to the obstacle radius for the stop distance, in m (default: 1.0, so
    /// the obstacle stops when a predicted centre comes within 1.5 + 1.0 = 2.5 m).
    pub robot_radius: f64,
}

impl Default for ReactiveStopConfig {
    fn default() -> Self {
        // prediction_horizon = 3 and robot_radius = 1.0 in the original.
        Self {
            horizon_steps: 3,
            robot_radius: 1.0,
        }
    }
}

impl ReactiveStopConfig {
    /// Whether the obstacle must stop this step: some predicted position `p_k`, k = 1..=horizon,
    /// of a point-mass roll-out from (`pos`, `yaw`, `v_body`, `omega`) lies strictly closer than
    /// `radius + robot_radius` to `robot`. Units: m, rad, m/s, rad/s, s.
    pub fn must_stop(
        &self,
        pos: Vec2,
        yaw: f64,
        v_body: Vec2,
        omega: f64,
        radius: f64,
        robot: Vec2,
        dt: f64,
    ) -> bool {
        let limit = radius + self.robot_radius;
        let (mut p, mut y) = (pos, yaw);
        for _ in 0..self.horizon_steps {
            (p, y) = point_mass_step(p, y, v_body, omega, dt);
            if norm(p - robot) < limit {
                return true;
            }
        }
        false
    }
}

/// One reactive-stop step: a point-mass step with the stored (`v_body`, `omega`), or with zero
/// velocities when [`ReactiveStopConfig::must_stop`] says so. Returns the new (position, yaw).
pub fn reactive_stop_step(
    pos: Vec2,
    yaw: f64,
    v_body: Vec2,
    omega: f64,
    radius: f64,
    robot: Vec2,
    dt: f64,
    params: &ReactiveStopConfig,
) -> (Vec2, f64) {
    if params.must_stop(pos, yaw, v_body, omega, radius, robot, dt) {
        point_mass_step(pos, yaw, Vec2::ZERO, 0.0, dt)
    } else {
        point_mass_step(pos, yaw, v_body, omega, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: ReactiveStopConfig = ReactiveStopConfig {
        horizon_steps: 3,
        robot_radius: 1.0,
    };

    #[test]
    fn the_third_predicted_step_decides() {
        let v = Vec2::new(1.0, 0.0);
        // p3 = 0.3: robot at 2.79 -> 2.49 < 2.5 stops; at 2.81 -> 2.51 moves.
        assert!(P.must_stop(Vec2::ZERO, 0.0, v, 0.0, 1.5, Vec2::new(2.79, 0.0), 0.1));
        assert!(!P.must_stop(Vec2::ZERO, 0.0, v, 0.0, 1.5, Vec2::new(2.81, 0.0), 0.1));
        // The current position alone (k = 0) does not count: moving away from a close robot.
        assert!(!P.must_stop(Vec2::ZERO, 0.0, v, 0.0, 1.5, Vec2::new(-2.45, 0.0), 0.1));
    }
}
