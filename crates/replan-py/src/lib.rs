//! replan-py: the Python package `replan` (Gymnasium environments, a vectorised env, and the
//! evaluation of Python policies beside the rule strategies). docs/python.md is the user guide.
//!
//! The Rust half holds everything the package does, so it is tested with plain `cargo test`:
//! [`GymEnv`] (one environment with Gymnasium 1.x semantics and seeds), [`VecCore`] (N
//! environments on a thread pool with next-step autoreset), [`evaluate()`] (the evaluation of
//! `replan eval` over any seeds) and the argument resolution. The `python` feature (turned on by
//! maturin, see pyproject.toml) adds the pyo3 module `replan._core` on top; the Python files
//! under `python/replan` only subclass Gymnasium's base classes and forward to it.

pub mod env;
pub mod error;
pub mod eval;
pub mod progress;
pub mod seeds;
pub mod spec;
pub mod vector;

#[cfg(feature = "python")]
mod python;

pub use crate::env::{GymEnv, GymStep, episode_record};
pub use crate::error::{ArgError, Error, Result};
pub use crate::eval::{Candidate, EvalOutput, evaluate, model_candidate, rule_candidates};
pub use crate::seeds::EpisodeSeeds;
pub use crate::spec::{EnvArgs, ResolvedEnv};
pub use crate::vector::{Event, StepBuffers, VecCore};
