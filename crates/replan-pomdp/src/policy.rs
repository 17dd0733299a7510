use crate::env_api::{Action, OBS_DIM};

/// What a replanning policy sees before each POMDP step: the observation plus the fields the
/// rule-based strategies need (design.md section 6).
#[derive(Debug, Clone, Copy)]
pub struct PolicyContext<'a> {
    pub obs: &'a [f32; OBS_DIM],
    /// Control steps elapsed in the episode.
    pub step_count: u32,
    /// Accumulated stuck time, seconds (spec 8, stuck detection).
    pub stuck_time: f64,
    /// Travelled path length so far, metres.
    pub travelled: f64,
    /// Distance from the robot (post-step) to the goal, metres.
    pub dist_to_goal: f64,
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
}
