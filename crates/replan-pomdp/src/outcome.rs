//! How an episode ended, decided in one place from its flags.

use serde::{Deserialize, Serialize};

/// How an episode ended. Serialised lowercase: `success`, `collision`, `timeout`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EpisodeEnd {
    /// The goal flag was set (even if a collision was flagged on the same step,
    /// docs/original-behaviour.md §11.3).
    Success,
    /// A collision without the goal flag.
    Collision,
    /// Neither flag: the step limit (or any other stop) ended the episode.
    Timeout,
}

impl EpisodeEnd {
    /// The outcome from the episode's flags, with the precedence of
    /// docs/original-behaviour.md §11.3: the goal flag
    /// wins even over a collision on the same step, then collision, else time-out.
    pub fn from_flags(reached_goal: bool, collided: bool) -> EpisodeEnd {
        if reached_goal {
            EpisodeEnd::Success
        } else if collided {
            EpisodeEnd::Collision
        } else {
            EpisodeEnd::Timeout
        }
    }

    /// The lowercase name used in CSV and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            EpisodeEnd::Success => "success",
            EpisodeEnd::Collision => "collision",
            EpisodeEnd::Timeout => "timeout",
        }
    }
}
