//! An evaluation job: maps x strategies over a seed range into one results folder (`replan
//! eval`), and the cell loop it shares with a sweep's evaluation jobs.
//!
//! Everything is resolved and validated before the results folder is created, so a bad input
//! writes nothing.

use std::path::{Path, PathBuf};
use std::time::Instant;

use nav_world::numpy::LEGACY_SEED_LIMIT;
use replan_pomdp::{EnvConfig, EnvSpec, ResolvedEnv, RngSource};
use replan_strategies::OracleSpec;
use serde::Serialize;

use crate::experiment::PolicySpec;
use crate::job::{BoxedFactory, JobError, Reporter, policy_factory};
use crate::settings::Settings;
use replan_eval::ResultsDir;
use replan_eval::Table;
use replan_eval::oracle::{actor_factory, run_oracle_cell};
use replan_eval::replan_metrics::{REPLANNING_FILE, ReplanningMetrics, run_cell_with_metrics};
use replan_eval::{Cell, run_cell};
use replan_eval::{EpisodeRecord, TimingRecord};
use replan_eval::{Summary, SummaryConfig};

/// Most episodes of one cell (days of simulation on one core).
pub const MAX_EPISODES: u64 = crate::experiment::MAX_CELL_EPISODES;

/// One strategy row: its label in the tables and its policy.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct StrategyRow {
    /// Label in the tables.
    pub label: String,
    /// The policy; for an oracle row, the oracle's continuation.
    pub policy: PolicySpec,
    /// The hindsight oracle continued by `policy` (docs/metrics.md, "The oracle").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oracle: Option<OracleSpec>,
}

/// What `replan eval` runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalJob {
    /// First episode seed.
    pub seed: u64,
    /// Episodes per cell (seeds `seed .. seed + episodes`). With a scenario set (one
    /// environment whose [`EnvSpec::scenario_set`] is given) the set's seeds are run instead,
    /// and `seed` and `episodes` must be its first seed and its size.
    pub episodes: u64,
    /// One environment per map, in table order.
    pub envs: Vec<EnvSpec>,
    /// The strategies, in row order.
    pub strategies: Vec<StrategyRow>,
    /// Also measure the replanning itself into `replanning.csv` (docs/metrics.md); the paper's
    /// table is unchanged.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub replan_metrics: bool,
}

/// Where an evaluation writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutDir {
    /// The results folder.
    pub path: PathBuf,
    /// Write into an existing non-empty folder.
    pub force: bool,
}

/// A finished evaluation.
#[derive(Debug, Clone)]
pub struct EvalReport {
    /// The results folder.
    pub out: PathBuf,
    /// One summary per cell, in table order.
    pub summaries: Vec<Summary>,
    /// Episodes run.
    pub episodes: u64,
    /// Control steps over all episodes.
    pub control_steps: u64,
    /// Wall time of the episodes, seconds.
    pub wall_s: f64,
    /// The replanning metrics per episode (empty unless the job asked for them).
    pub replanning: Vec<ReplanningMetrics>,
}

impl EvalReport {
    /// The paper-layout table of the summaries.
    pub fn table(&self) -> Table {
        Table::new(&self.summaries)
    }

    /// How the episodes divide over the table's rows, for the closing line: "5 rows x 20
    /// episodes = 100 episodes" (the table's header counts one row's episodes, this line all).
    pub fn episodes_line(&self) -> String {
        let rows = self.summaries.len();
        let per = self.summaries.first().map(|s| s.episodes);
        match per {
            Some(per) if rows > 1 && self.summaries.iter().all(|s| s.episodes == per) => {
                format!("{rows} rows x {per} episodes = {} episodes", self.episodes)
            }
            _ if rows > 1 => format!("{} episodes over {rows} rows", self.episodes),
            _ => format!("{} episodes", self.episodes),
        }
    }
}

/// The factory of a row's policy (an oracle row's continuation), model paths as given on the
/// command line (a job run from the command line has no trained jobs).
pub(crate) fn row_factory(
    row: &StrategyRow,
    reporter: &dyn Reporter,
) -> Result<BoxedFactory, JobError> {
    let model = |p: &str| -> Result<PathBuf, JobError> { Ok(PathBuf::from(p)) };
    let no_trained = |id: &str| Path::new(id).to_path_buf();
    policy_factory(&row.policy, &model, &no_trained, reporter)
}

