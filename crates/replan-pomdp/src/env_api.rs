/// Length of the original's observation vector (docs/original-behaviour.md §9.3).
pub const OBS_DIM: usize = 62;

/// The POMDP action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// Keep the current reference path (the network's output 0).
    Keep = 0,
    /// Replan (the network's output 1).
    Replan = 1,
}

impl Action {
    pub fn from_index(a: usize) -> Self {
        if a == 1 { Action::Replan } else { Action::Keep }
    }
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One transition, Gymnasium style.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub obs: Vec<f32>,
    pub reward: f64,
    /// The episode ended by goal or collision.
    pub terminated: bool,
    /// The original's `TimeLimit.truncated`: the control-step count reached the limit. As in the
    /// original it is set even when the episode also ended by goal or collision, and a learner
    /// must then bootstrap (docs/original-behaviour.md §9.5).
    pub truncated: bool,
}

impl Step {
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A discrete-action environment with float observations (the trainer's view of the POMDP).
pub trait Env: Send {
    fn obs_dim(&self) -> usize;
    fn num_actions(&self) -> usize;
    /// Starts an episode from `seed`; returns the first observation.
    fn reset(&mut self, seed: u64) -> Vec<f32>;
    fn step(&mut self, action: usize) -> Step;
    /// Whether the last finished episode reached the goal (for `rollout/success_rate`).
    fn last_success(&self) -> bool {
        false
    }
}
