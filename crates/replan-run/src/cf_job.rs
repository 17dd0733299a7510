//! The counterfactual jobs: `replan counterfactual` (the regret of every decision of a strategy)
//! and `replan dataset` (the oracle's decisions as labelled examples). Like [`crate::EvalJob`],
//! everything is resolved and checked before anything is written.

use std::path::{Path, PathBuf};
use std::time::Instant;

use replan_pomdp::{EnvConfig, EnvSpec, ResolvedEnv};
use serde::Serialize;

use crate::eval_job::{OutDir, StrategyRow, check_seed_range, row_factory, seed_range};
use crate::job::{JobError, Reporter};
use crate::settings::Settings;
use replan_eval::Cell;
use replan_eval::ResultsDir;
use replan_eval::TimingRecord;
use replan_eval::counterfactual::{
    CF_EPISODES_FILE, CounterfactualConfig, DECISIONS_FILE, RegretSummary, run_counterfactual,
    summarise_regret,
};
use replan_eval::oracle::{LabelledDecision, actor_factory, oracle_dataset, policy_dataset};
use replan_eval::{DatasetFormat, write_dataset};
use replan_eval::{Summary, SummaryConfig};
use replan_pomdp::SettingError;

/// One row per run: the regret summary.
pub const CF_SUMMARY_FILE: &str = "counterfactual_summary.csv";

/// What `replan counterfactual` runs: strategy S on one environment, every decision branched
/// both ways and each branch continued by P.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CounterfactualJob {
    /// The environment.
    pub env: EnvSpec,
    /// First episode seed.
    pub seed: u64,
    /// Episodes (seeds `seed .. seed + episodes`).
    pub episodes: u64,
    /// S, the strategy whose decisions are replayed (a rule, a model or an oracle).
    pub strategy: StrategyRow,
    /// P, the policy that plays each branch after its first action (not an oracle).
    pub continue_with: StrategyRow,
    /// POMDP steps per branch, the forced first step included; `None`: to the episode's end.
    pub horizon: Option<u32>,
    /// When P is S, read the taken branch off the played episode (same values, less work).
    pub reuse_played: bool,
}

/// A finished counterfactual run.
#[derive(Debug, Clone)]
pub struct CounterfactualReport {
    /// The results folder.
    pub out: PathBuf,
    /// The regret over all episodes.
    pub regret: RegretSummary,
    /// The played episodes' summary (one cell).
    pub summary: Summary,
    /// Control steps of the played episodes (branches not counted).
    pub control_steps: u64,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// What `config.resolved.toml` of a counterfactual run records.
#[derive(Debug, Serialize)]
struct ResolvedCounterfactual<'a> {
    command: &'static str,
    settings: &'a Settings,
    job: &'a CounterfactualJob,
    env: &'a EnvConfig,
    scenario: &'a nav_agents::Scenario,
}

/// Resolves `spec` and checks that it gives a scenario, before anything is written.
fn resolve(spec: &EnvSpec) -> Result<ResolvedEnv, JobError> {
    let env = spec.resolve()?;
    drop(env.build()?);
    Ok(env)
}

fn cell<'a>(env: &'a ResolvedEnv, strategy: &str) -> Cell<'a> {
    Cell {
        map_label: env.label.clone(),
        scenario: &env.scenario,
        layer: env.layer.clone(),
        env: env.config.clone(),
        strategy: strategy.to_owned(),
    }
}

impl CounterfactualJob {
    /// Checks the seed range, the horizon and that P is not an oracle.
    ///
    /// # Errors
    /// [`JobError::Input`] naming the flag.
    pub fn validate(&self) -> Result<(), JobError> {
        check_seed_range(self.seed, self.episodes, "⟨seed⟩/⟨episodes⟩")?;
        if self.horizon == Some(0) {
            return Err(JobError::Input(
                "⟨horizon⟩: expected at least 1 POMDP step".into(),
            ));
        }
        if self.continue_with.oracle.is_some() {
            return Err(JobError::Input(format!(
                "⟨continue_with⟩ {}: an oracle cannot continue a branch (it would fork inside every fork); name a rule or dqn",
                self.continue_with.label
            )));
        }
        Ok(())
    }