/// Checks a seed range: at least one and at most [`MAX_EPISODES`] episodes, the last seed
/// (`seed + episodes - 1`) at most 2^64 - 1. `what` names the inputs in the message (e.g.
/// `--seed/--episodes`). Every subcommand's episode count passes here (eval, scenarios,
/// dataset, counterfactual, sweep and tune overrides), so the cap is stated once:
/// docs/limits.md.
///
/// # Errors
/// [`JobError::Input`].
pub fn check_seed_range(seed: u64, episodes: u64, what: &str) -> Result<(), JobError> {
    if episodes == 0 {
        return Err(JobError::Input(format!(
            "{what}: expected at least 1 episode"
        )));
    }
    if episodes > MAX_EPISODES {
        return Err(JobError::Input(format!(
            "{what}: {episodes} episodes per cell is more than {MAX_EPISODES}"
        )));
    }
    if seed.checked_add(episodes - 1).is_none() {
        return Err(JobError::Input(format!(
            "{what}: the last seed {seed} + {episodes} - 1 overflows u64; from seed {seed} at most {} episodes fit",
            u64::MAX - seed + 1
        )));
    }
    Ok(())
}

/// The seeds `seed, seed + 1, .., seed + episodes - 1` of a range [`check_seed_range`] accepted
/// (written so that a range ending at 2^64 - 1 does not overflow).
pub fn seed_range(seed: u64, episodes: u64) -> Vec<u64> {
    (0..episodes).map(|k| seed + k).collect()
}

/// One cell ready to run: its environment, its row label and its policy.
pub struct PreparedCell<'a> {
    /// The environment.
    pub env: &'a ResolvedEnv,
    /// Row label.
    pub strategy: &'a str,
    /// The policy (an oracle's continuation).
    pub factory: &'a BoxedFactory,
    /// The hindsight oracle continued by `factory`'s policies.
    pub oracle: Option<&'a OracleSpec>,
}

/// What [`run_cells`] gives: the episodes, their timings and, when asked, replanning metrics.
#[derive(Debug, Default)]
pub struct CellRuns {
    /// `episodes.csv` rows, cell by cell, in seed order.
    pub records: Vec<EpisodeRecord>,
    /// `timings.csv` rows, in the same order.
    pub timings: Vec<TimingRecord>,
    /// `replanning.csv` rows, in the same order (empty unless asked).
    pub replanning: Vec<ReplanningMetrics>,
}

/// Runs `cells` over `seeds`, one after the other, episodes in seed order; with
/// `replan_metrics`, every episode also gives its replanning metrics.
///
/// # Errors
/// The first environment error.
pub fn run_cells(
    cells: &[PreparedCell<'_>],
    seeds: &[u64],
    replan_metrics: bool,
    pool: &rayon::ThreadPool,
    reporter: &dyn Reporter,
) -> Result<CellRuns, JobError> {
    let mut out = CellRuns::default();
    for c in cells {
        let cell = Cell {
            map_label: c.env.label.clone(),
            scenario: &c.env.scenario,
            layer: c.env.layer.clone(),
            env: c.env.config.clone(),
            strategy: c.strategy.to_owned(),
        };
        reporter.begin(
            seeds.len() as u64,
            &format!("map {} {}", c.env.label, c.strategy),
        );
        let tick = || reporter.tick();
        let runs = if replan_metrics {
            let actor = actor_factory(c.oracle, &**c.factory);
            let (runs, m): (Vec<_>, Vec<_>) =
                run_cell_with_metrics(&cell, &actor, seeds, pool, &tick)?
                    .into_iter()
                    .unzip();
            out.replanning.extend(m);
            runs
        } else if let Some(o) = c.oracle {
            run_oracle_cell(&cell, o, &**c.factory, seeds, pool, &tick)?
        } else {
            run_cell(&cell, &**c.factory, seeds, pool, &tick)?
        };
        reporter.end();
        for r in runs {
            out.records.push(r.record);
            out.timings.push(r.timing);
        }
    }
    Ok(out)
}

/// Writes a run into `dir`: `config.resolved.toml` from `config`, then `episodes.csv`,
/// `summary.csv`, the tables (rows in `order`) and `timings.csv`. Returns the summaries.
///
/// # Errors
/// I/O and serialisation errors naming the file.
pub fn write_results(
    dir: &ResultsDir,
    config: &impl Serialize,
    records: &[EpisodeRecord],
    timings: &[TimingRecord],
    order: Vec<String>,
) -> Result<Vec<Summary>, JobError> {
    dir.write_config(config)?;
    let options = SummaryConfig {
        strategy_order: order,
        ..SummaryConfig::default()
    };
    let summaries = dir.write_run(records, &options)?;
    dir.write_timings(timings)?;
    Ok(summaries)
}

/// What `config.resolved.toml` of `replan eval` records: the settings with their sources, the
/// job, and every environment configuration and scenario used.
#[derive(Debug, Serialize)]
struct ResolvedEval<'a> {
    command: &'static str,
    settings: &'a Settings,
    job: &'a EvalJob,
    env: Vec<&'a EnvConfig>,
    scenarios: Vec<&'a nav_agents::Scenario>,
}

