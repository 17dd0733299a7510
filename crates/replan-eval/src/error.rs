//! The crate's error type. Messages name settings as `⟨setting⟩` (`SettingError::refer`), never as
//! a front end's flag or keyword.

use std::path::PathBuf;

/// Errors of replan-eval. Every message names the file at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// `ResultsDir::create` found a non-empty folder and `force` was not given.
    #[error(
        "replan-eval: results folder {} already exists and is not empty (pass {} to write into it)",
        path.display(),
        replan_pomdp::SettingError::refer("force")
    )]
    NotEmpty {
        /// The folder.
        path: PathBuf,
    },
    /// A results path exists but is not a folder.
    #[error("replan-eval: {} exists and is not a folder", path.display())]
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// A file-system operation failed.
    #[error("replan-eval: cannot {action} {}: {source}", path.display())]
    Io {
        /// What was attempted ("create folder", "write", "read", ...).
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A CSV file could not be written or parsed (the message has the line and field).
    #[error("replan-eval: {}: {source}", path.display())]
    Csv {
        /// The CSV file.
        path: PathBuf,
        /// The cause, with its position.
        #[source]
        source: csv::Error,
    },
    /// A CSV file is well-formed CSV but not what was expected.
    #[error("replan-eval: {}: {problem}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// An output file's extension names no format this crate writes.
    #[error("{}: expected {expected}", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// The formats that are written.
        expected: &'static str,
    },
    /// The resolved configuration could not be serialised to TOML.
    #[error("replan-eval: cannot serialise the configuration for {}: {source}", path.display())]
    Toml {
        /// The target file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: toml::ser::Error,
    },
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
