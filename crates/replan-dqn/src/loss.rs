//! What a gradient step takes and gives, shared by the learner and both of its kernels (so the
//! kernels need nothing of the learner that calls them).

use crate::config::IsWeights;

/// Which error the PER priorities use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PriorityError {
    /// |Q(s,0) - Q(s,1)| (the paper's).
    QDiff,
    /// |Q(s,a) - target|.
    Td,
}

/// Loss settings of a gradient step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossConfig {
    /// Discount of the bootstrap, used where the batch carries no per-sample discounts.
    pub gamma: f64,
    pub max_grad_norm: f64,
    pub is_weights: IsWeights,
    /// Double DQN: bootstrap from Q_target(s', argmax_a Q_online(s', a)) (`DqnConfig::double_q`).
    pub double_q: bool,
}

/// Outcome of one gradient step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    pub loss: f32,
    /// Errors for the priorities, computed with the pre-step online net (empty if not asked).
    pub priority_errors: Vec<f64>,
}
