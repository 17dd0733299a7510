//! Exit codes, the same for every subcommand (README "Exit codes"): 0 success, 2 bad usage or
//! bad input (one line naming the flag, file or field; nothing written), 1 a failure while
//! running, 130 / 143 a run stopped by SIGINT / SIGTERM (resumable).

use std::fmt::Display;
use std::process::ExitCode;

/// Marks an error caused by user input (exit code 2).
#[derive(Debug)]
pub struct InputError(pub String);

impl Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// A run stopped by a signal after saving a resumable checkpoint (exit code 128 + signal).
#[derive(Debug)]
pub struct Stopped {
    pub code: u8,
    pub message: String,
}

impl Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Stopped {}

/// Wraps any displayable error as an input error.
pub fn bad_input(e: impl Display) -> anyhow::Error {
    anyhow::Error::new(InputError(e.to_string()))
}

/// A setting as a flag: `continue_with` is `--continue-with`.
pub fn flag(setting: &str) -> String {
    format!("--{}", setting.replace('_', "-"))
}

/// A library error about a setting (exit code 2); spelled with flags when printed.
pub fn setting_error(e: replan_pomdp::SettingError) -> anyhow::Error {
    bad_input(e)
}

/// A job runner's error with its exit code: input errors exit 2, failures 1.
pub fn job_error(e: replan_run::JobError) -> anyhow::Error {
    if e.is_input() {
        bad_input(e)
    } else {
        anyhow::Error::new(e)
    }
}

#[allow(clippy::print_stderr)] // the binary's one error line
pub fn exit_code(r: anyhow::Result<()>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(s) = e.downcast_ref::<Stopped>() {
                eprintln!("replan: {}", s.message);
                return ExitCode::from(s.code);
            }
            if is_broken_pipe(&e) {
                // stdout closed by the reader (`| head`): end quietly, as a tool killed by
                // SIGPIPE would (128 + 13)
                return ExitCode::from(141);
            }
            // The libraries name settings (`⟨strategy⟩`); this is where they become flags.
            let line = replan_pomdp::spell_refs(&one_line(&e), &flag).replace('\n', " ");
            eprintln!("replan: error: {line}");
            if e.chain()
                .any(|c| c.is::<InputError>() || is_input_env_error(c) || is_access_denied(c))
            {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// Environment errors that come from the input (map, scenario, scenario set, seeds): exit 2.
fn is_input_env_error(e: &(dyn std::error::Error + 'static)) -> bool {
    use replan_pomdp::EnvError;
    matches!(
        e.downcast_ref::<EnvError>(),
        Some(
            EnvError::Infeasible { .. }
                | EnvError::NumpySeed { .. }
                | EnvError::NotInSet { .. }
                | EnvError::SetInfeasible { .. }
        )
    )
}

/// The error and its causes as `a: b: c`, leaving out a cause whose text is already in the line
/// (a message that quotes its source, e.g. "(os error 13)", would show it twice).
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Any I/O error of the chain, or the text of one the libraries wrapped in a message.
fn io_kind_in(e: &anyhow::Error, kind: std::io::ErrorKind, os_text: &str) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == kind)
    }) || e.chain().any(|c| c.to_string().contains(os_text))
}

/// Writing stdout failed because its reader went away (EPIPE).
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    io_kind_in(e, std::io::ErrorKind::BrokenPipe, "(os error 32)")
}

/// A file or folder the user named cannot be read or written (EACCES, EPERM): the input is at
/// fault (another path, or its permissions), so exit 2 from every subcommand.
fn is_access_denied(e: &(dyn std::error::Error + 'static)) -> bool {
    e.downcast_ref::<std::io::Error>()
        .is_some_and(|io| io.kind() == std::io::ErrorKind::PermissionDenied)
        || e.to_string().contains("(os error 13)")
        || e.to_string().contains("(os error 1)")
}
