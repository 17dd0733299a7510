//! SB3's `ReplayBuffer` (optimize_memory_usage = false, handle_timeout_termination = true).
//!
//! Sampling: `batch` slot indices uniform in [0, filled slots), then `batch` env indices uniform
//! in [0, n_envs) (numpy's order, with our own RNG). Timeouts are stored and cancel `done` in the
//! target, so time-limit ends still bootstrap.

use nav_world::rng::{SimRng, below};

use super::storage::{Batch, Storage, VecTransition};

/// Uniform replay over slots of n_envs transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformReplay {
    pub(crate) storage: Storage,
}

impl UniformReplay {
    /// `slots` = buffer_size / n_envs.
    pub fn new(slots: usize, n_envs: usize, obs_dim: usize) -> Self {
        UniformReplay {
            storage: Storage::new(slots, n_envs, obs_dim),
        }
    }

    /// Stores one vector step.
    pub fn add(&mut self, t: &VecTransition<'_>) {
        self.storage.add(t);
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.storage.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Samples `n` transitions with replacement; `None` if empty.
    pub fn sample(&self, n: usize, rng: &mut SimRng) -> Option<Batch> {
        let s = &self.storage;
        let upper = if s.full { s.slots } else { s.pos };
        if upper == 0 {
            return None;
        }
        let slots: Vec<usize> = (0..n).map(|_| below(rng, upper as u64) as usize).collect();
        let envs: Vec<usize> = (0..n)
            .map(|_| below(rng, s.n_envs as u64) as usize)
            .collect();
        let mut b = s.start_batch(n);
        for (&slot, &env) in slots.iter().zip(&envs) {
            s.push_sample(&mut b, slot, env);
        }
        b.weights = vec![1.0; n];
        Some(b)
    }
}
