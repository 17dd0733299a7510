//! Observation history: a network input of the current observation and the `k` previous ones
//! of the episode, newest first, `[o_t, o_{t-1}, .., o_{t-k}]`, padded at the start of an
//! episode with its first observation (docs/learnability.md: the layout the history
//! classifiers were fitted on). A model's history is told by its input width, `62 (k + 1)`, so
//! a model file needs no extra field and `k = 0` is the paper's network.

use replan_pomdp::{Env, OBS_DIM, Step};

/// The longest history a model may take (an input of 62 x 33 = 2046 values).
pub const MAX_HISTORY: usize = 32;

/// The history length of a network with `in_dim` inputs over observations of `obs_dim` values:
/// `Some(k)` when `in_dim = obs_dim (k + 1)` with `k <= MAX_HISTORY`.
pub fn history_of_input(in_dim: usize, obs_dim: usize) -> Option<usize> {
    if obs_dim == 0 || in_dim == 0 || !in_dim.is_multiple_of(obs_dim) {
        return None;
    }
    let k = in_dim / obs_dim - 1;
    (k <= MAX_HISTORY).then_some(k)
}

/// A rolling window of the last `k + 1` observations of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct ObsHistory {
    obs_dim: usize,
    k: usize,
    /// `[o_t, o_{t-1}, .., o_{t-k}]`, each `obs_dim` long; empty until the episode's first push.
    window: Vec<f32>,
}

impl ObsHistory {
    /// A history of `k` previous observations of `obs_dim` values each.
    pub fn new(obs_dim: usize, k: usize) -> Self {
        ObsHistory {
            obs_dim,
            k,
            window: Vec::new(),
        }
    }

    /// The history length `k`.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The width of the stacked input, `obs_dim (k + 1)`.
    pub fn input_dim(&self) -> usize {
        self.obs_dim * (self.k + 1)
    }

    /// Forgets the episode (the next push starts a new one).
    pub fn reset(&mut self) {
        self.window.clear();
    }

    /// Takes in the next observation of the episode and returns the stacked input.
    ///
    /// # Panics
    /// When `obs` is not `obs_dim` long (a caller's bug: every environment's observation has
    /// its fixed width).
    pub fn push(&mut self, obs: &[f32]) -> &[f32] {
        assert_eq!(obs.len(), self.obs_dim, "observation width");
        if self.window.is_empty() {
            self.window = obs.repeat(self.k + 1);
        } else {
            let d = self.obs_dim;
            self.window.copy_within(0..d * self.k, d);
            self.window[..d].copy_from_slice(obs);
        }
        &self.window
    }

    /// The stacked input of the last push (empty before the first).
    pub fn input(&self) -> &[f32] {
        &self.window
    }
}

/// An environment whose observation is the stacked history of another's, so the DQN trainer
/// learns on `[o_t, .., o_{t-k}]` without a change to its replay or its resume (a resumed
/// run replays its actions, which rebuilds the window).
pub struct HistoryEnv<E> {
    inner: E,
    history: ObsHistory,
}

impl<E: Env> HistoryEnv<E> {
    /// `inner` with a history of `k` previous observations.
    pub fn new(inner: E, k: usize) -> Self {
        let d = inner.obs_dim();
        HistoryEnv {
            inner,
            history: ObsHistory::new(d, k),
        }
    }

    /// The wrapped environment.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Env> Env for HistoryEnv<E> {
    fn obs_dim(&self) -> usize {
        self.history.input_dim()
    }

    fn num_actions(&self) -> usize {
        self.inner.num_actions()
    }

    fn reset(&mut self, seed: u64) -> Vec<f32> {
        self.history.reset();
        let first = self.inner.reset(seed);
        self.history.push(&first).to_vec()
    }

    fn step(&mut self, action: usize) -> Step {
        let mut st = self.inner.step(action);
        st.obs = self.history.push(&st.obs).to_vec();
        st
    }

    fn last_success(&self) -> bool {
        self.inner.last_success()
    }
}

/// The stacked width of a policy over the POMDP's observation with history `k`.
pub fn pomdp_input_dim(k: usize) -> usize {
    OBS_DIM * (k + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_is_newest_first_and_padded_with_the_first() {
        let mut h = ObsHistory::new(2, 2);
        assert_eq!(h.push(&[1.0, 1.5]), &[1.0, 1.5, 1.0, 1.5, 1.0, 1.5]);
        assert_eq!(h.push(&[2.0, 2.5]), &[2.0, 2.5, 1.0, 1.5, 1.0, 1.5]);
        assert_eq!(h.push(&[3.0, 3.5]), &[3.0, 3.5, 2.0, 2.5, 1.0, 1.5]);
        assert_eq!(h.push(&[4.0, 4.5]), &[4.0, 4.5, 3.0, 3.5, 2.0, 2.5]);
        h.reset();
        assert_eq!(h.push(&[9.0, 9.5]), &[9.0, 9.5, 9.0, 9.5, 9.0, 9.5]);
        let mut none = ObsHistory::new(2, 0);
        none.push(&[1.0, 2.0]);
        assert_eq!(none.push(&[3.0, 4.0]), &[3.0, 4.0]);
    }

    #[test]
    fn history_is_told_by_the_input_width() {
        assert_eq!(history_of_input(62, 62), Some(0));
        assert_eq!(history_of_input(248, 62), Some(3));
        assert_eq!(history_of_input(100, 62), None);
        assert_eq!(history_of_input(62 * 34, 62), None);
        assert_eq!(history_of_input(0, 62), None);
        assert_eq!(pomdp_input_dim(3), 248);
    }
}
