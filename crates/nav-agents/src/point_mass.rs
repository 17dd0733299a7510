//! The point-mass model (docs/original-behaviour.md §3.2): constant body-frame velocity and yaw
//! rate.
//!
//! With zero velocities (every point-mass obstacle the sampler draws, docs/original-behaviour.md
//! §2.2) this is the
//! "unforeseen static" obstacle. The reactive-stop model reuses this integrator.

use nav_world::Vec2;
use nav_world::math::{rotate, wrap_angle};

/// One explicit-Euler point-mass step: `pos + R(yaw) v dt`, then `yaw = wrap(yaw + omega dt)`.
///
/// `v_body` is in the obstacle's body frame (m/s), `omega` in rad/s, `dt` in s. The position
/// uses the yaw *before* the update, as the original does. Returns the new (position, yaw).
pub fn point_mass_step(pos: Vec2, yaw: f64, v_body: Vec2, omega: f64, dt: f64) -> (Vec2, f64) {
    let new_pos = pos + rotate(v_body, yaw) * dt;
    (new_pos, wrap_angle(yaw + omega * dt))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_along_the_rotated_body_velocity() {
        // yaw = pi/2: body +x is world +y, body +y is world -x.
        let (p, yaw) = point_mass_step(
            Vec2::new(1.0, 2.0),
            std::f64::consts::FRAC_PI_2,
            Vec2::new(1.0, 0.5),
            1.0,
            0.1,
        );
        assert!((p - Vec2::new(0.95, 2.1)).length() < 1e-12, "{p}");
        assert!((yaw - (std::f64::consts::FRAC_PI_2 + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn yaw_wraps_to_minus_pi_pi() {
        let (_, yaw) = point_mass_step(Vec2::ZERO, 3.1, Vec2::ZERO, 1.0, 0.1);
        assert!(
            (yaw - (3.2 - 2.0 * std::f64::consts::PI)).abs() < 1e-12,
            "{yaw}"
        );
    }
}