    /// Resolves, checks, creates `out`, replays every episode and writes the folder:
    /// `counterfactual_decisions.csv`, `counterfactual_episodes.csv`,
    /// `counterfactual_summary.csv`, and the played episodes as `episodes.csv`, `summary.csv`,
    /// the tables and `timings.csv`.
    ///
    /// # Errors
    /// Bad input before anything is written; environment and I/O errors while running.
    pub fn run(
        &self,
        out: &OutDir,
        settings: &Settings,
        pool: &rayon::ThreadPool,
        reporter: &dyn Reporter,
    ) -> Result<CounterfactualReport, JobError> {
        self.validate()?;
        let env = resolve(&self.env)?;
        let continuation = row_factory(&self.continue_with, reporter)?;
        let acting = row_factory(&self.strategy, reporter)?;
        let actor = actor_factory(self.strategy.oracle.as_ref(), &*acting);
        // A strategy or continuation that cannot be copied fails here, before the folder exists.
        drop(actor()?);
        let probe = continuation();
        drop(replan_eval::clone_policy(probe.as_ref())?);
        let existed = out.path.exists();
        let dir = ResultsDir::create(&out.path, out.force)?;
        let cell = cell(&env, &self.strategy.label);
        let cfg = CounterfactualConfig {
            horizon: self.horizon,
            reuse_played: self.reuse_played,
        };
        let seeds: Vec<u64> = seed_range(self.seed, self.episodes);
        reporter.begin(
            self.episodes,
            &format!("map {} {}", env.label, self.strategy.label),
        );
        let t0 = Instant::now();
        let episodes = run_counterfactual(
            &cell,
            &actor,
            &*continuation,
            &self.continue_with.label,
            &cfg,
            &seeds,
            pool,
            &|| reporter.tick(),
        )
        .inspect_err(|_| {
            // an infeasible seed shows only here: leave no empty folder behind
            if !existed {
                let _ = std::fs::remove_dir(&out.path);
            }
        })?;
        let wall_s = t0.elapsed().as_secs_f64();
        reporter.end();
        dir.write_config(&ResolvedCounterfactual {
            command: "counterfactual",
            settings,
            job: self,
            env: &env.config,
            scenario: &env.scenario,
        })?;
        let decisions: Vec<_> = episodes.iter().flat_map(|e| e.decisions.clone()).collect();
        let regrets: Vec<_> = episodes.iter().map(|e| e.regret.clone()).collect();
        dir.write_csv(DECISIONS_FILE, &decisions)?;
        dir.write_csv(CF_EPISODES_FILE, &regrets)?;
        let regret = summarise_regret(&episodes)
            .ok_or_else(|| JobError::Failed("counterfactual: no episode was run".into()))?;
        dir.write_csv(CF_SUMMARY_FILE, std::slice::from_ref(&regret))?;
        let records: Vec<_> = episodes.iter().map(|e| e.run.record.clone()).collect();
        let timings: Vec<TimingRecord> = episodes.iter().map(|e| e.run.timing.clone()).collect();
        let summaries = dir.write_run(
            &records,
            &SummaryConfig {
                strategy_order: vec![self.strategy.label.clone()],
                ..SummaryConfig::default()
            },
        )?;
        dir.write_timings(&timings)?;
        let summary = summaries
            .into_iter()
            .next()
            .ok_or_else(|| JobError::Failed("counterfactual: no summary".into()))?;
        Ok(CounterfactualReport {
            out: out.path.clone(),
            regret,
            summary,
            control_steps: timings.iter().map(|t| t.control_steps).sum(),
            wall_s,
        })
    }
}

/// What `replan dataset` runs: a strategy's episodes, every decision a labelled example (the
/// oracle's with both branch values; any other strategy's with its action alone).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DatasetJob {
    /// The environment.
    pub env: EnvSpec,
    /// First episode seed.
    pub seed: u64,
    /// Episodes (seeds `seed .. seed + episodes`).
    pub episodes: u64,
    /// The labelling strategy: an oracle (its policy is the continuation) or any other row.
    pub oracle: StrategyRow,
    /// Also write the robot's own track summary at each decision (docs/learnability.md).
    pub track_features: bool,
}

/// A written dataset.
#[derive(Debug, Clone)]
pub struct DatasetReport {
    /// Examples written (one per decision).
    pub decisions: usize,
    /// Of those, labelled replan.
    pub replans: usize,
    /// Wall time, seconds.
    pub wall_s: f64,
}

impl DatasetJob {
    /// Checks the seed range.
    ///
    /// # Errors
    /// [`JobError::Input`] naming the flag.
    pub fn validate(&self) -> Result<(), JobError> {
        check_seed_range(self.seed, self.episodes, "⟨seed⟩/⟨episodes⟩")
    }

    /// Resolves, checks, plays the oracle's episodes and writes `out` (CSV or NumPy `.npz`,
    /// told by its extension) atomically; an existing file is replaced only with `force`.
    ///
    /// # Errors
    /// Bad input before anything is written; environment and I/O errors while running.
    pub fn run(
        &self,
        out: &Path,
        force: bool,
        pool: &rayon::ThreadPool,
        reporter: &dyn Reporter,
    ) -> Result<DatasetReport, JobError> {
        self.validate()?;
        let format = DatasetFormat::of(out)
            .map_err(|_| SettingError::new("out", out.display(), "expected a .csv or .npz file"))?;
        if out.exists() && !force {
            return Err(JobError::Input(format!(
                "⟨out⟩ {}: exists (pass ⟨force⟩ to overwrite)",
                out.display()
            )));
        }
        let env = resolve(&self.env)?;
        let continuation = row_factory(&self.oracle, reporter)?;
        let cell = cell(&env, &self.oracle.label);
        let seeds: Vec<u64> = seed_range(self.seed, self.episodes);
        reporter.begin(
            self.episodes,
            &format!("map {} {}", env.label, self.oracle.label),
        );
        let t0 = Instant::now();
        let tick = || reporter.tick();
        let (p, tf) = (&*continuation, self.track_features);
        let rows: Vec<LabelledDecision> = match self.oracle.oracle.as_ref() {
            Some(spec) => oracle_dataset(&cell, spec, p, &seeds, tf, pool, &tick)?,
            None => policy_dataset(&cell, p, &seeds, tf, pool, &tick)?,
        };
        reporter.end();
        write_dataset(out, format, &rows)?;
        Ok(DatasetReport {
            decisions: rows.len(),
            replans: rows
                .iter()
                .filter(|r| r.decision_info.action.index() == 1)
                .count(),
            wall_s: t0.elapsed().as_secs_f64(),
        })
    }
}
