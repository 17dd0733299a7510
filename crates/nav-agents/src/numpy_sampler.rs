//! The scenario draws of the original's parameter handler on its NumPy stream
//! (`rng = "numpy"`, docs/fidelity.md deviation 1): unlike [`crate::ScenarioSampler`] this makes
//! the two obstacle-size draws, the two `init` draws before the feasibility loop, and takes the
//! indices from NumPy's buffered 32-bit words, so episode seed s draws the original's
//! scenario s.

use crate::error::ScenarioError;
use crate::obstacle::{MotionModel, Obstacle};
use crate::sampler::Draw;
use crate::scenario::{ObstacleSpec, Scenario};
use nav_world::numpy::Generator;
use nav_world::{Pose, Vec2};

/// Draws starts, goals and obstacles for one scenario from a NumPy `default_rng(seed)`.
#[derive(Debug, Clone)]
pub struct NumpySampler {
    starts: Vec<Pose>,
    goals: Vec<Vec2>,
    spec: ObstacleSpec,
}

impl NumpySampler {
    /// A sampler for `scenario`.
    ///
    /// # Errors
    /// The scenario's [`Scenario::validate`] error.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self {
            starts: scenario.start_poses(),
            goals: scenario.goal_points(),
            spec: scenario.obstacles.clone(),
        })
    }

    /// The stream of episode `seed` after the parameter handler's two `init` calls (in the
    /// constructor and at the top of `reset()`, each start, goal, obstacles), ready for the
    /// feasibility loop's first candidate.
    pub fn episode_stream(&self, seed: u64) -> Generator {
        let mut g = Generator::default_rng(seed);
        for _ in 0..2 {
            self.start(&mut g);
            self.goal(&mut g);
            self.obstacles(&mut g);
        }
        g
    }

    /// One feasibility candidate: start, obstacles, goal.
    pub fn sample(&self, g: &mut Generator) -> Draw {
        let start = self.start(g);
        let obstacles = self.obstacles(g);
        let goal = self.goal(g);
        Draw {
            start,
            goal,
            obstacles,
        }
    }

    fn start(&self, g: &mut Generator) -> Pose {
        self.starts[g.choice_index(self.starts.len())]
    }

    fn goal(&self, g: &mut Generator) -> Vec2 {
        self.goals[g.choice_index(self.goals.len())]
    }

    /// Per obstacle: the constant size as two doubles (discarded), x, y, yaw, vx, vy, omega,
    /// then the model index; point-mass velocities are zeroed after the draw.
    fn obstacles(&self, g: &mut Generator) -> Vec<Obstacle> {
        let s = &self.spec;
        (0..s.count)
            .map(|_| {
                g.random();
                g.random();
                let x = g.uniform(s.x[0], s.x[1]);
                let y = g.uniform(s.y[0], s.y[1]);
                let yaw = g.uniform(s.yaw[0], s.yaw[1]);
                let vx = g.uniform(s.vx[0], s.vx[1]);
                let vy = g.uniform(s.vy[0], s.vy[1]);
                let omega = g.uniform(s.omega[0], s.omega[1]);
                let model = s.models[g.choice_index(s.models.len())];
                let (v, omega) = match model {
                    MotionModel::PointMass => (Vec2::ZERO, 0.0),
                    _ => (Vec2::new(vx, vy), omega),
                };
                Obstacle::new(Vec2::new(x, y), yaw, v, omega, s.radius_m, model)
            })
            .collect()
    }
}
