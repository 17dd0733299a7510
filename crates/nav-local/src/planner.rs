use nav_world::{BlockedGrid, Pose, Twist, Vec2};

/// What a local planner sees at one control step.
#[derive(Debug, Clone, Copy)]
pub struct LocalContext<'a> {
    /// The local costmap: pillars plus the current scan hits, inflated by 1.1 m.
    pub map: &'a BlockedGrid,
    /// The robot pose of the observation.
    pub pose: Pose,
    /// The robot's current body-frame velocity (the last command).
    pub velocity: Twist,
    /// The goal position, m (the goal test is |pose - goal| < 1.0 m).
    pub goal: Vec2,
    /// The reference path (world points).
    pub path: &'a [Vec2],
}

/// What a local planner returns (the original's `LocalPlannerOutput`, trimmed).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocalOutput {
    /// The body-frame command (vx, vy in m/s, omega in rad/s).
    pub command: Twist,
    /// The goal test (distance < 1.0 m) on the given pose; the command is then zero.
    pub goal_reached: bool,
    /// Index of the sub-goal on the path (0 on a goal / no-path shortcut).
    pub sub_goal_index: usize,
    /// False when every candidate was infeasible and the fallback command was used.
    pub feasible: bool,
}

/// A local planner, called once per control step.
pub trait LocalPlanner: Send + LocalPlannerClone {
    fn step(&mut self, ctx: &LocalContext<'_>) -> LocalOutput;
    /// Restarts the planner's random stream for a new episode (no-op for deterministic planners).
    fn reseed(&mut self, seed: u64);
    /// The speed bound used for the optimal time OT: sqrt(vx_max^2 + vy_max^2)
    /// (docs/original-behaviour.md §4.2).
    fn max_speed(&self) -> f64;
    /// The CLI name: `dwa` or `mpc`.
    fn name(&self) -> &'static str;
}

/// Cloning a boxed planner with its random stream and scratch state, so a forked episode drives
/// exactly as its parent would. Implemented for every `Clone` planner.
pub trait LocalPlannerClone {
    fn box_clone(&self) -> Box<dyn LocalPlanner>;
}

impl<T: LocalPlanner + Clone + 'static> LocalPlannerClone for T {
    fn box_clone(&self) -> Box<dyn LocalPlanner> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn LocalPlanner> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}
