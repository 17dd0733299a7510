//! The unforeseen obstacle and its per-step update (docs/original-behaviour.md §3.1).
//!
//! Obstacles ignore each other, the pillars and the map border; the robot is the only thing they
//! react to, and it has already moved when they step (robot first, then every obstacle).

use crate::point_mass::point_mass_step;
use crate::reactive_stop::{ReactiveStopConfig, reactive_stop_step};
use crate::social_force::{SocialForceConfig, SocialForceState, social_force_step};
use nav_world::Vec2;

/// How an obstacle moves. The TOML names are `point-mass`, `social-force`, `reactive-stop`
/// (the original's `point_mass_model`, ... are accepted as aliases).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum MotionModel {
    /// Constant body-frame velocity and yaw rate (docs/original-behaviour.md §3.2). Sampled with
    /// zero velocities, so in
    /// the paper's scenarios these are the "unforeseen static" obstacles.
    #[serde(alias = "point_mass_model")]
    PointMass,
    /// Relaxes towards a rotating target velocity, repelled by the robot
    /// (docs/original-behaviour.md §3.3).
    #[serde(alias = "social_force_model")]
    SocialForce,
    /// Point mass that freezes while its 3-step prediction nears the robot
    /// (docs/original-behaviour.md §3.4).
    #[serde(alias = "reactive_stop_model")]
    ReactiveStop,
}

impl MotionModel {
    /// Every model, in the order of the original's model list (the sampler's index order).
    pub const ALL: [MotionModel; 3] = [
        MotionModel::PointMass,
        MotionModel::SocialForce,
        MotionModel::ReactiveStop,
    ];

    /// The TOML / CLI name.
    pub fn name(self) -> &'static str {
        match self {
            MotionModel::PointMass => "point-mass",
            MotionModel::SocialForce => "social-force",
            MotionModel::ReactiveStop => "reactive-stop",
        }
    }
}

/// The constants of all motion models together.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionConfig {
    /// Social-force constants (default: [`SocialForceConfig::default`]).
    pub social_force: SocialForceConfig,
    /// Reactive-stop constants (default: [`ReactiveStopConfig::default`]).
    pub reactive_stop: ReactiveStopConfig,
}

/// One circular obstacle the map does not know.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Obstacle {
    /// Centre, world frame, m.
    pub pos: Vec2,
    /// Heading, rad, wrapped to (-pi, pi] after every step.
    pub yaw: f64,
    /// Body-frame velocity (m/s), constant: the point-mass / reactive-stop velocity and the
    /// social-force target velocity.
    pub target_vel: Vec2,
    /// The social-force model's world-frame velocity state u (m/s), initialised to the sampled
    /// (vx, vy). Only the social-force model reads or changes it.
    pub vel: Vec2,
    /// Yaw rate, rad/s, constant.
    pub omega: f64,
    /// Radius, m (1.5 in the paper's scenarios; drawn as 14 px on the 0.1 m grid).
    pub radius: f64,
    /// How it moves.
    pub model: MotionModel,
}

impl Obstacle {
    /// An obstacle as the original stores a sampled one: both velocity fields start at the
    /// body-frame `v` (m/s); `omega` in rad/s, `radius` in m.
    pub fn new(pos: Vec2, yaw: f64, v: Vec2, omega: f64, radius: f64, model: MotionModel) -> Self {
        Self {
            pos,
            yaw,
            target_vel: v,
            vel: v,
            omega,
            radius,
            model,
        }
    }

    /// Advances by `dt` seconds with the default constants; `robot_pos` is the robot's position
    /// (m) after its own move this step.
    pub fn step(&mut self, robot_pos: Vec2, dt: f64) {
        self.step_with(robot_pos, dt, &MotionConfig::default());
    }

