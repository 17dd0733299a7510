//! Plane geometry vocabulary. SI units throughout: metres, seconds, radians.

pub use glam::DVec2 as Vec2;

/// A planar pose: position in metres, yaw in radians (counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

impl Pose {
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        Self { x, y, yaw }
    }
    pub fn pos(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// A body-frame velocity command: forward `vx`, lateral `vy` (m/s), yaw rate `omega` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Twist {
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

impl Twist {
    pub const fn new(vx: f64, vy: f64, omega: f64) -> Self {
        Self { vx, vy, omega }
    }
}

/// `(sin a, cos a)` with one argument reduction instead of two: the same bits as `libm::sin`
/// and `libm::cos` called apart (the same reduction and kernels; pinned by a test).
#[inline]
pub fn sin_cos(a: f64) -> (f64, f64) {
    libm::sincos(a)
}

/// Wraps an angle to (-pi, pi] the way the original does: atan2(sin a, cos a).
pub fn wrap_angle(a: f64) -> f64 {
    let (s, c) = sin_cos(a);
    libm::atan2(s, c)
}

/// Rotates a vector by `angle` (counter-clockwise).
pub fn rotate(v: Vec2, angle: f64) -> Vec2 {
    let (s, c) = sin_cos(angle);
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// World vector into the robot frame: rotation by -yaw.
pub fn to_robot_frame(v: Vec2, yaw: f64) -> Vec2 {
    let (s, c) = sin_cos(yaw);
    Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

/// Euclidean length with libm, so results do not depend on the platform's maths library.
pub fn norm(v: Vec2) -> f64 {
    libm::sqrt(v.x * v.x + v.y * v.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_keeps_pi_and_maps_minus_pi_to_pi_side() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-9);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_angle(-0.5 - 2.0 * PI) + 0.5).abs() < 1e-12);
    }

    /// `sin_cos` must equal the separate calls bit for bit: the simulator's trajectories (and
    /// the golden episodes) depend on it.
    #[test]
    fn sin_cos_equals_separate_calls_bit_for_bit() {
        let check = |a: f64| {
            let (s, c) = sin_cos(a);
            assert_eq!(s.to_bits(), libm::sin(a).to_bits(), "sin({a:e})");
            assert_eq!(c.to_bits(), libm::cos(a).to_bits(), "cos({a:e})");
        };
        let mut rng = crate::rng::stream_rng(0, 0);
        for _ in 0..200_000 {
            check(crate::rng::uniform(&mut rng, -4.0 * PI, 4.0 * PI)); // the simulator's yaws
            check(f64::from_bits(rand::RngCore::next_u64(&mut rng))); // every exponent, NaN, inf
        }
        // The small-argument thresholds of sin (2^-26) and cos (2^-27 sqrt 2) differ from
        // sincos's single one, and the reduction switches at pi/4: walk across all of them.
        for centre in [2f64.powi(-26), 2f64.powi(-27) * 2f64.sqrt(), PI / 4.0, 0.0] {
            let mut a = centre;
            let mut b = centre;
            for _ in 0..2000 {
                check(a);
                check(-a);
                check(b);
                check(-b);
                a = f64::from_bits(a.to_bits() + 1);
                b = f64::from_bits(b.to_bits().saturating_sub(1));
            }
        }
        for k in -64..=64 {
            check(k as f64 * PI / 4.0);
        }
    }

    #[test]
    fn robot_frame_inverts_rotation() {
        let v = Vec2::new(1.2, -0.7);
        let r = to_robot_frame(rotate(v, 0.9), 0.9);
        assert!((r - v).length() < 1e-12);
    }
}
