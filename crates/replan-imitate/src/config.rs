//! The settings of an imitation run (`replan imitate`, docs/imitation.md).

use serde::{Deserialize, Serialize};

use crate::error::ImitateError;

/// What the student is fitted to at each decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Loss {
    /// Cross-entropy with the teacher's action (behaviour cloning on DAgger's states).
    #[default]
    Ce,
    /// Cost-sensitive (AggreVaTe-style): with two actions, the expected regret of a decision
    /// reduces to a classification of the better action weighted by the regret of the worse,
    /// `|value(keep) - value(replan)|`; ties weigh nothing. Needs a teacher that scores both
    /// actions (the oracle, a lookahead).
    Regret,
}

impl Loss {
    pub fn name(self) -> &'static str {
        match self {
            Loss::Ce => "ce",
            Loss::Regret => "regret",
        }
    }
}

/// The widest hidden layer accepted (the DQN's bound: a typo of 100000 would need gigabytes).
pub const MAX_WIDTH: usize = replan_dqn::MAX_WIDTH;

/// DAgger's settings. Iteration 0 is driven by the teacher; iteration i >= 1 by the teacher
/// with probability `beta^i` at each decision, else by the student of iteration i - 1. The
/// teacher labels every visited decision; the student is refitted on all data so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImitateConfig {
    /// DAgger iterations (the first is the teacher's own episodes).
    pub iterations: u32,
    /// Episodes played per iteration.
    pub episodes_per_iteration: u32,
    /// The mixture's decay: the teacher drives a decision of iteration i with probability
    /// `beta^i` (0: the student alone from iteration 1, plain DAgger).
    pub beta: f64,
    pub loss: Loss,
    /// Previous observations in the student's input (`62 (k + 1)` values, as a DQN model).
    pub history: usize,
    /// Hidden layer widths (the DQN's default).
    pub net_arch: Vec<usize>,
    pub learning_rate: f64,
    pub batch_size: usize,
    /// Passes over the aggregated data at each iteration (the student is warm-started).
    pub epochs: u32,
    /// Share of the episodes held out from fitting, for the curves' accuracy.
    pub validation: f64,
    /// Seeds the episode seeds, the mixture, the split, the initial weights and the shuffles.
    pub seed: u64,
    /// Episodes on which each iteration's student is scored after the last iteration, the
    /// best SR returned as `model.safetensors` (ties: the later); 0 returns the last
    /// iteration's student. The episodes are seeds [`crate::SELECTION_SEED`].. (disjoint from
    /// the evaluation seeds 0..). Not written when 0, so earlier runs keep their cache keys.
    #[serde(skip_serializing_if = "is_zero")]
    pub select_episodes: u32,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

impl Default for ImitateConfig {
    fn default() -> Self {
        ImitateConfig {
            iterations: 6,
            episodes_per_iteration: 40,
            beta: 0.5,
            loss: Loss::Ce,
            history: 3,
            net_arch: vec![128, 128],
            learning_rate: 1e-3,
            batch_size: 64,
            epochs: 8,
            validation: 0.1,
            seed: 0,
            select_episodes: 0,
        }
    }
}

fn bad(field: &'static str, detail: impl Into<String>) -> ImitateError {
    ImitateError::Config {
        field,
        detail: detail.into(),
    }
}

impl ImitateConfig {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`ImitateError::Config`] naming the first bad field and what is expected.
    pub fn validate(&self) -> Result<(), ImitateError> {
        if !(1..=1000).contains(&self.iterations) {
            return Err(bad("iterations", "expected 1 to 1000"));
        }
        if !(1..=100_000).contains(&self.episodes_per_iteration) {
            return Err(bad("episodes_per_iteration", "expected 1 to 100000"));
        }
        if !(0.0..=1.0).contains(&self.beta) {
            return Err(bad("beta", "expected a probability in [0, 1]"));
        }
        if self.history > replan_dqn::MAX_HISTORY {
            return Err(bad(
                "history",
                format!("expected 0 to {}", replan_dqn::MAX_HISTORY),
            ));
        }
        if self.net_arch.is_empty() || self.net_arch.iter().any(|&w| !(1..=MAX_WIDTH).contains(&w))
        {
            return Err(bad(
                "net_arch",
                format!("expected one or more hidden widths of 1 to {MAX_WIDTH}"),
            ));
        }
        // The DQN's caps on layers and parameters (the student is the same network).
        if let Some(p) =
            replan_dqn::net_arch_problem(replan_dqn::pomdp_input_dim(self.history), &self.net_arch)
        {
            return Err(bad("net_arch", p));
        }
        if !(self.learning_rate.is_finite()
            && self.learning_rate > 0.0
            && self.learning_rate <= 1.0)
        {
            return Err(bad("learning_rate", "expected a number in (0, 1]"));
        }
        if !(1..=65_536).contains(&self.batch_size) {
            return Err(bad("batch_size", "expected 1 to 65536"));
        }
        if !(1..=10_000).contains(&self.epochs) {
            return Err(bad("epochs", "expected 1 to 10000"));
        }
        if !(0.0..=0.5).contains(&self.validation) {
            return Err(bad("validation", "expected a share in [0, 0.5]"));
        }
        if self.select_episodes > 100_000 {
            return Err(bad("select_episodes", "expected 0 to 100000"));
        }
        Ok(())
    }

    /// The teacher's share of the decisions of iteration `i`.
    pub fn beta_at(&self, i: u32) -> f64 {
        if i == 0 {
            1.0
        } else {
            self.beta.powi(i as i32)
        }
    }

    /// The student's layer sizes, input first.
    pub fn dims(&self) -> Vec<usize> {
        let mut d = vec![replan_dqn::pomdp_input_dim(self.history)];
        d.extend(&self.net_arch);
        d.push(2);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_fields_are_named() {
        ImitateConfig::default().validate().unwrap();
        let cases: [(&str, ImitateConfig); 6] = [
            (
                "iterations",
                ImitateConfig {
                    iterations: 0,
                    ..Default::default()
                },
            ),
            (
                "beta",
                ImitateConfig {
                    beta: 1.5,
                    ..Default::default()
                },
            ),
            (
                "history",
                ImitateConfig {
                    history: 99,
                    ..Default::default()
                },
            ),
            (
                "net_arch",
                ImitateConfig {
                    net_arch: vec![100_000],
                    ..Default::default()
                },
            ),
            (
                // widths within the cap, but 50 M parameters
                "net_arch",
                ImitateConfig {
                    net_arch: vec![4096; 4],
                    ..Default::default()
                },
            ),
            (
                "learning_rate",
                ImitateConfig {
                    learning_rate: f64::NAN,
                    ..Default::default()
                },
            ),
        ];
        for (field, c) in cases {
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{field}`")), "{e}");
        }
        let c = ImitateConfig {
            beta: 0.5,
            ..Default::default()
        };
        assert_eq!(c.beta_at(0), 1.0);
        assert_eq!(c.beta_at(2), 0.25);
        assert_eq!(c.dims(), vec![248, 128, 128, 2]);
    }

    #[test]
    fn toml_round_trip_and_unknown_fields() {
        let c: ImitateConfig = toml::from_str("iterations = 3\nloss = \"regret\"").unwrap();
        assert_eq!(c.iterations, 3);
        assert_eq!(c.loss, Loss::Regret);
        assert!(toml::from_str::<ImitateConfig>("iteration = 3").is_err());
    }
}
