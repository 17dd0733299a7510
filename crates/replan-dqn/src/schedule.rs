//! The training schedule (docs/original-behaviour.md §10.1), separated from the networks so it can
//! be pinned by tests.
//!
//! SB3's off-policy loop: roll-outs of `train_freq` vector steps; after every vector step
//! `num_timesteps += n_envs`, epsilon is re-evaluated and `_on_step` counts calls (a hard target
//! copy every `max(target_update_interval / n_envs, 1)` calls, from the very first call, also
//! during warm-up); after every roll-out, if `num_timesteps > learning_starts`, train with
//! `gradient_steps` (or, for -1, the roll-out's `train_freq * n_envs` transitions).

use crate::config::DqnConfig;

/// Counter-only view of the schedule.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Schedule {
    pub n_envs: u64,
    pub total_timesteps: u64,
    pub learning_starts: u64,
    pub train_freq: u64,
    pub gradient_steps: i64,
    /// Target copy interval in vector steps (already divided by n_envs).
    pub target_every: u64,
    pub exploration_fraction: f64,
    pub eps_start: f64,
    pub eps_end: f64,
}

/// What happens at the end of one vector step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct StepEvents {
    /// Hard copy online -> target now (before any training of this step).
    pub target_copy: bool,
    /// Gradient steps to run now (0 = none).
    pub gradient_steps: u64,
}

impl Schedule {
    /// The schedule of a config.
    pub(crate) fn new(cfg: &DqnConfig) -> Self {
        let n_envs = cfg.n_envs as u64;
        Schedule {
            n_envs,
            total_timesteps: cfg.total_timesteps,
            learning_starts: cfg.learning_starts,
            train_freq: cfg.train_freq,
            gradient_steps: cfg.gradient_steps,
            target_every: (cfg.target_update_interval / n_envs.max(1)).max(1),
            exploration_fraction: cfg.exploration_fraction,
            eps_start: cfg.exploration_initial_eps,
            eps_end: cfg.exploration_final_eps,
        }
    }

    /// SB3's `get_linear_fn(start, end, fraction)` at `num_timesteps` transitions.
    pub(crate) fn epsilon(&self, num_timesteps: u64) -> f64 {
        let progress = num_timesteps as f64 / self.total_timesteps.max(1) as f64;
        if progress > self.exploration_fraction {
            self.eps_end
        } else {
            self.eps_start + progress * (self.eps_end - self.eps_start) / self.exploration_fraction
        }
    }

    /// Whether actions are uniform random (warm-up) with `num_timesteps` collected so far.
    pub(crate) fn warmup(&self, num_timesteps: u64) -> bool {
        num_timesteps < self.learning_starts
    }

    /// Whether the run is finished: SB3 checks only between roll-outs, so a run ends on the
    /// first roll-out boundary with num_timesteps >= total.
    pub(crate) fn finished(&self, vector_steps: u64, num_timesteps: u64) -> bool {
        vector_steps.is_multiple_of(self.train_freq) && num_timesteps >= self.total_timesteps
    }

    /// Events after vector step number `vector_steps` (1-based) with `num_timesteps` collected.
    pub(crate) fn after_vector_step(&self, vector_steps: u64, num_timesteps: u64) -> StepEvents {
        let target_copy = vector_steps.is_multiple_of(self.target_every);
        let rollout_end = vector_steps.is_multiple_of(self.train_freq);
        let gradient_steps =
            if rollout_end && num_timesteps > 0 && num_timesteps > self.learning_starts {
                if self.gradient_steps >= 0 {
                    self.gradient_steps as u64
                } else {
                    self.train_freq * self.n_envs
                }
            } else {
                0
            };
        StepEvents {
            target_copy,
            gradient_steps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_length_schedule_matches_the_shipped_models() {
        let s = Schedule::new(&DqnConfig::default());
        assert_eq!(s.target_every, 150);
        let (mut t, mut k) = (0u64, 0u64);
        let (mut updates, mut trains, mut copies) = (0u64, 0u64, 0u64);
        let mut first_train_at = None;
        let mut copy_steps = Vec::new();
        let mut random_steps = 0u64;
        loop {
            if s.warmup(t) {
                random_steps += 1;
            }
            k += 1;
            t += s.n_envs;
            let ev = s.after_vector_step(k, t);
            if ev.target_copy {
                copies += 1;
                copy_steps.push(k);
            }
            if ev.gradient_steps > 0 {
                assert_eq!(ev.gradient_steps, 40);
                first_train_at.get_or_insert(t);
                updates += ev.gradient_steps;
                trains += 1;
            }
            if s.finished(k, t) {
                break;
            }
        }
        assert_eq!(k, 5000);
        assert_eq!(t, 100_000);
        assert_eq!(updates, 96_000);
        assert_eq!(trains, 2400);
        assert_eq!(first_train_at, Some(4040));
        assert_eq!(copies, 33);
        assert_eq!(&copy_steps[..3], &[150, 300, 450]);
        assert_eq!(random_steps, 200); // vector steps started with num_timesteps < 4000
        assert_eq!(s.epsilon(0), 1.0);
        assert!((s.epsilon(4000) - 0.62).abs() < 1e-12);
        assert!((s.epsilon(5000) - 0.525).abs() < 1e-12);
        assert!((s.epsilon(10_000) - 0.05).abs() < 1e-12);
        assert_eq!(s.epsilon(10_020), 0.05);
        assert_eq!(s.epsilon(100_000), 0.05);
    }
}
