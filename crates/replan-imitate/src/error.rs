use std::path::PathBuf;

/// What can go wrong in an imitation run (one line each).
#[derive(Debug, thiserror::Error)]
pub enum ImitateError {
    /// A configuration value is out of range.
    #[error("imitate config field `{field}`: {detail}")]
    Config { field: &'static str, detail: String },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A state file of the run folder is not what this version writes.
    #[error("{}: {detail}", path.display())]
    State { path: PathBuf, detail: String },
    /// The environment failed (no feasible scenario for a seed).
    #[error("episode seed {seed}: {detail}")]
    Env { seed: u64, detail: String },
    /// The student's network could not be built or written.
    #[error(transparent)]
    Model(#[from] replan_dqn::DqnError),
}

impl ImitateError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ImitateError::Io {
            path: path.into(),
            source,
        }
    }
    pub(crate) fn state(path: impl Into<PathBuf>, detail: impl Into<String>) -> Self {
        ImitateError::State {
            path: path.into(),
            detail: detail.into(),
        }
    }
}
