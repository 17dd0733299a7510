//! The crate's typed error. Every message is one line naming the setting (`⟨model⟩`,
//! `⟨out⟩`, spelled as flags by the CLI) and the file, and saying what is expected.

use std::path::PathBuf;

use replan_dqn::DqnError;

/// Errors of [`crate::export`] and [`crate::policy_model`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OnnxError {
    /// The model path does not exist.
    #[error(
        "⟨model⟩ {}: no such file or folder (expected our model.safetensors, a checkpoint folder holding one, or a Stable-Baselines3 zip)",
        path.display()
    )]
    MissingModel { path: PathBuf },
    /// The model does not load as a DQN replanning policy (unreadable, corrupt, wrong shape).
    #[error("⟨model⟩ {0}")]
    Model(#[from] DqnError),
    /// The network is not a replanning Q-network (`62 (k + 1)` inputs, 2 outputs).
    #[error("⟨model⟩ {detail}")]
    NotAPolicy { detail: String },
    /// `--out` names a folder.
    #[error("⟨out⟩ {}: is a folder (expected the path of the .onnx file to write)", path.display())]
    OutIsDir { path: PathBuf },
    /// `--out` is the model file itself.
    #[error("⟨out⟩ {}: is the model file (expected another path for the .onnx file)", path.display())]
    OutIsModel { path: PathBuf },
    /// `--out` exists and may not be replaced.
    #[error("⟨out⟩ {}: exists (pass ⟨force⟩ to overwrite)", path.display())]
    OutExists { path: PathBuf },
    /// `--out`'s folder is missing or the file cannot be written there.
    #[error("⟨out⟩ {}: cannot write the .onnx file: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Bytes that are not an ONNX model of this schema.
    #[error("not an ONNX model: {0}")]
    Decode(#[from] prost::DecodeError),
}