impl EvalJob {
    /// Checks the seed range, the maps (at least one, no two with one table label) and the
    /// strategies (at least one, unique labels).
    ///
    /// # Errors
    /// [`JobError::Input`] naming the flag.
    pub fn validate(&self) -> Result<(), JobError> {
        check_seed_range(self.seed, self.episodes, "⟨seed⟩/⟨episodes⟩")?;
        if self.envs.is_empty() {
            return Err(JobError::Input("⟨map⟩: expected at least one map".into()));
        }
        if self.strategies.is_empty() {
            return Err(JobError::Input(
                "⟨strategy⟩: expected at least one strategy".into(),
            ));
        }
        for (i, s) in self.strategies.iter().enumerate() {
            if self.strategies[..i].iter().any(|o| o.label == s.label) {
                return Err(JobError::Input(format!(
                    "⟨strategy⟩: {} listed twice",
                    s.label
                )));
            }
        }
        Ok(())
    }

    /// The seeds of every cell: the scenario set's, else `seed .. seed + episodes`; NumPy
    /// streams need seeds below 2^32.
    fn seeds(&self, envs: &[ResolvedEnv]) -> Result<Vec<u64>, JobError> {
        let sets: Vec<Vec<u64>> = envs.iter().filter_map(ResolvedEnv::set_seeds).collect();
        let seeds = match sets.as_slice() {
            [] => seed_range(self.seed, self.episodes),
            [set] if envs.len() == 1 => {
                if set.first() != Some(&self.seed) || set.len() as u64 != self.episodes {
                    return Err(JobError::Input(format!(
                        "⟨scenario_set⟩: its {} seeds from {:?} are not ⟨seed⟩ {} ⟨episodes⟩ {}",
                        set.len(),
                        set.first(),
                        self.seed,
                        self.episodes
                    )));
                }
                set.clone()
            }
            _ => {
                return Err(JobError::Input(
                    "⟨scenario_set⟩: evaluates exactly one map (the set's)".into(),
                ));
            }
        };
        let numpy = envs.iter().any(|e| e.config.rng == RngSource::NumPy);
        if numpy && seeds.iter().any(|&s| s >= LEGACY_SEED_LIMIT) {
            return Err(JobError::Input(
                "⟨rng⟩ numpy: episode seeds must be below 2^32 (NumPy's seed range)".into(),
            ));
        }
        Ok(seeds)
    }

