//! Typed errors of the crate. Every message is one line and names the file or field at fault.

use std::path::PathBuf;

/// Errors of model loading, checkpointing and training.
#[derive(Debug, thiserror::Error)]
pub enum DqnError {
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is neither a zip (SB3 model) nor a safetensors file.
    #[error("{}: unknown model format (expected a Stable-Baselines3 zip or a safetensors file)", path.display())]
    UnknownFormat { path: PathBuf },
    /// The file starts like a zip but cannot be read as one.
    #[error("{}: not a valid zip archive: {detail}", path.display())]
    BadZip { path: PathBuf, detail: String },
    /// A required entry of a zip archive is missing.
    #[error("{}: zip archive has no entry `{entry}`", path.display())]
    MissingEntry { path: PathBuf, entry: String },
    /// The torch pickle inside `policy.pth` could not be understood.
    #[error("{}: cannot parse the torch state dict: {detail}", path.display())]
    Pickle { path: PathBuf, detail: String },
    /// The safetensors file is corrupt.
    #[error("{}: invalid safetensors file: {detail}", path.display())]
    Safetensors { path: PathBuf, detail: String },
    /// A tensor the network needs is absent.
    #[error("{}: missing tensor `{name}`", path.display())]
    MissingTensor { path: PathBuf, name: String },
    /// A tensor has an unexpected shape or dtype.
    #[error("{}: tensor `{name}` has shape {found:?}, expected {expected}", path.display())]
    WrongShape {
        path: PathBuf,
        name: String,
        expected: String,
        found: Vec<usize>,
    },
    /// A checkpoint cannot be used for resuming.
    #[error("{}: bad checkpoint: {detail}", path.display())]
    Checkpoint { path: PathBuf, detail: String },
    /// A configuration value is out of range.
    #[error("config field `{field}`: {detail}")]
    Config { field: &'static str, detail: String },
    /// Replaying an in-progress episode on resume did not reproduce the saved observation.
    #[error("resume: env {env} is not deterministic under reset(seed) + the recorded actions")]
    NonDeterministicEnv { env: usize },
    /// An environment returned an observation of the wrong length.
    #[error("env {env}: observation has {found} values, expected {expected}")]
    ObsDim {
        env: usize,
        found: usize,
        expected: usize,
    },
    /// candle failed (shape bug or allocation failure; not user input).
    #[error("candle: {0}")]
    Candle(String),
    /// A gradient step got a batch or networks of inconsistent shapes (a bug, not user input).
    #[error("learner: {0}")]
    Shape(String),
    /// Writing progress.csv failed.
    #[error("{}: csv: {detail}", path.display())]
    Csv { path: PathBuf, detail: String },
}

impl From<candle_core::Error> for DqnError {
    fn from(e: candle_core::Error) -> Self {
        DqnError::Candle(e.to_string())
    }
}

impl DqnError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        DqnError::Io {
            path: path.into(),
            source,
        }
    }
}
