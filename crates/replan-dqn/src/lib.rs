//! replan-dqn: the When2Replan DQN on candle, with the original's prioritized replay (Q-value
//! difference priority, quirks included and switchable), a deterministic resumable trainer,
//! checkpoints, and a `ReplanPolicy` that loads our safetensors or Stable-Baselines3 zips.
//!
//! Decisions use the plain-Rust [`QMlp`]; candle is used only for gradient steps.

pub mod adam;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod init;
pub mod learner;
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