    /// Resolves, validates, creates `out` and runs every (map, strategy) cell; writes the
    /// results folder. `settings` (the values and where each came from) go into
    /// `config.resolved.toml`.
    ///
    /// # Errors
    /// Bad input before anything is written; environment and I/O errors while running.
    pub fn run(
        &self,
        out: &OutDir,
        settings: &Settings,
        pool: &rayon::ThreadPool,
        reporter: &dyn Reporter,
    ) -> Result<EvalReport, JobError> {
        self.validate()?;
        let envs = self
            .envs
            .iter()
            .map(EnvSpec::resolve)
            .collect::<Result<Vec<_>, _>>()?;
        for (i, e) in envs.iter().enumerate() {
            if let Some(j) = envs[..i].iter().position(|o| o.label == e.label) {
                return Err(JobError::Input(format!(
                    "⟨map⟩: maps {} and {} have the same table label {:?} (each map once)",
                    j + 1,
                    i + 1,
                    e.label
                )));
            }
        }
        for e in &envs {
            // Fails fast on a scenario that does not fit before anything is written.
            drop(e.build()?);
        }
        let seeds = self.seeds(&envs)?;
        let factories = self
            .strategies
            .iter()
            .map(|s| row_factory(s, reporter))
            .collect::<Result<Vec<_>, _>>()?;
        let existed = out.path.exists();
        let dir = ResultsDir::create(&out.path, out.force)?;
        let cells: Vec<PreparedCell<'_>> = envs
            .iter()
            .flat_map(|env| {
                self.strategies
                    .iter()
                    .zip(&factories)
                    .map(move |(s, factory)| PreparedCell {
                        env,
                        strategy: &s.label,
                        factory,
                        oracle: s.oracle.as_ref(),
                    })
            })
            .collect();
        let t0 = Instant::now();
        let runs =
            run_cells(&cells, &seeds, self.replan_metrics, pool, reporter).inspect_err(|_| {
                // A seed without a feasible scenario shows only here: leave no empty folder behind
                // (remove_dir removes nothing else).
                if !existed {
                    let _ = std::fs::remove_dir(&out.path);
                }
            })?;
        let (records, timings) = (runs.records, runs.timings);
        let wall_s = t0.elapsed().as_secs_f64();
        let resolved = ResolvedEval {
            command: "eval",
            settings,
            job: self,
            env: envs.iter().map(|e| &e.config).collect(),
            scenarios: envs.iter().map(|e| &e.scenario).collect(),
        };
        let order = self.strategies.iter().map(|s| s.label.clone()).collect();
        let summaries = write_results(&dir, &resolved, &records, &timings, order)?;
        if self.replan_metrics {
            dir.write_csv(REPLANNING_FILE, &runs.replanning)?;
        }
        Ok(EvalReport {
            out: out.path.clone(),
            summaries,
            episodes: records.len() as u64,
            control_steps: timings.iter().map(|t| t.control_steps).sum(),
            wall_s,
            replanning: runs.replanning,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::job::Silent;
    use crate::settings::Source;

    fn pool() -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
    }

    fn row(label: &str, policy: PolicySpec) -> StrategyRow {
        StrategyRow {
            label: label.to_owned(),
            policy,
            oracle: None,
        }
    }

    fn job(seed: u64, episodes: u64, envs: usize) -> EvalJob {
        EvalJob {
            seed,
            episodes,
            envs: vec![EnvSpec::default(); envs],
            strategies: vec![row("no-replan", PolicySpec::Rule("no-replan".into()))],
            replan_metrics: false,
        }
    }

    #[test]
    fn bad_input_is_refused_before_anything_is_written() {
        let tmp = tempfile::tempdir().unwrap();
        let out = OutDir {
            path: tmp.path().join("never"),
            force: false,
        };
        let run = |j: &EvalJob| {
            let e = j
                .run(&out, &Settings::default(), &pool(), &Silent)
                .unwrap_err();
            assert!(e.is_input(), "{e}");
            assert!(!out.path.exists(), "{e} wrote the folder");
            e.to_string()
        };
        assert!(run(&job(u64::MAX, 2, 1)).contains("- 1 overflows u64"));
        assert!(run(&job(0, MAX_EPISODES + 1, 1)).contains("more than"));
        assert!(check_seed_range(u64::MAX, 1, "s").is_ok());
        assert_eq!(seed_range(u64::MAX - 1, 2), [u64::MAX - 1, u64::MAX]);
        let e = check_seed_range(u64::MAX, 2, "⟨seed⟩/⟨episodes⟩").unwrap_err();
        assert!(e.to_string().contains("at most 1 episodes fit"), "{e}");
        assert!(check_seed_range(0, MAX_EPISODES, "s").is_ok());
        assert!(run(&job(0, 0, 1)).contains("at least 1"));
        assert!(run(&job(0, 1, 2)).contains("same table label \"16\""));
        assert!(run(&job(0, 1, 0)).contains("at least one map"));
        let mut model = job(0, 1, 1);
        model.strategies = vec![row("dqn", PolicySpec::Model("m.zip".into()))];
        assert!(run(&model).contains("m.zip"));
        let mut twice = job(0, 1, 1);
        twice.strategies.push(twice.strategies[0].clone());
        assert!(run(&twice).contains("listed twice"));
    }

    #[test]
    fn a_job_runs_its_cells_and_records_its_settings() {
        let tmp = tempfile::tempdir().unwrap();
        let out = OutDir {
            path: tmp.path().join("run"),
            force: false,
        };
        let mut settings = Settings::default();
        settings.record("episodes", &2, Source::Flag);
        let mut j = job(5, 2, 1);
        j.strategies
            .push(row("time-based", PolicySpec::Rule("time-based".into())));
        let report = j.run(&out, &settings, &pool(), &Silent).unwrap();
        assert_eq!(report.episodes, 4);
        let labels: Vec<&str> = report
            .summaries
            .iter()
            .map(|s| s.strategy.as_str())
            .collect();
        assert_eq!(labels, ["no-replan", "time-based"]);
        let cfg = std::fs::read_to_string(out.path.join("config.resolved.toml")).unwrap();
        assert!(
            cfg.contains("from = \"flag\"") && cfg.contains("sixteen_pillar"),
            "{cfg}"
        );
        let episodes = ResultsDir::open(&out.path)
            .unwrap()
            .read_episodes()
            .unwrap();
        let seeds: Vec<u64> = episodes.iter().map(|r| r.seed).collect();
        assert_eq!(seeds, [5, 6, 5, 6]);
        // The same job again into the same folder is refused without force.
        let e = j.run(&out, &settings, &pool(), &Silent).unwrap_err();
        assert!(e.is_input() && e.to_string().contains("⟨force⟩"), "{e}");
    }
}
