use nav_world::{Cell, Pose, StaticLayer, Twist, Vec2};

use crate::env_access::EnvAccess;
use crate::env_api::{Action, OBS_DIM};

/// What the global planner would see at a decision: the static map plus the current scan hits
/// (docs/design.md §6: planners see pillars + scan hits). Nav2's condition nodes check paths
/// against it.
#[derive(Debug, Clone, Copy)]
pub struct CostmapView<'a> {
    /// The known map and its distance field.
    pub layer: &'a StaticLayer,
    /// Lidar hit cells of the current observation.
    pub hits: &'a [Cell],
    /// Robot radius (the inscribed radius of a circular footprint), metres.
    pub robot_radius_m: f64,
}

/// What a replanning policy sees before each POMDP step: the observation plus the fields the
/// rule-based strategies and Nav2's triggers need (docs/design.md §6).
#[derive(Debug, Clone, Copy)]
pub struct PolicyContext<'a> {
    pub obs: &'a [f32; OBS_DIM],
    /// Control steps elapsed in the episode.
    pub step_count: u32,
    /// Accumulated stuck time, seconds (docs/original-behaviour.md §8, stuck detection).
    pub stuck_time: f64,
    /// Travelled path length so far, metres.
    pub travelled: f64,
    /// Distance from the robot (post-step) to the goal, metres.
    pub dist_to_goal: f64,
    /// Simulated time since reset, seconds (control steps x dt).
    pub time_s: f64,
    /// Robot pose after the step.
    pub pose: Pose,
    /// Robot velocity after the step (body frame).
    pub velocity: Twist,
    /// The current reference path.
    pub path: &'a [Vec2],
    /// Successful plans this episode, the reset plan included; it changes exactly when the
    /// path is replaced.
    pub plans: u32,
    /// Replans the policy requested so far (failed ones included, the reset plan not).
    pub replans: u32,
    /// The planner's current view of the world.
    pub costmap: CostmapView<'a>,
    /// Forks of the environment, for lookahead strategies; `None` outside an environment.
    pub env: Option<EnvAccess<'a>>,
}

impl<'a> PolicyContext<'a> {
    /// A context holding only an observation (every other field zero, an empty path, a tiny
    /// free map): for policies that read the observation alone, and for tests.
    pub fn minimal(obs: &'a [f32; OBS_DIM]) -> PolicyContext<'a> {
        static LAYER: std::sync::OnceLock<StaticLayer> = std::sync::OnceLock::new();
        let layer = LAYER.get_or_init(|| {
            StaticLayer::new(nav_world::OccupancyGrid::new_free(
                nav_world::GridGeometry {
                    width: 1,
                    height: 1,
                    resolution: 0.1,
                    origin: Vec2::ZERO,
                },
            ))
        });
        PolicyContext {
            obs,
            step_count: 0,
            stuck_time: 0.0,
            travelled: 0.0,
            dist_to_goal: 0.0,
            time_s: 0.0,
            pose: Pose::default(),
            velocity: Twist::default(),
            path: &[],
            plans: 1,
            replans: 0,
            costmap: CostmapView {
                layer,
                hits: &[],
                robot_radius_m: nav_world::ROBOT_RADIUS_M,
            },
            env: None,
        }
    }
}

/// A replanning strategy.
pub trait ReplanPolicy: Send {
    /// The CLI / table name (`time-based`, `dqn` ...).
    fn name(&self) -> String;
    /// Called at the start of each episode with the episode seed.
    fn reset(&mut self, seed: u64);
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action;
    /// A copy with the same internal state (countdowns, random stream), for forked episodes;
    /// `None` when the policy cannot be copied (counterfactual runs then refuse it).
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        None
    }
    /// The values of (keep, replan) behind the last [`ReplanPolicy::act`], for a strategy
    /// that scores both actions (a lookahead); `None` for the others, and when the last
    /// decision was not scored. Imitation weighs a decision by their difference.
    fn branch_values(&self) -> Option<[f64; 2]> {
        None
    }
}
