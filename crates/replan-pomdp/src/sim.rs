//! The simulator: robot then obstacles per step (docs/original-behaviour.md §3.1), merged map,
//! lidar, collision flag.

use std::sync::Arc;

use nav_agents::{MotionConfig, Obstacle, step_all_with};
use nav_world::{CONTROL_DT_S, Cell, Lidar, MergedMap, Pose, RobotState, StaticLayer, Twist, Vec2};

/// What the simulator observes of one state (the original's per-step observation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimObservation {
    pub pose: Pose,
    pub velocity: Twist,
    /// Lidar hit cells of the merged map, i-major then j-minor.
    pub hits: Vec<Cell>,
    /// The robot cell is within the collision radius of a pillar or obstacle cell.
    pub collision: bool,
}

/// Robot, moving obstacles and the ground-truth merged map.
#[derive(Debug, Clone)]
pub struct Simulator {
    merged: MergedMap,
    lidar: Lidar,
    robot: RobotState,
    obstacles: Vec<Obstacle>,
    motion: MotionConfig,
    robot_radius_m: f64,
    obs: SimObservation,
    centres: Vec<Vec2>,
    /// The centre distance (metres) within which the robot collides with an obstacle under a
    /// safety margin (its painted reach plus the margin); 0 in every real episode, set only in
    /// a lookahead's predicted world.
    margin_reach_m: f64,
}

impl Simulator {
    pub fn new(layer: Arc<StaticLayer>, robot_radius_m: f64) -> Self {
        Self {
            merged: MergedMap::new(layer),
            lidar: Lidar::default(),
            robot: RobotState::default(),
            obstacles: Vec::new(),
            motion: MotionConfig::default(),
            robot_radius_m,
            obs: SimObservation::default(),
            centres: Vec::new(),
            margin_reach_m: 0.0,
        }
    }

    /// Places the robot (at rest) and the obstacles, and observes.
    pub fn reset(&mut self, start: Pose, obstacles: &[Obstacle]) {
        self.robot = RobotState {
            pose: start,
            velocity: Twist::default(),
        };
        self.obstacles.clear();
        self.obstacles.extend_from_slice(obstacles);
        self.paint_obstacles();
        self.observe();
    }

    /// One control step: the robot moves with `cmd`, then every obstacle reacts to its new position.
    pub fn step(&mut self, cmd: Twist) {
        self.robot.step(cmd, CONTROL_DT_S);
        step_all_with(
            &mut self.obstacles,
            self.robot.pose.pos(),
            CONTROL_DT_S,
            &self.motion,
        );
        self.paint_obstacles();
        self.observe();
    }

    /// Replaces the obstacles (a predicted world) without observing: the current observation
    /// stays what the robot saw.
    pub fn replace_obstacles(&mut self, obstacles: &[Obstacle]) {
        self.obstacles.clear();
        self.obstacles.extend_from_slice(obstacles);
        self.paint_obstacles();
    }

    fn paint_obstacles(&mut self) {
        self.centres.clear();
        self.centres.extend(self.obstacles.iter().map(|o| o.pos));
        self.merged.set_obstacles(&self.centres);
    }

    fn observe(&mut self) {
        let pos = self.robot.pose.pos();
        self.obs.pose = self.robot.pose;
        self.obs.velocity = self.robot.velocity;
        self.lidar.scan(&self.merged, pos, &mut self.obs.hits);
        self.obs.collision =
            self.merged.collision(pos, self.robot_radius_m) || self.within_margin(pos);
    }

    /// Sets the obstacle collision margin (see the field); observes nothing. The reach is the
    /// obstacle disk's radius plus the robot's collision distance, both in cells, plus the
    /// margin, computed once here rather than at every control step.
    pub fn set_obstacle_margin(&mut self, margin_m: f64) {
        self.margin_reach_m = if margin_m > 0.0 {
            let g = self.merged.geom();
            let robot_d2 = nav_world::collision_max_d2(g.resolution, self.robot_radius_m) as f64;
            (self.merged.radius_px() as f64 + robot_d2.sqrt()) * g.res() + margin_m
        } else {
            0.0
        };
    }

    /// The robot at `pos` is within the margin reach of an obstacle's painted centre cell.
    fn within_margin(&self, pos: Vec2) -> bool {
        if self.margin_reach_m <= 0.0 {
            return false;
        }
        let g = self.merged.geom();
        let p = g.cell_center(g.world_to_cell(pos));
        self.centres
            .iter()
            .any(|c| (g.cell_center(g.world_to_cell(*c)) - p).length() < self.margin_reach_m)
    }

    /// The observation of the current state.
    pub fn observation(&self) -> &SimObservation {
        &self.obs
    }

    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    pub fn merged(&self) -> &MergedMap {
        &self.merged
    }
}
