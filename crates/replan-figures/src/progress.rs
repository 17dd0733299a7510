//! Reading a DQN run's `progress.csv` (Stable-Baselines3 keys, one row per logging interval,
//! empty cells where a value is not known yet).

use std::path::Path;

use replan_eval::{Error, Result};

/// The x axis of every training curve.
pub const KEY_TIMESTEPS: &str = "time/total_timesteps";

/// One row of `progress.csv`. `None` is an empty (or non-finite) cell or a missing column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProgressRow {
    /// Transitions collected so far (`time/total_timesteps`, required).
    pub total_timesteps: u64,
    /// Finished episodes so far (`time/episodes`).
    pub episodes: Option<f64>,
    /// Mean episode length in POMDP steps (`rollout/ep_len_mean`).
    pub ep_len_mean: Option<f64>,
    /// Mean episode reward (`rollout/ep_rew_mean`): the code's SGT at the goal, 0 otherwise.
    pub ep_rew_mean: Option<f64>,
    /// Epsilon of the exploration schedule (`rollout/exploration_rate`).
    pub exploration_rate: Option<f64>,
    /// Share of recent episodes that reached the goal (`rollout/success_rate`), in [0, 1].
    pub success_rate: Option<f64>,
    /// Transitions per second (`time/fps`).
    pub fps: Option<f64>,
    /// Mean TD loss of the last training call (`train/loss`).
    pub loss: Option<f64>,
    /// Gradient updates so far (`train/n_updates`).
    pub n_updates: Option<f64>,
}

/// The columns read, besides [`KEY_TIMESTEPS`]; at least one must be present.
const VALUE_KEYS: [&str; 8] = [
    "time/episodes",
    "rollout/ep_len_mean",
    "rollout/ep_rew_mean",
    "rollout/exploration_rate",
    "rollout/success_rate",
    "time/fps",
    "train/loss",
    "train/n_updates",
];

fn malformed(path: &Path, problem: String) -> Error {
    Error::Malformed {
        path: path.to_path_buf(),
        problem,
    }
}

/// Reads `path` (columns by header name, in any order; unknown columns are ignored).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::Csv`] for broken CSV, and
/// [`Error::Malformed`] for a missing `time/total_timesteps` column, no known value column,
/// no data rows, or a cell that is not a number (with its line and column).
pub fn read_progress_csv(path: &Path) -> Result<Vec<ProgressRow>> {
    let text = std::fs::read(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    parse_progress_csv(&text, path)
}

/// Parses the bytes of a `progress.csv`; `path` names the file in errors.
///
/// # Errors
/// As [`read_progress_csv`], without the I/O case.
pub fn parse_progress_csv(bytes: &[u8], path: &Path) -> Result<Vec<ProgressRow>> {
    let csv_err = |source| Error::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(bytes);
    let headers = rd.headers().map_err(csv_err)?.clone();
    let col = |key: &str| headers.iter().position(|h| h.trim() == key);
    let t_col = col(KEY_TIMESTEPS).ok_or_else(|| {
        malformed(path, format!("missing column {KEY_TIMESTEPS} (expected a progress.csv with Stable-Baselines3 keys)"))
    })?;
    let cols: Vec<Option<usize>> = VALUE_KEYS.iter().map(|k| col(k)).collect();
    if cols.iter().all(Option::is_none) {
        return Err(malformed(
            path,
            format!(
                "no value column (expected at least one of {})",
                VALUE_KEYS.join(", ")
            ),
        ));
    }
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        let cell = |c: usize, key: &str| -> Result<Option<f64>> {
            let s = rec.get(c).unwrap_or("").trim();
            if s.is_empty() {
                return Ok(None);
            }
            let v: f64 = s.parse().map_err(|_| {
                malformed(
                    path,
                    format!("line {line}, column {key}: expected a number, got {s:?}"),
                )
            })?;
            Ok(v.is_finite().then_some(v))
        };
        let t = cell(t_col, KEY_TIMESTEPS)?
            .filter(|t| *t >= 0.0 && t.fract() == 0.0)
            .ok_or_else(|| {
                malformed(path, format!("line {line}, column {KEY_TIMESTEPS}: expected a whole number of transitions"))
            })?;
        let mut v = [None; 8];
        for (k, c) in cols.iter().enumerate() {
            if let Some(c) = *c {
                v[k] = cell(c, VALUE_KEYS[k])?;
            }
        }
        rows.push(ProgressRow {
            total_timesteps: t as u64,
            episodes: v[0],
            ep_len_mean: v[1],
            ep_rew_mean: v[2],
            exploration_rate: v[3],
            success_rate: v[4],
            fps: v[5],
            loss: v[6],
            n_updates: v[7],
        });
    }
    if rows.is_empty() {
        return Err(malformed(
            path,
            "no data rows (the run has not logged yet)".into(),
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIXTURE: &str = "\
rollout/ep_len_mean,rollout/ep_rew_mean,rollout/exploration_rate,rollout/success_rate,time/episodes,time/fps,time/total_timesteps,train/loss,train/n_updates
,,1,,0,500.5,1000,,0
39.8,0.79,0.62,1,12,582.6,2000,0.031,250
51.1,0.56,0.05,0.85,27,601.8,3000,0.0125,500
";

    #[test]
    fn reads_sb3_rows_with_empty_cells() {
        let rows = parse_progress_csv(FIXTURE.as_bytes(), Path::new("p.csv")).expect("valid");
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0].total_timesteps, 1000);
        assert_eq!(rows[0].success_rate, None);
        assert_eq!(rows[0].loss, None);
        assert_eq!(rows[0].exploration_rate, Some(1.0));
        assert_eq!(rows[2].success_rate, Some(0.85));
        assert_eq!(rows[2].ep_rew_mean, Some(0.56));
        assert_eq!(rows[1].loss, Some(0.031));
        assert_eq!(rows[2].n_updates, Some(500.0));
    }

    #[test]
    fn columns_in_any_order_and_missing_value_columns() {
        let text = "time/total_timesteps,extra,rollout/success_rate\n100,x,0.5\n200,y,\n";
        let rows = parse_progress_csv(text.as_bytes(), Path::new("p.csv")).expect("valid");
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].success_rate, Some(0.5));
        assert_eq!(rows[1].success_rate, None);
        assert_eq!(rows[1].loss, None);
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let p = Path::new("runs/x/progress.csv");
        let err = |t: &str| {
            parse_progress_csv(t.as_bytes(), p)
                .expect_err("malformed")
                .to_string()
        };
        let e = err("a,b\n1,2\n");
        assert!(
            e.contains("runs/x/progress.csv") && e.contains("time/total_timesteps"),
            "{e}"
        );
        let e = err("time/total_timesteps,foo\n1,2\n");
        assert!(e.contains("no value column"), "{e}");
        let e = err("time/total_timesteps,train/loss\n100,abc\n");
        assert!(
            e.contains("line 2") && e.contains("train/loss") && e.contains("\"abc\""),
            "{e}"
        );
        let e = err("time/total_timesteps,train/loss\n1.5,0.1\n");
        assert!(e.contains("whole number"), "{e}");
        let e = err("time/total_timesteps,train/loss\n");
        assert!(e.contains("no data rows"), "{e}");
        let e = err("time/total_timesteps,train/loss\n100,0.1,7\n");
        assert!(e.contains("runs/x/progress.csv"), "{e}");
    }

    #[test]
    fn missing_file_is_an_io_error_naming_it() {
        let e = read_progress_csv(Path::new("/nonexistent/progress.csv")).expect_err("missing");
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("/nonexistent/progress.csv"), "{e}");
    }
}
