//! Optional per-control-step recording of an episode, for figures and animations.

use nav_agents::Obstacle;
use nav_world::{Cell, Pose, Vec2};

use crate::sim::SimObservation;

/// One replanning point.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanMark {
    /// Robot position of the observation the plan was made from.
    pub pos: Vec2,
    /// Control step at which the plan took effect.
    pub control_step: u32,
    /// False when the planner failed and the old path was kept.
    pub success: bool,
}

/// The recorded episode: robot poses, obstacle positions, lidar hits and the collision flag per
/// control step, every reference path (the reset path, then the path after each replan) and the
/// replanning points. docs/trace.md describes every field.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeTrace {
    pub start: Pose,
    pub goal: Vec2,
    pub robot: Vec<Pose>,
    /// `obstacles[k]` holds the obstacle centres after control step k (k = 0: at reset).
    pub obstacles: Vec<Vec<Vec2>>,
    pub obstacle_radius_m: f64,
    /// `lidar[k]`: the lidar hit cells of the merged map (pillars and obstacles) seen from
    /// `robot[k]`, i-major then j-minor, as the simulator observed them (docs/trace.md).
    pub lidar: Vec<Vec<Cell>>,
    /// `collision[k]`: the robot at `robot[k]` is within its radius of a pillar or obstacle cell.
    pub collision: Vec<bool>,
    pub paths: Vec<Vec<Vec2>>,
    pub replans: Vec<ReplanMark>,
}

impl EpisodeTrace {
    pub(crate) fn begin(
        &mut self,
        start: Pose,
        goal: Vec2,
        obstacles: &[Obstacle],
        obs: &SimObservation,
        path: &[Vec2],
    ) {
        *self = Self {
            start,
            goal,
            robot: vec![start],
            obstacles: vec![obstacles.iter().map(|o| o.pos).collect()],
            obstacle_radius_m: obstacles.first().map_or(1.5, |o| o.radius),
            lidar: vec![obs.hits.clone()],
            collision: vec![obs.collision],
            paths: vec![path.to_vec()],
            replans: Vec::new(),
        };
    }

    pub(crate) fn control_step(
        &mut self,
        robot: Pose,
        obstacles: &[Obstacle],
        obs: &SimObservation,
    ) {
        self.robot.push(robot);
        self.obstacles
            .push(obstacles.iter().map(|o| o.pos).collect());
        self.lidar.push(obs.hits.clone());
        self.collision.push(obs.collision);
    }

    pub(crate) fn replan(&mut self, pos: Vec2, control_step: u32, success: bool, path: &[Vec2]) {
        self.replans.push(ReplanMark {
            pos,
            control_step,
            success,
        });
        self.paths.push(path.to_vec());
    }

    /// After the reset plan: its path is the episode's first reference path.
    pub(crate) fn restart_paths(&mut self, path: &[Vec2]) {
        self.replans.clear();
        self.paths = vec![path.to_vec()];
    }
}
