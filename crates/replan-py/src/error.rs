//! Errors of the bindings. The Python module maps [`Error::Arg`] to `ValueError` and the rest
//! to `RuntimeError`; every message is one line.

/// A bad argument: `{arg}: {message}` (the argument's Python keyword, then what was expected).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{arg}: {message}")]
pub struct ArgError {
    /// The keyword argument at fault (`map`, `global_planner`, `seed` ...).
    pub arg: &'static str,
    /// What is wrong and what was expected, on one line.
    pub message: String,
}

impl ArgError {
    pub fn new(arg: &'static str, message: impl std::fmt::Display) -> Self {
        Self {
            arg,
            message: message.to_string().replace('\n', " "),
        }
    }
}

/// The keyword of a library setting (`global` is `global_planner` here).
pub fn keyword(setting: &str) -> &str {
    match setting {
        "global" => "global_planner",
        "local" => "local_planner",
        s => s,
    }
}

impl From<replan_pomdp::SettingError> for ArgError {
    /// The setting as its keyword, other settings it mentions spelled as keywords too.
    fn from(e: replan_pomdp::SettingError) -> Self {
        let arg = keyword(e.setting);
        let spell = |s: &str| keyword(s).to_owned();
        let problem = replan_pomdp::spell_refs(&e.problem, &spell);
        match &e.value {
            Some(v) => ArgError::new(arg, format!("{v}: {problem}")),
            None => ArgError::new(arg, problem),
        }
    }
}

/// Every error the bindings return.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad argument (Python `ValueError`).
    #[error(transparent)]
    Arg(#[from] ArgError),
    /// The environment failed while running, e.g. no feasible scenario for a seed.
    #[error(transparent)]
    Env(#[from] replan_pomdp::EnvError),
    /// Writing or reading a results folder failed.
    #[error(transparent)]
    Eval(#[from] replan_eval::Error),
    /// A call out of order, e.g. `step()` without a running episode (Python `RuntimeError`).
    #[error("{0}")]
    Usage(&'static str),
    /// Drawing a figure failed.
    #[error(transparent)]
    Figure(#[from] replan_figures::FigureError),
}

/// `Result` with the bindings' [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
