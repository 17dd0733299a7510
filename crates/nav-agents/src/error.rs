//! Errors of the scenario format: one line each, naming the file, the field and the problem.

use std::path::PathBuf;

/// What went wrong with a scenario. Every message is a single line that names the file (or
/// `<string>` for in-memory text) and the field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML or does not match the format (unknown field, wrong type, ...).
    #[error("scenario file {}, line {line}, column {column}{}: {message}", path.display(), snippet_suffix(.snippet))]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the offending text (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// The offending source line, trimmed (it names the key).
        snippet: String,
        /// The parser's message, e.g. "unknown field `cout`, expected one of ...".
        message: String,
    },
    /// The file parsed but a value is out of range or inconsistent.
    #[error("scenario file {}: field `{field}`: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted field path, e.g. `obstacles.vx`.
        field: String,
        /// What is wrong and what was expected.
        problem: String,
    },
}

fn snippet_suffix(snippet: &str) -> String {
    if snippet.is_empty() {
        String::new()
    } else {
        format!(" (`{snippet}`)")
    }
}

impl ScenarioError {
    /// Wraps a toml error as a one-line [`ScenarioError::Parse`] (toml's own `Display` spans
    /// several lines with a caret diagram).
    pub(crate) fn from_toml(path: PathBuf, text: &str, err: &toml::de::Error) -> Self {
        let (mut line, mut column, mut snippet) = (0, 0, String::new());
        if let Some(span) = err.span() {
            let start = span.start.min(text.len());
            let before = &text[..start];
            line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |k| k + 1);
            column = before[line_start..].chars().count() + 1;
            let line_text = text[line_start..].split('\n').next().unwrap_or("");
            snippet = line_text.trim().chars().take(80).collect();
        }
        // toml messages can end in a newline or span lines; keep the error on one line.
        let message = err
            .message()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        if message.starts_with("missing field") {
            // The span is the enclosing table; its first line would only mislead.
            snippet.clear();
        }
        ScenarioError::Parse {
            path,
            line,
            column,
            snippet,
            message,
        }
    }

    /// Rewrites the file an [`ScenarioError::Invalid`] or [`ScenarioError::Parse`] names.
    pub(crate) fn with_path(mut self, new: PathBuf) -> Self {
        match &mut self {
            ScenarioError::Io { path, .. }
            | ScenarioError::Parse { path, .. }
            | ScenarioError::Invalid { path, .. } => *path = new,
        }
        self
    }
}
