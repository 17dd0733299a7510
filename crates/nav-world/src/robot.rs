//! Robot state and kinematics of the original's simulator (docs/original-behaviour.md §4.1).

use crate::math::{Pose, Twist, Vec2, rotate, wrap_angle};

/// The control interval of the original, seconds (docs/original-behaviour.md §4.4): the one
/// definition of the default `dt` of the simulator and the local planners' roll-outs;
/// AT = control steps x dt.
pub const CONTROL_DT_S: f64 = 0.1;

/// The robot's pose (metres, radians) and its last body-frame velocity command.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RobotState {
    pub pose: Pose,
    /// The command applied at the last step (the simulator stores the command as the velocity).
    pub velocity: Twist,
}

impl RobotState {
    /// At rest at `pose`.
    pub const fn at(pose: Pose) -> Self {
        Self {
            pose,
            velocity: Twist::new(0.0, 0.0, 0.0),
        }
    }

    /// One simulator step of `dt` seconds: pos += R(yaw_old) (vx, vy) dt, then
    /// yaw = wrap(yaw + omega dt), velocity = cmd. No acceleration limit, no map bounds.
    pub fn step(&mut self, cmd: Twist, dt: f64) {
        let d = rotate(Vec2::new(cmd.vx, cmd.vy), self.pose.yaw) * dt;
        self.pose.x += d.x;
        self.pose.y += d.y;
        self.pose.yaw = wrap_angle(self.pose.yaw + cmd.omega * dt);
        self.velocity = cmd;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn moves_with_the_old_yaw_then_turns() {
        let mut r = RobotState::at(Pose::new(1.0, 2.0, FRAC_PI_2));
        r.step(Twist::new(2.0, 0.1, 1.0), 0.1);
        assert!((r.pose.x - (1.0 - 0.01)).abs() < 1e-12, "{:?}", r.pose);
        assert!((r.pose.y - 2.2).abs() < 1e-12);
        assert!((r.pose.yaw - (FRAC_PI_2 + 0.1)).abs() < 1e-12);
        assert_eq!(r.velocity, Twist::new(2.0, 0.1, 1.0));
        let mut r = RobotState::at(Pose::new(0.0, 0.0, PI - 0.05));
        r.step(Twist::new(0.0, 0.0, 1.0), 0.1);
        assert!((r.pose.yaw - (-PI + 0.05)).abs() < 1e-12);
    }
}
