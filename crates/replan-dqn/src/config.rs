//! `DqnConfig`: every training hyper-parameter, defaults = the paper's settings
//! (docs/original-behaviour.md §10.1).

use serde::{Deserialize, Serialize};

use crate::error::DqnError;
use crate::history::MAX_HISTORY;

/// Which replay buffer the trainer uses (CLI names `per-q`, `per-td`, `uniform`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayKind {
    /// Prioritized replay, priority = |Q(s,0) - Q(s,1)| (the paper's "q_error"; default).
    PerQ,
    /// Prioritized replay, priority = |Q(s,a) - target| ("td_error", the "w/ PER-TDerror" ablation).
    PerTd,
    /// SB3's uniform `ReplayBuffer` with timeout handling (the "w/o PER" ablation).
    Uniform,
}

impl ReplayKind {
    /// The CLI name.
    pub fn cli_name(self) -> &'static str {
        match self {
            ReplayKind::PerQ => "per-q",
            ReplayKind::PerTd => "per-td",
            ReplayKind::Uniform => "uniform",
        }
    }

    /// Parses a CLI name (`per-q`, `per-td`, `uniform`).
    pub fn from_cli_name(s: &str) -> Option<Self> {
        match s {
            "per-q" => Some(ReplayKind::PerQ),
            "per-td" => Some(ReplayKind::PerTd),
            "uniform" => Some(ReplayKind::Uniform),
            _ => None,
        }
    }

    /// Whether the buffer is prioritized.
    pub fn is_prioritized(self) -> bool {
        !matches!(self, ReplayKind::Uniform)
    }
}

/// How PER importance-sampling weights enter the loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IsWeights {
    /// The original (QUIRK, docs/original-behaviour.md §10.2): loss = mean(w) * batch-mean MSE;
    /// weights only scale the loss.
    Scalar,
    /// Textbook PER: loss = mean(w_i * (q_i - y_i)^2).
    PerSample,
}

/// Which kernel runs the gradient steps (`learner = "host"` or `"candle"`). Both perform the
/// same float operations in the same order and give the same bits (docs/fidelity.md,
/// "Reproduced without an option"); `host` is about twice as fast.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LearnerKind {
    /// Our SIMD f32 kernel (`mlp_grad.rs`), no allocation per step (default).
    #[default]
    Host,
    /// candle's autograd (`learner_candle.rs`), the reference.
    Candle,
}

impl LearnerKind {
    /// Whether this is the default (then the field is left out of serialised configs, which
    /// keeps config files and training-cache keys of earlier runs unchanged).
    pub fn is_default(&self) -> bool {
        *self == LearnerKind::default()
    }
}

