//! replan-dqn: the When2Replan DQN on candle, with the original's prioritized replay (Q-value
//! difference priority, quirks included and switchable), a deterministic resumable trainer,
//! checkpoints, and a `ReplanPolicy` that loads our safetensors or Stable-Baselines3 zips.
//!
//! Decisions and gradient steps run on the plain-Rust [`QMlp`] (the step in `mlp_grad` with the
//! `gemm` kernel); candle remains as the reference learner (`learner_candle`) and the tensor
//! format of the checkpoints.

pub mod adam;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod gemm;
pub mod init;
pub mod learner;
pub mod learner_candle;
pub mod mlp_grad;
pub mod mlp_infer;
pub mod params;
pub mod pickle;
pub mod policy;
pub mod progress;
pub mod qnet;
pub mod replay;
pub mod sb3;
pub mod schedule;
pub mod trainer;

pub use crate::config::{DqnConfig, IsWeights, ReplayKind};
pub use crate::error::DqnError;
pub use crate::mlp_infer::{Dense, QMlp};
pub use crate::policy::{DqnPolicy, load_qmlp};
pub use crate::trainer::{RunControl, RunStatus, Trainer, build_pool, episode_seed};
