//! What a lookahead strategy may do with the environment at a decision: fork it. A fork is the
//! robot's own machinery (static map, planners with their random streams, path, goal, the
//! current scan) plus a world of obstacles; [`EnvAccess::believing`] puts the strategy's own
//! estimate in that world, so a strategy that forks only that way never reads the hidden state.
//! [`EnvAccess::truth`] and [`EnvAccess::true_obstacles`] read the hidden state (the oracle's
//! information); the lookahead rungs that may use them say so (docs/metrics.md §6), and a test
//! scrambles the hidden state to prove the others do not.

use nav_agents::Obstacle;

use crate::env::ReplanEnv;

/// A handle on the environment a decision is made in (see the module docs).
#[derive(Clone, Copy)]
pub struct EnvAccess<'a> {
    env: &'a ReplanEnv,
}

impl<'a> EnvAccess<'a> {
    pub(crate) fn new(env: &'a ReplanEnv) -> Self {
        Self { env }
    }

    /// A fork whose obstacles are `obstacles` instead of the true ones; the robot, its maps,
    /// planners, streams and current observation are the episode's. Records no trace.
    pub fn believing(&self, obstacles: &[Obstacle]) -> ReplanEnv {
        let mut e = self.env.fork();
        e.replace_obstacles(obstacles);
        e
    }

    /// [`Self::believing`], where passing within `margin_m` of an obstacle's collision reach
    /// counts as a collision (a cautious reading of an uncertain estimate).
    pub fn believing_with_margin(&self, obstacles: &[Obstacle], margin_m: f64) -> ReplanEnv {
        let mut e = self.believing(obstacles);
        e.set_obstacle_margin(margin_m);
        e
    }

    /// A fork of the true episode (hidden state included).
    pub fn truth(&self) -> ReplanEnv {
        self.env.fork()
    }

    /// The true obstacles, hidden state included.
    pub fn true_obstacles(&self) -> &'a [Obstacle] {
        self.env.simulator().obstacles()
    }

    /// The robot's own scans of the control steps since the last decision (its lidar runs every
    /// control step; a replan's steps pass without a decision).
    pub fn scans_since_decision(&self) -> &'a [crate::env::TimedScan] {
        self.env.scans_since_decision()
    }

    /// The path a replan now would plan, from the robot's own planner, stream, map and scan
    /// ([`ReplanEnv::preview_plan`]); reads nothing hidden.
    pub fn preview_plan(&self) -> Option<Vec<nav_world::Vec2>> {
        self.env.preview_plan()
    }

    /// The robot's goal.
    pub fn goal(&self) -> nav_world::Vec2 {
        self.env.goal()
    }

    /// The configured POMDP step length of a replan, in control steps.
    pub fn replan_steps(&self) -> u32 {
        self.env.config().replan_steps
    }

    /// The local planner's maximum speed, m/s.
    pub fn max_speed(&self) -> f64 {
        self.env.max_speed()
    }
}

impl std::fmt::Debug for EnvAccess<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("EnvAccess")
    }
}
