//! Replay buffers: SB3's uniform buffer and the original's prioritized buffer, plus their
//! binary snapshot format for resumable checkpoints.

pub(crate) mod codec;
pub(crate) mod nstep;
pub(crate) mod per;
pub(crate) mod storage;
pub(crate) mod sum_tree;
pub(crate) mod uniform;

use nav_world::rng::SimRng;

pub use nstep::{NStepTransition, NStepWindow, PendingStep};
pub use per::{PerConfig, PerReplay};
pub use storage::{Batch, VecTransition};
pub(crate) use uniform::UniformReplay;

/// The trainer's buffer.
#[derive(Debug, Clone, PartialEq)]
pub enum Replay {
    Uniform(UniformReplay),
    Per(PerReplay),
}

impl Replay {
    /// Stores one vector step.
    pub fn add(&mut self, t: &VecTransition<'_>) {
        match self {
            Replay::Uniform(r) => r.add(t),
            Replay::Per(r) => r.add(t),
        }
    }

    /// Samples a batch; `None` only for an empty uniform buffer.
    pub fn sample(&mut self, n: usize, rng: &mut SimRng) -> Option<Batch> {
        match self {
            Replay::Uniform(r) => r.sample(n, rng),
            Replay::Per(r) => Some(r.sample(n, rng)),
        }
    }

    /// Keeps a bootstrap discount per transition (n-step replay); `fill` for unwritten slots.
    pub fn enable_discounts(&mut self, fill: f32) {
        match self {
            Replay::Uniform(r) => r.storage.enable_discounts(fill),
            Replay::Per(r) => r.storage.enable_discounts(fill),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        match self {
            Replay::Uniform(r) => r.len(),
            Replay::Per(r) => r.len(),
        }
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// PER beta (None for uniform).
    pub fn beta(&self) -> Option<f64> {
        match self {
            Replay::Uniform(_) => None,
            Replay::Per(r) => Some(r.beta()),
        }
    }
}
