//! `progress.csv` with Stable-Baselines3's keys, and the per-vector-step progress callback data.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

use crate::error::DqnError;

/// Column order of progress.csv (alphabetical, as SB3's logger sorts its keys).
pub const PROGRESS_KEYS: [&str; 9] = [
    "rollout/ep_len_mean",
    "rollout/ep_rew_mean",
    "rollout/exploration_rate",
    "rollout/success_rate",
    "time/episodes",
    "time/fps",
    "time/total_timesteps",
    "train/loss",
    "train/n_updates",
];

/// What the trainer reports after every vector step (also one progress.csv row).
/// Means are over the last `stats_window` finished episodes; `None` before the first episode
/// (or, for the loss, before the first training).
#[derive(Debug, Clone, PartialEq)]
pub struct ProgressInfo {
    pub total_timesteps: u64,
    /// The run's target number of transitions.
    pub target_timesteps: u64,
    pub episodes: u64,
    /// Transitions per wall-clock second in this session (not deterministic).
    pub fps: f64,
    pub ep_rew_mean: Option<f64>,
    pub ep_len_mean: Option<f64>,
    pub success_rate: Option<f64>,
    pub exploration_rate: f64,
    /// Mean loss of the last training call.
    pub loss: Option<f64>,
    pub n_updates: u64,
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// Appends rows to progress.csv.
pub struct ProgressWriter {
    path: PathBuf,
    w: csv::Writer<File>,
}

impl ProgressWriter {
    /// Creates (truncates) `path` and writes the header (a fresh run).
    pub fn create(path: &Path) -> Result<Self, DqnError> {
        std::fs::write(path, b"").map_err(|e| DqnError::io(path, e))?;
        Self::open(path)
    }

    /// Opens `path` for appending (a resumed run); writes the header if the file is new or empty.
    pub fn open(path: &Path) -> Result<Self, DqnError> {
        let fresh = std::fs::metadata(path)
            .map(|m| m.len() == 0)
            .unwrap_or(true);
        let f = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| DqnError::io(path, e))?;
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(f);
        if fresh {
            w.write_record(PROGRESS_KEYS)
                .map_err(|e| csv_err(path, e))?;
        }
        Ok(ProgressWriter {
            path: path.to_path_buf(),
            w,
        })
    }

    /// Writes one row and flushes.
    pub fn write(&mut self, p: &ProgressInfo) -> Result<(), DqnError> {
        let row = [
            opt(p.ep_len_mean),
            opt(p.ep_rew_mean),
            p.exploration_rate.to_string(),
            opt(p.success_rate),
            p.episodes.to_string(),
            format!("{:.1}", p.fps),
            p.total_timesteps.to_string(),
            opt(p.loss),
            p.n_updates.to_string(),
        ];
        self.w
            .write_record(&row)
            .map_err(|e| csv_err(&self.path, e))?;
        self.w.flush().map_err(|e| DqnError::io(&self.path, e))
    }
}

fn csv_err(path: &Path, e: csv::Error) -> DqnError {
    DqnError::Csv {
        path: path.to_path_buf(),
        detail: e.to_string(),
    }
}