    /// Advances by `dt` seconds with the given constants.
    pub fn step_with(&mut self, robot_pos: Vec2, dt: f64, params: &MotionConfig) {
        match self.model {
            MotionModel::PointMass => {
                (self.pos, self.yaw) =
                    point_mass_step(self.pos, self.yaw, self.target_vel, self.omega, dt);
            }
            MotionModel::SocialForce => {
                let s = SocialForceState {
                    pos: self.pos,
                    yaw: self.yaw,
                    vel: self.vel,
                };
                let n = social_force_step(
                    s,
                    self.target_vel,
                    self.omega,
                    self.radius,
                    robot_pos,
                    dt,
                    &params.social_force,
                );
                (self.pos, self.yaw, self.vel) = (n.pos, n.yaw, n.vel);
            }
            MotionModel::ReactiveStop => {
                (self.pos, self.yaw) = reactive_stop_step(
                    self.pos,
                    self.yaw,
                    self.target_vel,
                    self.omega,
                    self.radius,
                    robot_pos,
                    dt,
                    &params.reactive_stop,
                );
            }
        }
    }

    /// True for a point-mass obstacle with zero velocities: it never moves.
    pub fn is_static(&self) -> bool {
        self.model == MotionModel::PointMass && self.target_vel == Vec2::ZERO && self.omega == 0.0
    }
}

/// Steps every obstacle by `dt` seconds with the default constants. Call it after the robot has
/// moved, with the robot's new position (docs/original-behaviour.md §3.1 order).
pub fn step_all(obstacles: &mut [Obstacle], robot_pos: Vec2, dt: f64) {
    step_all_with(obstacles, robot_pos, dt, &MotionConfig::default());
}

