//! What every job runner shares: the error kinds, the training job (an environment and the DQN's
//! configuration), policy factories and progress reporting ([`Reporter`]).

use std::path::{Path, PathBuf};

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_dqn::DqnConfig;
use replan_pomdp::{
    EnvError, EnvSpec, EnvSpecError, Preset, ReplanPolicy, ResolvedEnv, RngSource, SettingError,
    map_ref_from_arg, map_text,
};
use replan_strategies::{SpecError, StrategySpec, spec_setting_error};
use serde::{Deserialize, Serialize};

use crate::experiment::{ExperimentError, PolicySpec};
use crate::sweep::SweepError;
use replan_eval::Error;
use replan_eval::ForkError;

/// Builds one policy per worker; owned, so it can be kept in a job.
pub type BoxedFactory = Box<dyn Fn() -> Box<dyn ReplanPolicy> + Send + Sync>;

/// Errors of running a job. [`JobError::is_input`] tells bad input (the user can fix a flag, a
/// file or a field; exit code 2) from a failure while running (exit code 1).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JobError {
    /// A setting's value is not allowed; front ends spell the setting their own way.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// An input (a file, a field, a value) is not allowed; the message names it and what was
    /// expected.
    #[error("{0}")]
    Input(String),
    /// A map, scenario or preset does not resolve.
    #[error(transparent)]
    Spec(#[from] EnvSpecError),
    /// The experiment file is at fault.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// A sweep folder is at fault (another experiment, a corrupt job folder).
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The environment cannot be built or gives no scenario for a seed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A results file could not be written or read.
    #[error(transparent)]
    Results(#[from] Error),
    /// Something failed while running (the message says what).
    #[error("{0}")]
    Failed(String),
}

impl JobError {
    /// True when the user's input is at fault (exit code 2), false for a failure (exit code 1).
    pub fn is_input(&self) -> bool {
        match self {
            JobError::Setting(_)
            | JobError::Input(_)
            | JobError::Spec(_)
            | JobError::Experiment(_)
            | JobError::Env(_) => true,
            JobError::Sweep(SweepError::Results(e)) | JobError::Results(e) => results_is_input(e),
            JobError::Sweep(_) => true,
            JobError::Failed(_) => false,
        }
    }
}

impl From<ForkError> for JobError {
    fn from(e: ForkError) -> Self {
        match e {
            ForkError::Env(e) => JobError::Env(e),
            // A strategy that cannot be copied cannot be branched: the user named it.
            e @ ForkError::NotForkable { .. } => JobError::Input(e.to_string()),
            e => JobError::Failed(e.to_string()),
        }
    }
}

/// A folder the user pointed at, or a file in it that is not what it should be.
fn results_is_input(e: &Error) -> bool {
    matches!(
        e,
        Error::NotEmpty { .. }
            | Error::NotADirectory { .. }
            | Error::Malformed { .. }
            | Error::Csv { .. }
    )
}

/// A training job as the CLI or a sweep describes it: the environment, as the same [`EnvSpec`]
/// an evaluation job carries (resolved by [`EnvSpec::resolve`] when the job runs, again on
/// `--resume`), and the DQN's configuration.
///
/// Serialised as `train.resolved.toml` ([`crate::TRAIN_CONFIG_FILE`]): `map` (a `--map` value),
/// `scenario` (a file, if any), `[env]` (planners, preset, random source, scenario set) and
/// `[dqn]`; keys are the spec's fields, so the `[provenance]` table can name them by path.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainJob {
    /// The environment.
    pub env: EnvSpec,
    /// The trainer's settings.
    pub dqn: DqnConfig,
}

/// The file layout of a [`TrainJob`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrainJobFile<C> {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    map: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scenario: Option<PathBuf>,
    env: TrainEnvFile,
    dqn: C,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrainEnvFile {
    global: GlobalPlannerKind,
    local: LocalPlannerKind,
    #[serde(default)]
    preset: Preset,
    #[serde(default)]
    rng: RngSource,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scenario_set: Option<PathBuf>,
}

impl Serialize for TrainJob {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let e = &self.env;
        TrainJobFile {
            map: e.map.as_ref().map(map_text),
            scenario: e.scenario.clone(),
            env: TrainEnvFile {
                global: e.global,
                local: e.local,
                preset: e.preset,
                rng: e.rng,
                scenario_set: e.scenario_set.clone(),
            },
            dqn: &self.dqn,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for TrainJob {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = TrainJobFile::<DqnConfig>::deserialize(d)?;
        Ok(TrainJob {
            env: EnvSpec {
                map: f.map.as_deref().map(map_ref_from_arg),
                scenario: f.scenario,
                global: f.env.global,
                local: f.env.local,
                preset: f.env.preset,
                rng: f.env.rng,
                scenario_set: f.env.scenario_set,
            },
            dqn: f.dqn,
        })
    }
}

/// What a finished (or stopped) training reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// The run reached its transition budget.
    pub finished: bool,
    /// Transitions collected.
    pub timesteps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Gradient updates.
    pub updates: u64,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// Name of the model file a training job leaves in its folder.
pub const MODEL_FILE: &str = "model.safetensors";

/// One training to run: the job, its environment resolved and checked once, and the run-time
/// options (none of which changes the result).
pub struct TrainRun<'a> {
    /// The job.
    pub job: &'a TrainJob,
    /// Its environment, resolved from `job.env` (one environment was built and reset).
    pub env: &'a ResolvedEnv,
    /// The run's folder.
    pub dir: &'a Path,
    /// Continue the run saved in `dir` instead of starting one.
    pub resume: bool,
    /// Set by a signal: checkpoint and stop at the next step.
    pub stop: Option<Arc<AtomicBool>>,
    /// Transitions between periodic resumable checkpoints (`None` or 0: only when stopped).
    pub checkpoint_every: Option<u64>,
    /// Environment threads (`None`: the trainer's own choice); a parallel sweep gives each job
    /// its share of the cores.
    pub threads: Option<usize>,
    /// Where progress goes: transitions as [`Reporter::advance`].
    pub progress: &'a dyn Reporter,
    /// The training is a phase of its own ([`Reporter::begin`] to [`Reporter::end`], with
    /// [`Reporter::message`]s); false inside a sweep, whose one bar counts every job.
    pub own_bar: bool,
}