/// DQN training configuration. Defaults reproduce `config/train/default.yaml` of the original
/// (docs/original-behaviour.md §10.1); the units are env transitions (POMDP steps summed over all
/// envs) unless noted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Run seed: weight init, exploration, replay sampling and episode seeds derive from it (default 0).
    pub seed: u64,
    /// Parallel environments (default 20).
    pub n_envs: usize,
    /// Total env transitions to collect (default 100 000 = 5000 vector steps at 20 envs).
    pub total_timesteps: u64,
    /// Uniform random actions while fewer transitions than this have been collected; training
    /// starts once num_timesteps > learning_starts (default 4000).
    pub learning_starts: u64,
    /// Vector steps per roll-out; training happens after each roll-out (default 2).
    pub train_freq: u64,
    /// Gradient steps per training call; -1 = as many as transitions collected in the roll-out
    /// (train_freq * n_envs = 40 at the defaults) (default -1).
    pub gradient_steps: i64,
    /// Hard target copy interval in transitions; divided by n_envs into vector steps like SB3
    /// (3000 / 20 = 150 vector steps) (default 3000).
    pub target_update_interval: u64,
    /// Fraction of total_timesteps over which epsilon decays linearly (default 0.1).
    pub exploration_fraction: f64,
    /// Initial epsilon (default 1.0).
    pub exploration_initial_eps: f64,
    /// Final epsilon (default 0.05).
    pub exploration_final_eps: f64,
    /// Adam learning rate, constant (default 1e-4).
    pub learning_rate: f64,
    /// Adam beta1 (default 0.9).
    pub adam_beta1: f64,
    /// Adam beta2 (default 0.999).
    pub adam_beta2: f64,
    /// Adam epsilon (default 1e-8).
    pub adam_eps: f64,
    /// Global gradient-norm clip (default 10).
    pub max_grad_norm: f64,
    /// Discount (default 0.99).
    pub gamma: f64,
    /// Mini-batch size (default 128).
    pub batch_size: usize,
    /// Replay capacity in transitions; slots = buffer_size / n_envs (default 100 000; the
    /// shipped models used 800 000).
    pub buffer_size: usize,
    /// Hidden layer widths (default [128, 128]).
    pub net_arch: Vec<usize>,
    /// Replay kind (default per-q).
    pub replay: ReplayKind,
    /// PER priority exponent alpha (default 0.6).
    pub per_alpha: f64,
    /// PER initial beta (default 0.4).
    pub per_beta0: f64,
    /// PER beta increment per sample call, capped at 1 (default 1e-5).
    pub per_beta_increment: f64,
    /// PER epsilon: initial node value and priority offset (default 1e-6).
    pub per_eps: f64,
    /// Reproduce the original's off-by-one leaf payload (leaf k -> slot k+1) (default true, QUIRK).
    pub per_off_by_one: bool,
    /// How IS weights enter the loss (default scalar, QUIRK).
    pub is_weights: IsWeights,
    /// Write a progress.csv row every this many transitions (default 1000).
    pub log_interval: u64,
    /// Episodes averaged in rollout/ep_rew_mean etc. (SB3's stats_window_size, default 100).
    pub stats_window: usize,
    /// Env-pool threads when the trainer builds its own pool; 0 = available parallelism (default 0).
    pub threads: usize,
    /// Gradient-step kernel (default host; same results as candle bit for bit).
    #[serde(skip_serializing_if = "LearnerKind::is_default")]
    pub learner: LearnerKind,
    /// Double DQN (van Hasselt et al. 2016): the TD target evaluates the target network at the
    /// online network's greedy action, y = r + gamma^n (1 - done) Q_target(s', argmax_a
    /// Q_online(s', a)), instead of max_a Q_target(s', a) (default false, the paper's DQN).
    /// An extension, not a fidelity option; costs one more forward pass per gradient step.
    #[serde(skip_serializing_if = "is_false")]
    pub double_q: bool,
    /// n-step returns: each stored transition carries R = sum_{i<n} gamma^i r_{t+i} and
    /// bootstraps from s_{t+n} with gamma^n; a window that meets its episode's end stops there
    /// (terminated: no bootstrap; truncated: bootstraps from the last observation with gamma^k,
    /// k the steps taken, as the 1-step target treats `truncated`) (default 1, the paper's).
    #[serde(skip_serializing_if = "is_one")]
    pub n_step: usize,
    /// Observation history: the network reads [o_t, o_{t-1}, .., o_{t-k}] (`HistoryEnv`), so
    /// the model's input width is obs_dim (k + 1) and `DqnPolicy` reads it as a history model
    /// (default 0, the paper's network; at most `MAX_HISTORY`).
    #[serde(skip_serializing_if = "is_zero")]
    pub history: usize,
}

