//! The raw scenario sampler (docs/original-behaviour.md §2.2): start, goal and obstacles from one
//! seeded stream.
//!
//! No feasibility test happens here (that needs a planner and lives in replan-pomdp); this only
//! draws. Bit-exact replay of NumPy's streams is not a goal, so the original's two draws of the
//! constant obstacle size are not made; the draw *order* per obstacle is kept.

use crate::error::ScenarioError;
use crate::obstacle::{MotionModel, Obstacle};
use crate::scenario::{ObstacleSpec, Scenario};
use nav_world::rng::{SimRng, below, uniform};
use nav_world::{Pose, Vec2};

/// One complete draw for an episode attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Start pose (m, m, rad).
    pub start: Pose,
    /// Goal position (m).
    pub goal: Vec2,
    /// The obstacles in their initial state.
    pub obstacles: Vec<Obstacle>,
}

/// Draws starts, goals and obstacles for one scenario. The caller owns the stream, normally
/// `stream_rng(episode_seed, stream::SCENARIO)`, and passes it to every call.
#[derive(Debug, Clone)]
pub struct ScenarioSampler {
    starts: Vec<Pose>,
    goals: Vec<Vec2>,
    spec: ObstacleSpec,
}

impl ScenarioSampler {
    /// A sampler for `scenario`.
    ///
    /// # Errors
    /// The scenario's [`Scenario::validate`] error (e.g. no candidates, no models, `lo > hi`),
    /// so that no draw can panic on a hand-built scenario.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self {
            starts: scenario.start_poses(),
            goals: scenario.goal_points(),
            spec: scenario.obstacles.clone(),
        })
    }

    /// A start pose: one candidate by a uniform index.
    pub fn sample_start(&self, rng: &mut SimRng) -> Pose {
        self.starts[below(rng, self.starts.len() as u64) as usize]
    }

    /// A goal position: one candidate by a uniform index, independent of the start (the two
    /// may coincide; the feasibility loop rejects that).
    pub fn sample_goal(&self, rng: &mut SimRng) -> Vec2 {
        self.goals[below(rng, self.goals.len() as u64) as usize]
    }

    /// `count` obstacles. Per obstacle, in this order: x, y, yaw, vx, vy, omega (uniform in
    /// their ranges), then the model by a uniform index over the model list. A point-mass
    /// obstacle has vx, vy and omega zeroed: an unforeseen static obstacle.
    pub fn sample_obstacles(&self, rng: &mut SimRng) -> Vec<Obstacle> {
        let s = &self.spec;
        let u = |rng: &mut SimRng, [lo, hi]: [f64; 2]| uniform(rng, lo, hi);
        (0..s.count)
            .map(|_| {
                let x = u(rng, s.x);
                let y = u(rng, s.y);
                let yaw = u(rng, s.yaw);
                let vx = u(rng, s.vx);
                let vy = u(rng, s.vy);
                let omega = u(rng, s.omega);
                let model = s.models[below(rng, s.models.len() as u64) as usize];
                let (v, omega) = match model {
                    MotionModel::PointMass => (Vec2::ZERO, 0.0),
                    _ => (Vec2::new(vx, vy), omega),
                };
                Obstacle::new(Vec2::new(x, y), yaw, v, omega, s.radius_m, model)
            })
            .collect()
    }

    /// One draw in the order of the original's feasibility retry (docs/original-behaviour.md §2.4):
    /// start, obstacles,
    /// goal.
    pub fn sample(&self, rng: &mut SimRng) -> Draw {
        let start = self.sample_start(rng);
        let obstacles = self.sample_obstacles(rng);
        let goal = self.sample_goal(rng);
        Draw {
            start,
            goal,
            obstacles,
        }
    }
}