/// [`step_all`] with explicit constants.
pub fn step_all_with(obstacles: &mut [Obstacle], robot_pos: Vec2, dt: f64, params: &MotionConfig) {
    for o in obstacles {
        o.step_with(robot_pos, dt, params);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::social_force::SocialForceConfig;
    use nav_world::math::norm;

    /// Circumcentre of three points.
    fn circumcentre(a: Vec2, b: Vec2, c: Vec2) -> Vec2 {
        let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
        let (a2, b2, c2) = (a.length_squared(), b.length_squared(), c.length_squared());
        Vec2::new(
            (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d,
            (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d,
        )
    }

    #[test]
    fn point_mass_traces_a_circle_of_radius_v_over_omega() {
        let v = Vec2::new(0.6, -0.8); // |v| = 1
        let omega = 0.5; // radius 2 m
        let mut o = Obstacle::new(
            Vec2::new(10.0, 10.0),
            0.3,
            v,
            omega,
            1.5,
            MotionModel::PointMass,
        );
        let robot = Vec2::new(10.5, 10.5); // irrelevant for a point mass
        let mut pts = vec![o.pos];
        for _ in 0..2000 {
            o.step(robot, 0.1);
            pts.push(o.pos);
            assert!(o.yaw > -std::f64::consts::PI && o.yaw <= std::f64::consts::PI);
        }
        let c = circumcentre(pts[0], pts[1], pts[2]);
        // Discrete polygon vertices lie on a circle of radius (|v| dt / 2) / sin(omega dt / 2)
        // = 2.000208..., within 1e-3 of |v|/|omega|, with a fixed centre.
        for p in &pts {
            let r = norm(*p - c);
            assert!((r - 2.0).abs() < 1e-3, "radius {r}");
        }
        let late = circumcentre(pts[1500], pts[1700], pts[1900]);
        assert!((late - c).length() < 1e-6, "centre drifted {c} -> {late}");
    }

    #[test]
    fn static_point_mass_never_moves() {
        let mut o = Obstacle::new(
            Vec2::new(3.0, 4.0),
            -1.672_763_051_760_382,
            Vec2::ZERO,
            0.0,
            1.5,
            MotionModel::PointMass,
        );
        assert!(o.is_static());
        let start = o;
        for k in 0..500 {
            // Robot passing right through it: no reaction.
            o.step(Vec2::new(3.0 + 0.01 * k as f64, 4.0), 0.1);
        }
        assert_eq!(o.pos, start.pos);
        // atan2(sin, cos) may move the yaw by an ulp (as in the original); nothing else changes.
        assert!((o.yaw - start.yaw).abs() < 1e-12);
        assert_eq!(
            (o.vel, o.target_vel, o.omega),
            (start.vel, start.target_vel, start.omega)
        );
    }

    #[test]
    fn reactive_stop_freezes_near_the_robot_and_resumes_when_it_leaves() {
        let mut o = Obstacle::new(
            Vec2::ZERO,
            0.0,
            Vec2::new(1.0, 0.0),
            0.2,
            1.5,
            MotionModel::ReactiveStop,
        );
        // Robot 2.75 m ahead: the 3rd predicted position (~0.3, ~0) is < 2.5 m away -> frozen,
        // yaw included, for as long as the robot stays.
        let near = Vec2::new(2.75, 0.0);
        for _ in 0..20 {
            o.step(near, 0.1);
        }
        assert_eq!(o.pos, Vec2::ZERO);
        assert_eq!(o.yaw, 0.0);
        // Robot gone: moves with the unchanged stored velocities.
        let far = Vec2::new(2.75, 20.0);
        o.step(far, 0.1);
        assert!((o.pos - Vec2::new(0.1, 0.0)).length() < 1e-12, "{}", o.pos);
        assert!((o.yaw - 0.02).abs() < 1e-12);
        assert_eq!(o.target_vel, Vec2::new(1.0, 0.0));
        assert_eq!(o.omega, 0.2);
    }

    #[test]
    fn reactive_stop_moves_until_the_prediction_conflicts() {
        // Robot 2.85 m ahead: first step p3 = 0.3 -> 2.55 m, free; second step p3 = 0.4 -> 2.45,
        // stop. So it advances exactly one step and then waits.
        let mut o = Obstacle::new(
            Vec2::ZERO,
            0.0,
            Vec2::new(1.0, 0.0),
            0.0,
            1.5,
            MotionModel::ReactiveStop,
        );
        for _ in 0..10 {
            o.step(Vec2::new(2.85, 0.0), 0.1);
        }
        assert!((o.pos.x - 0.1).abs() < 1e-12, "{}", o.pos);
    }

    #[test]
    fn social_force_pushes_away_from_a_close_robot() {
        // A resting obstacle with zero target velocity, robot 1 m to its left: it accelerates
        // to +x; far away, the target term balances the weak repulsion, so the velocity settles
        // near tau * |F_rep| (quasi-steady state of u' = (0 - u)/tau + F_rep).
        let mut o = Obstacle::new(
            Vec2::ZERO,
            0.0,
            Vec2::ZERO,
            0.0,
            1.5,
            MotionModel::SocialForce,
        );
        let robot = Vec2::new(-1.0, 0.0);
        o.step(robot, 0.1);
        assert!(o.vel.x > 0.3 && o.vel.y.abs() < 1e-15, "{}", o.vel);
        for _ in 0..200 {
            o.step(robot, 0.1);
        }
        let rep = SocialForceConfig::default()
            .repulsion(o.pos, robot, 1.5)
            .length();
        assert!(
            o.pos.x > 4.0 && (o.vel.x - 0.5 * rep).abs() < 0.01,
            "{} {} {rep}",
            o.pos,
            o.vel
        );
    }

    #[test]
    fn step_all_steps_every_obstacle_once() {
        let a = Obstacle::new(
            Vec2::ZERO,
            0.0,
            Vec2::new(1.0, 0.0),
            0.0,
            1.5,
            MotionModel::PointMass,
        );
        let mut obs = [a, a, a];
        step_all(&mut obs, Vec2::new(50.0, 50.0), 0.1);
        for o in obs {
            assert!((o.pos.x - 0.1).abs() < 1e-12);
        }
    }
}