// serde's skip_serializing_if takes a reference
fn is_false(b: &bool) -> bool {
    !*b
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl Default for DqnConfig {
    fn default() -> Self {
        DqnConfig {
            seed: 0,
            n_envs: 20,
            total_timesteps: 100_000,
            learning_starts: 4000,
            train_freq: 2,
            gradient_steps: -1,
            target_update_interval: 3000,
            exploration_fraction: 0.1,
            exploration_initial_eps: 1.0,
            exploration_final_eps: 0.05,
            learning_rate: 1e-4,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            adam_eps: 1e-8,
            max_grad_norm: 10.0,
            gamma: 0.99,
            batch_size: 128,
            buffer_size: 100_000,
            net_arch: vec![128, 128],
            replay: ReplayKind::PerQ,
            per_alpha: 0.6,
            per_beta0: 0.4,
            per_beta_increment: 1e-5,
            per_eps: 1e-6,
            per_off_by_one: true,
            is_weights: IsWeights::Scalar,
            log_interval: 1000,
            stats_window: 100,
            threads: 0,
            learner: LearnerKind::Host,
            double_q: false,
            n_step: 1,
            history: 0,
        }
    }
}

/// Largest accepted `n_envs`: each environment holds its own costmaps and planners.
pub const MAX_ENVS: usize = 1024;
/// Largest accepted `n_step` (the pending windows of a resumable checkpoint hold n_step - 1
/// vector steps).
pub const MAX_N_STEP: usize = 100;
/// Largest accepted `buffer_size` (about 5 GB of observations at 62 values per transition).
pub const MAX_BUFFER: usize = 10_000_000;

/// The widest hidden layer accepted (a sanity bound: a typo of 100000 would need gigabytes).
pub const MAX_WIDTH: usize = 4096;
/// Most hidden layers accepted.
pub const MAX_LAYERS: usize = 16;
/// Most network parameters (weights and biases) accepted: 20 M floats are 80 MB, and training
/// keeps five copies (online, target, gradient, two Adam moments). [4096, 4096] at history 3
/// (17.8 M) fits. docs/limits.md.
pub const MAX_PARAMS: u64 = 20_000_000;

/// What is wrong with hidden widths `net_arch` of a network reading `input_dim` values and
/// giving 2 Q-values (`None`: fine): a width of 0 or above [`MAX_WIDTH`], more than
/// [`MAX_LAYERS`] layers, more than [`MAX_PARAMS`] parameters. Checked before anything is
/// allocated or written (`replan train`, `replan imitate`).
pub fn net_arch_problem(input_dim: usize, net_arch: &[usize]) -> Option<String> {
    if net_arch.len() > MAX_LAYERS {
        return Some(format!(
            "{} hidden layers: expected at most {MAX_LAYERS}",
            net_arch.len()
        ));
    }
    if let Some(w) = net_arch.iter().find(|&&w| !(1..=MAX_WIDTH).contains(&w)) {
        return Some(format!("width {w}: expected widths of 1 to {MAX_WIDTH}"));
    }
    let mut dims = vec![input_dim as u64];
    dims.extend(net_arch.iter().map(|&w| w as u64));
    dims.push(2);
    let params: u64 = dims.windows(2).map(|d| d[0] * d[1] + d[1]).sum();
    (params > MAX_PARAMS)
        .then(|| format!("{net_arch:?} has {params} parameters: expected at most {MAX_PARAMS}"))
}

impl DqnConfig {
    /// Replay slots (one slot holds one vector step, i.e. n_envs transitions).
    pub fn replay_slots(&self) -> usize {
        (self.buffer_size / self.n_envs.max(1)).max(1)
    }

    /// Checks ranges; returns the first offending field.
    pub fn validate(&self) -> Result<(), DqnError> {
        let bad = |field: &'static str, detail: &str| {
            Err(DqnError::Config {
                field,
                detail: detail.to_string(),
            })
        };
        if self.n_envs == 0 || self.n_envs > MAX_ENVS {
            return bad("n_envs", &format!("must be between 1 and {MAX_ENVS}"));
        }
        if self.total_timesteps == 0 {
            return bad("total_timesteps", "must be >= 1");
        }
        if self.train_freq == 0 {
            return bad("train_freq", "must be >= 1");
        }
        if self.gradient_steps < -1 {
            return bad("gradient_steps", "must be -1 or >= 0");
        }
        if self.batch_size == 0 {
            return bad("batch_size", "must be >= 1");
        }
        if self.buffer_size < self.n_envs {
            return bad("buffer_size", "must be >= n_envs");
        }
        if self.buffer_size > MAX_BUFFER {
            return bad("buffer_size", &format!("must be <= {MAX_BUFFER}"));
        }
        // Every float field: finite and in its range (a value's own range, or a sanity bound).
        let floats: [(&'static str, f64, bool, f64, f64, bool, &str); 13] = [
            // (field, value, lower bound inclusive, lo, hi, upper inclusive, expected)
            (
                "exploration_fraction",
                self.exploration_fraction,
                true,
                0.0,
                1.0,
                true,
                "must be in [0, 1]",
            ),
            (
                "exploration_initial_eps",
                self.exploration_initial_eps,
                true,
                0.0,
                1.0,
                true,
                "must be in [0, 1]",
            ),
            (
                "exploration_final_eps",
                self.exploration_final_eps,
                true,
                0.0,
                1.0,
                true,
                "must be in [0, 1]",
            ),
            (
                "learning_rate",
                self.learning_rate,
                false,
                0.0,
                1.0,
                true,
                "must be in (0, 1]",
            ),
            (
                "adam_beta1",
                self.adam_beta1,
                true,
                0.0,
                1.0,
                false,
                "must be in [0, 1)",
            ),
            (
                "adam_beta2",
                self.adam_beta2,
                true,
                0.0,
                1.0,
                false,
                "must be in [0, 1)",
            ),
            (
                "adam_eps",
                self.adam_eps,
                false,
                0.0,
                1.0,
                true,
                "must be in (0, 1]",
            ),
            (
                "max_grad_norm",
                self.max_grad_norm,
                false,
                0.0,
                1e6,
                true,
                "must be in (0, 1e6]",
            ),
            (
                "gamma",
                self.gamma,
                false,
                0.0,
                1.0,
                true,
                "must be in (0, 1]",
            ),
            (
                "per_alpha",
                self.per_alpha,
                true,
                0.0,
                10.0,
                true,
                "must be in [0, 10]",
            ),
            (
                "per_beta0",
                self.per_beta0,
                true,
                0.0,
                1.0,
                true,
                "must be in [0, 1]",
            ),
            (
                "per_beta_increment",
                self.per_beta_increment,
                true,
                0.0,
                1.0,
                true,
                "must be in [0, 1]",
            ),
            (
                "per_eps",
                self.per_eps,
                false,
                0.0,
                1.0,
                true,
                "must be in (0, 1]",
            ),
        ];
        for (field, v, lo_in, lo, hi, hi_in, expected) in floats {
            let above = if lo_in { v >= lo } else { v > lo };
            let below = if hi_in { v <= hi } else { v < hi };
            if !(v.is_finite() && above && below) {
                return bad(field, &format!("{v:?}: {expected}"));
            }
        }
        if self.n_step == 0 || self.n_step > MAX_N_STEP {
            return bad("n_step", &format!("must be between 1 and {MAX_N_STEP}"));
        }
        if self.history > MAX_HISTORY {
            return bad("history", &format!("must be <= {MAX_HISTORY}"));
        }
        if let Some(p) = net_arch_problem(crate::pomdp_input_dim(self.history), &self.net_arch) {
            return bad("net_arch", &p);
        }
        if self.log_interval == 0 {
            return bad("log_interval", "must be >= 1");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(c: &DqnConfig) -> Option<&'static str> {
        match c.validate() {
            Err(DqnError::Config { field, .. }) => Some(field),
            _ => None,
        }
    }

    #[test]
    fn float_fields_are_range_checked() {
        assert_eq!(field_of(&DqnConfig::default()), None);
        let with = |f: fn(&mut DqnConfig)| {
            let mut c = DqnConfig::default();
            f(&mut c);
            field_of(&c)
        };
        assert_eq!(with(|c| c.gamma = 1e308), Some("gamma"));
        assert_eq!(with(|c| c.gamma = 0.0), Some("gamma"));
        assert_eq!(with(|c| c.gamma = f64::NAN), Some("gamma"));
        assert_eq!(with(|c| c.gamma = 1.0), None);
        assert_eq!(with(|c| c.learning_rate = 2.0), Some("learning_rate"));
        assert_eq!(
            with(|c| c.learning_rate = f64::INFINITY),
            Some("learning_rate")
        );
        assert_eq!(with(|c| c.adam_beta1 = 1.0), Some("adam_beta1"));
        assert_eq!(with(|c| c.adam_beta2 = -0.1), Some("adam_beta2"));
        assert_eq!(with(|c| c.adam_eps = 0.0), Some("adam_eps"));
        assert_eq!(
            with(|c| c.max_grad_norm = f64::INFINITY),
            Some("max_grad_norm")
        );
        assert_eq!(
            with(|c| c.exploration_initial_eps = 1.5),
            Some("exploration_initial_eps")
        );
        assert_eq!(
            with(|c| c.exploration_final_eps = -1.0),
            Some("exploration_final_eps")
        );
        assert_eq!(with(|c| c.per_alpha = 1e300), Some("per_alpha"));
        assert_eq!(with(|c| c.per_beta0 = 2.0), Some("per_beta0"));
        assert_eq!(
            with(|c| c.per_beta_increment = f64::NAN),
            Some("per_beta_increment")
        );
        let c = DqnConfig {
            gamma: 1e308,
            ..DqnConfig::default()
        };
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "config field `gamma`: 1e308: must be in (0, 1]"
        );
    }

    #[test]
    fn network_size_is_capped_before_anything_is_allocated() {
        let with_arch = |a: Vec<usize>| DqnConfig {
            net_arch: a,
            ..DqnConfig::default()
        };
        assert_eq!(
            field_of(&with_arch(vec![100_000, 100_000])),
            Some("net_arch")
        );
        assert_eq!(field_of(&with_arch(vec![0])), Some("net_arch"));
        assert_eq!(
            field_of(&with_arch(vec![64; MAX_LAYERS + 1])),
            Some("net_arch")
        );
        assert_eq!(field_of(&with_arch(vec![4096, 4096])), None);
        assert_eq!(
            field_of(&with_arch(vec![4096, 4096, 4096])),
            Some("net_arch")
        );
        assert_eq!(field_of(&with_arch(Vec::new())), None);
        let e = with_arch(vec![4096; 3]).validate().unwrap_err().to_string();
        assert!(e.contains("parameters: expected at most 20000000"), "{e}");
        // 62 inputs, two hidden layers of 128, 2 outputs
        assert_eq!(net_arch_problem(62, &[128, 128]), None);
        assert!(
            net_arch_problem(62, &[100_000])
                .unwrap()
                .contains("width 100000")
        );
    }
}