/// A trainer setting that is not allowed: the field at fault (if one is) and what is expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigFault {
    /// The configuration field, as named in its TOML.
    pub field: Option<String>,
    /// What is wrong, e.g. `must be between 1 and 1024`.
    pub detail: String,
}

/// The resumable checkpoint found in a training folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SavedCheckpoint {
    /// The checkpoint file.
    pub file: PathBuf,
    /// It was written by this job (same trainer settings and planners).
    pub same_run: bool,
    /// The run reached its budget.
    pub finished: bool,
    /// Transitions collected when it was written.
    pub timesteps: u64,
}

/// Names of ignored tree nodes listed in a note: the first few, then how many more, so a tree
/// of thousands of distinct node names does not become a megabyte-long line.
const IGNORED_LISTED: usize = 12;

fn ignored_list(names: &[String]) -> String {
    let shown = names[..names.len().min(IGNORED_LISTED)].join(", ");
    match names.len().saturating_sub(IGNORED_LISTED) {
        0 => shown,
        more => format!("{shown} and {more} more"),
    }
}

/// The factory of a non-learned strategy: a rule, a `nav2-*` trigger or a `bt:FILE.xml` tree,
/// parsed and built by [`StrategySpec`] (a tree file is read once, here). Nodes of an imported
/// tree outside the replanning decision are listed through `reporter`.
///
/// # Errors
/// [`JobError::Input`] naming the strategy: unknown, bad parameters, a tree that does not load.
pub fn rule_factory(name: &str, reporter: &dyn Reporter) -> Result<BoxedFactory, JobError> {
    let spec_error = |e: SpecError| JobError::Setting(spec_setting_error(name, e));
    let spec: StrategySpec = name.parse().map_err(spec_error)?;
    let prepared = spec.prepare().map_err(spec_error)?;
    if !prepared.ignored().is_empty() {
        reporter.note(&format!(
            "{name}: nodes outside the replanning decision (ignored): {}",
            ignored_list(prepared.ignored())
        ));
    }
    // A prepared tree holds built nodes (Send, not Sync): workers clone it under a lock.
    let prepared = std::sync::Mutex::new(prepared);
    Ok(Box::new(move || {
        prepared
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .build()
    }))
}

/// The factory of a policy: a rule by name, or a DQN model file. `model_path`
/// turns a model as written into the file to open; a [`PolicySpec::Trained`] model is opened in
/// `trained_dir(id)`.
///
/// # Errors
/// Unknown rules, model files that do not load.
pub fn policy_factory(
    policy: &PolicySpec,
    model_path: &dyn Fn(&str) -> Result<PathBuf, JobError>,
    trained_dir: &dyn Fn(&str) -> PathBuf,
    reporter: &dyn Reporter,
) -> Result<BoxedFactory, JobError> {
    match policy {
        PolicySpec::Rule(name) => rule_factory(name, reporter),
        PolicySpec::Model(written) => crate::dqn::load_policy(&model_path(written)?),
        PolicySpec::Trained(id) => crate::dqn::load_policy(&trained_dir(id).join(MODEL_FILE)),
    }
}

/// The factory of one canonical strategy name (from `replan_strategies::parse_strategy_list`):
/// `dqn` loads `model`, anything else is built by [`rule_factory`].
///
/// # Errors
/// `dqn` without a model, a model that does not load, a strategy that does not build.
pub fn named_policy(
    name: &str,
    model: Option<&Path>,
    reporter: &dyn Reporter,
) -> Result<BoxedFactory, JobError> {
    match (name, model) {
        ("dqn", Some(m)) => crate::dqn::load_policy(m),
        ("dqn", None) => Err(JobError::Setting(SettingError::new(
            "strategy",
            "dqn",
            format!("needs {}", SettingError::refer("model")),
        ))),
        _ => rule_factory(name, reporter),
    }
}

/// Progress of a running job: the binary draws bars and prints lines; tests stay silent.
pub trait Reporter: Sync {
    /// A phase of `total` steps begins (e.g. the episodes of a cell).
    fn begin(&self, _total: u64, _label: &str) {}
    /// One step of the phase is done.
    fn tick(&self) {}
    /// `n` steps of the phase are done.
    fn advance(&self, n: u64) {
        for _ in 0..n {
            self.tick();
        }
    }
    /// A short status of the phase (a training's success rate).
    fn message(&self, _text: &str) {}
    /// The phase is over.
    fn end(&self) {}
    /// A line for the user (a sweep's per-job lines).
    fn line(&self, _text: &str) {}
    /// A warning for the user (the binary prints it on stderr).
    fn note(&self, _text: &str) {}
}

/// A reporter that reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Reporter for Silent {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ignored_nodes_are_listed_up_to_a_dozen() {
        let names = |n: usize| (0..n).map(|k| format!("Wait{k}")).collect::<Vec<_>>();
        assert_eq!(ignored_list(&names(2)), "Wait0, Wait1");
        assert_eq!(
            ignored_list(&names(IGNORED_LISTED)).matches(", ").count(),
            11
        );
        let many = ignored_list(&names(130_000));
        assert!(many.ends_with("Wait11 and 129988 more"), "{many}");
        assert!(many.len() < 200);
    }
}
