//! replan-dqn: the When2Replan DQN with the original's prioritized replay (Q-value difference
//! priority, quirks included and switchable), a deterministic resumable trainer, checkpoints,
//! and a `ReplanPolicy` that loads our safetensors or Stable-Baselines3 zips.
//!
//! Decisions use the plain-Rust [`QMlp`]; gradient steps run on a host SIMD kernel that repeats
//! candle's float operations bit for bit, or on candle itself ([`LearnerKind`]).

#![warn(unreachable_pub)]

mod adam;
mod checkpoint;
mod config;
mod error;
mod gemm;
mod history;
mod init;
mod learner;
mod learner_candle;
mod loss;
mod mlp_grad;
mod mlp_infer;
mod params;
mod pickle;
mod policy;
mod progress;
mod qnet;
mod replay;
mod sb3;
mod schedule;
mod trainer;

pub use crate::adam::Adam;
pub use crate::checkpoint::InputWidth;
pub use crate::checkpoint::{
    CheckpointMeta, Counters, EnvResume, EpisodeStat, META_FILE, MODEL_FILE, OPTIMIZER_FILE,
    REPLAY_FILE, ResumeState, RunMeta, STATE_DIR_PREFIX, read_meta, remove_stale_states,
    write_model,
};
pub use crate::config::{
    DqnConfig, IsWeights, LearnerKind, MAX_BUFFER, MAX_ENVS, MAX_LAYERS, MAX_N_STEP, MAX_PARAMS,
    MAX_WIDTH, ReplayKind, net_arch_problem,
};
pub use crate::error::DqnError;
pub use crate::history::{HistoryEnv, MAX_HISTORY, ObsHistory, history_of_input, pomdp_input_dim};
pub use crate::init::pytorch_default_init;
pub use crate::learner::{Learner, LossConfig, PriorityError, StepResult};
pub use crate::mlp_infer::{Dense, QMlp};
pub use crate::pickle::write_state_dict;
pub use crate::policy::{DqnPolicy, ModelFormat, load_qmlp, load_qmlp_width};
pub use crate::progress::ProgressInfo;
pub use crate::replay::codec::{decode as decode_replay, encode as encode_replay};
pub use crate::replay::{
    Batch, NStepTransition, NStepWindow, PendingStep, PerConfig, PerReplay, Replay, VecTransition,
};
pub use crate::trainer::{RunControl, RunStatus, Trainer, build_pool, episode_seed};
