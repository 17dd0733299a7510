//! `progress.csv` with Stable-Baselines3's keys, and the per-vector-step progress callback data.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

use crate::error::DqnError;

/// Column order of progress.csv (alphabetical, as SB3's logger sorts its keys).
pub(crate) const PROGRESS_KEYS: [&str; 9] = [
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
pub(crate) struct ProgressWriter {
    path: PathBuf,
    w: csv::Writer<File>,
}

impl ProgressWriter {
    /// Creates (truncates) `path` and writes the header (a fresh run).
    pub(crate) fn create(path: &Path) -> Result<Self, DqnError> {
        std::fs::write(path, b"").map_err(|e| DqnError::io(path, e))?;
        Self::open(path)
    }

    /// Opens `path` for appending (a resumed run); writes the header if the file is new or empty.
    pub(crate) fn open(path: &Path) -> Result<Self, DqnError> {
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

    /// Opens `path` for a run resumed at `up_to` transitions: rows written after that
    /// checkpoint (by a session that was killed later) are dropped first, as are a torn last
    /// line and any row that does not advance `time/total_timesteps`, so the file stays
    /// monotonic and the resumed session writes those rows again.
    pub(crate) fn resume(path: &Path, up_to: u64) -> Result<Self, DqnError> {
        if let Ok(text) = std::fs::read_to_string(path) {
            let kept = rows_up_to(&text, up_to);
            if kept.len() != text.len() {
                crate::checkpoint::write_atomic(path, kept.as_bytes())?;
            }
        }
        Self::open(path)
    }

    /// Writes one row and flushes.
    pub(crate) fn write(&mut self, p: &ProgressInfo) -> Result<(), DqnError> {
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

/// The header and the complete rows of `text` with strictly increasing
/// `time/total_timesteps` not above `up_to`.
fn rows_up_to(text: &str, up_to: u64) -> String {
    let col = PROGRESS_KEYS
        .iter()
        .position(|k| *k == "time/total_timesteps")
        .unwrap_or(6);
    let mut out = String::with_capacity(text.len());
    let mut last: Option<u64> = None;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if !line.ends_with('\n') {
            break; // torn by a kill mid-write
        }
        if i == 0 {
            out.push_str(line);
            continue;
        }
        let t = line
            .trim_end()
            .split(',')
            .nth(col)
            .and_then(|v| v.parse::<u64>().ok());
        match t {
            Some(t) if t <= up_to && last.is_none_or(|l| t > l) => {
                last = Some(t);
                out.push_str(line);
            }
            _ => break,
        }
    }
    out
}

fn csv_err(path: &Path, e: csv::Error) -> DqnError {
    DqnError::Csv {
        path: path.to_path_buf(),
        detail: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::rows_up_to;

    #[test]
    fn resume_keeps_only_rows_up_to_the_checkpoint() {
        let head = "a,b,c,d,e,f,time/total_timesteps,h,i\n";
        let row = |t: u64| format!(",,1,,0,9.0,{t},,0\n");
        let text = format!("{head}{}{}{}{}", row(100), row(200), row(300), row(400));
        assert_eq!(
            rows_up_to(&text, 250),
            format!("{head}{}{}", row(100), row(200))
        );
        assert_eq!(rows_up_to(&text, 400), text);
        // a torn last line and a backwards row end the kept part
        let torn = format!("{head}{}{},,1,,0,9.0,30", row(100), row(200));
        assert_eq!(
            rows_up_to(&torn, 1000),
            format!("{head}{}{}", row(100), row(200))
        );
        let back = format!("{head}{}{}{}", row(100), row(200), row(200));
        assert_eq!(
            rows_up_to(&back, 1000),
            format!("{head}{}{}", row(100), row(200))
        );
        assert_eq!(rows_up_to("", 10), "");
    }
}
