//! The social-force model (docs/original-behaviour.md §3.3): the obstacle relaxes towards a target
//! velocity that turns
//! with its yaw, and the robot (the only repeller) pushes it away.
//!
//! Reproduced as the original computes it, including the parts a textbook SFM would not have:
//! the repulsion vector `p - r` is not normalised (so |F| = (A/m) d e^((rho - d)/B)), the robot's
//! radius does not appear, the mass divides only the repulsion, and there is no speed cap.

use nav_world::Vec2;
use nav_world::math::{norm, rotate, wrap_angle};

/// Constants of the social-force model. `rho`, the interaction radius, is the obstacle's own
/// radius (1.5 m for every obstacle of the paper's scenarios) and therefore not a field here.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SocialForceConfig {
    /// Relaxation time towards the target velocity, in s (default: 0.5).
    pub tau: f64,
    /// Repulsion strength A, in N (default: 40.0).
    pub strength: f64,
    /// Repulsion range B, in m (default: 1.0).
    pub range: f64,
    /// Obstacle mass m, in kg; divides the repulsion only (default: 20.0).
    pub mass: f64,
}

impl Default for SocialForceConfig {
    fn default() -> Self {
        // The original's `_social_force_model` constants.
        Self {
            tau: 0.5,
            strength: 40.0,
            range: 1.0,
            mass: 20.0,
        }
    }
}

impl SocialForceConfig {
    /// The repulsive acceleration on an obstacle at `pos` (m) from the robot at `robot` (m), in
    /// m/s^2: `A exp((rho - d)/B) (pos - robot) / m` with `d = |pos - robot|` and `rho` the
    /// obstacle radius (m). Points away from the robot; `pos - robot` is deliberately not
    /// normalised.
    pub fn repulsion(&self, pos: Vec2, robot: Vec2, rho: f64) -> Vec2 {
        let diff = pos - robot;
        let d = norm(diff);
        diff * (self.strength * libm::exp((rho - d) / self.range) / self.mass)
    }
}

/// The state the social-force step changes: position (m), yaw (rad), world-frame velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocialForceState {
    /// Position, world frame, m.
    pub pos: Vec2,
    /// Heading, rad.
    pub yaw: f64,
    /// Velocity u, world frame, m/s.
    pub vel: Vec2,
}

/// One semi-implicit Euler step of the social-force model (docs/original-behaviour.md §3.3, steps
/// 1-5).
///
/// `target_body` is the constant body-frame target velocity (m/s), `omega` the constant yaw rate
/// (rad/s), `rho` the obstacle radius (m), `robot` the robot's (already updated) position (m).
pub fn social_force_step(
    s: SocialForceState,
    target_body: Vec2,
    omega: f64,
    rho: f64,
    robot: Vec2,
    dt: f64,
    params: &SocialForceConfig,
) -> SocialForceState {
    // The desired velocity uses the yaw before this step's rotation.
    let desired = rotate(target_body, s.yaw);
    let yaw = wrap_angle(s.yaw + omega * dt);
    let f_target = (desired - s.vel) / params.tau;
    let f_rep = params.repulsion(s.pos, robot, rho);
    let vel = s.vel + (f_target + f_rep) * dt;
    // Semi-implicit: the position moves with the *new* velocity.
    let pos = s.pos + vel * dt;
    SocialForceState { pos, yaw, vel }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repulsion_magnitude_is_two_d_exp_of_rho_minus_d() {
        let p = SocialForceConfig::default();
        // Hand values of 2 d e^(1.5 - d): d = 1 -> 2 e^0.5, d = 2 -> 4 e^-0.5, d = 3 -> 6 e^-1.5.
        let expected = [
            (1.0, 3.297_442_541_400_256),
            (2.0, 2.426_122_638_850_534),
            (3.0, 1.338_780_960_890_579),
        ];
        for (d, want) in expected {
            // Off-axis robot, so both components and the direction are exercised.
            let robot = Vec2::new(4.0, 5.0);
            let dir = Vec2::new(0.6, -0.8);
            let f = p.repulsion(robot + dir * d, robot, 1.5);
            assert!(
                (f.length() - want).abs() < 1e-9,
                "d = {d}: {} vs {want}",
                f.length()
            );
            assert!(
                (f.normalize() - dir).length() < 1e-12,
                "points away from the robot"
            );
        }
    }

    #[test]
    fn one_step_matches_hand_computation() {
        let params = SocialForceConfig::default();
        // Robot 1 m ahead on +x: F_rep = 2 e^0.5 (-1, 0). Target (1, 0) at yaw 0 -> F_target =
        // (1 - 0)/0.5 = 2 along x. u = (2 - 3.2974425414) * 0.1; p = u * 0.1.
        let s = SocialForceState {
            pos: Vec2::ZERO,
            yaw: 0.0,
            vel: Vec2::ZERO,
        };
        let n = social_force_step(
            s,
            Vec2::new(1.0, 0.0),
            0.0,
            1.5,
            Vec2::new(1.0, 0.0),
            0.1,
            &params,
        );
        let ux = (2.0 - 3.297_442_541_400_256) * 0.1;
        assert!((n.vel - Vec2::new(ux, 0.0)).length() < 1e-12, "{:?}", n.vel);
        assert!(
            (n.pos - Vec2::new(ux * 0.1, 0.0)).length() < 1e-12,
            "{:?}",
            n.pos
        );
    }

    #[test]
    fn desired_velocity_uses_the_yaw_before_the_update() {
        let params = SocialForceConfig::default();
        // Robot far away (repulsion ~ e^-98). yaw pi/2 before, omega 5 rad/s turns it to pi/2+0.5
        // after; u* must be R(pi/2)(1, 0) = (0, 1), so u = (0, 1)/0.5 * 0.1 + u0.
        let s = SocialForceState {
            pos: Vec2::ZERO,
            yaw: std::f64::consts::FRAC_PI_2,
            vel: Vec2::new(0.3, 0.0),
        };
        let n = social_force_step(
            s,
            Vec2::new(1.0, 0.0),
            5.0,
            1.5,
            Vec2::new(100.0, 0.0),
            0.1,
            &params,
        );
        let want = Vec2::new(0.3 + (0.0 - 0.3) / 0.5 * 0.1, (1.0 / 0.5) * 0.1);
        assert!((n.vel - want).length() < 1e-12, "{:?} vs {want:?}", n.vel);
        assert!((n.yaw - (std::f64::consts::FRAC_PI_2 + 0.5)).abs() < 1e-12);
    }
}
