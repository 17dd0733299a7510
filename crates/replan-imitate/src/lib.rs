//! replan-imitate: a cheap learned trigger distilled from an expensive teacher (a lookahead or
//! the hindsight oracle) by DAgger with a beta mixture, the loss either the teacher's action or
//! cost-sensitive from its branch values (docs/imitation.md). The student has the DQN's shape
//! and an optional observation history, and is written as a DQN model, so it runs wherever
//! `--strategy dqn --model` does.
//!
//! Invariant: a run is a function of its config, teacher and environment: the same bytes on
//! any thread count, and after any number of stops and resumes.

#![warn(unreachable_pub)]

mod config;
mod dagger;
mod data;
mod error;
mod rollout;
mod select;
mod student;

pub use crate::config::{ImitateConfig, Loss, MAX_WIDTH};
pub use crate::dagger::{
    CURVES_FILE, DATASET_FILE, Dagger, DaggerProgress, DaggerReport, DaggerStatus, FORMAT,
    IterationRow, Quiet, RunState, STATE_FILE, curves_csv, read_state, streams,
};
pub use crate::data::{Decision, Rows};
pub use crate::error::ImitateError;
pub use crate::rollout::{MIXTURE_STREAM, Played, play};
pub use crate::select::SELECTION_SEED;
pub use crate::student::{Batch, Standardise, Student};
