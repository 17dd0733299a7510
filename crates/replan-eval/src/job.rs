//! What every job runner shares: the error kinds, the seam through which the binary plugs in
//! learned policies and training ([`Plugins`]), the training job it receives, and progress
//! reporting ([`Reporter`]).
//!
//! replan-eval does not depend on the DQN crate: a model file is turned into a policy, and a
//! training job into a model, only through [`Plugins`].

use std::path::{Path, PathBuf};

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use nav_agents::MapRef;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_pomdp::{
    EnvError, EnvSpec, EnvSpecError, Preset, ReplanPolicy, ResolvedEnv, RngSource, map_ref_from_arg,
};
use replan_strategies::{SpecError, StrategySpec};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::branch::ForkError;
use crate::error::Error;
use crate::experiment::{ExperimentError, PolicySpec, TrainSpec};
use crate::sweep::SweepError;

/// Builds one policy per worker; owned, so it can be kept in a job.
pub type BoxedFactory = Box<dyn Fn() -> Box<dyn ReplanPolicy> + Send + Sync>;

/// Errors of running a job. [`JobError::is_input`] tells bad input (the user can fix a flag, a
/// file or a field; exit code 2) from a failure while running (exit code 1).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JobError {
    /// A flag or value is not allowed; the message names it and what was expected.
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
            JobError::Input(_) | JobError::Spec(_) | JobError::Experiment(_) | JobError::Env(_) => {
                true
            }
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
/// `--resume`), and the trainer's own configuration `C` (the binary's DQN settings).
///
/// Serialised as `train.resolved.toml` ([`crate::TRAIN_CONFIG_FILE`]): `map` (a `--map` value),
/// `scenario` (a file, if any), `[env]` (planners, preset, random source, scenario set) and
/// `[dqn]`; keys are the spec's fields, so the `[provenance]` table can name them by path.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainJob<C> {
    /// The environment.
    pub env: EnvSpec,
    /// The trainer's settings.
    pub dqn: C,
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

/// A map as a `--map` value (`16`, or the YAML path).
pub(crate) fn map_arg(m: &MapRef) -> String {
    match m {
        MapRef::Pillars(n) => n.to_string(),
        MapRef::Path(p) => p.clone(),
    }
}

impl<C: Serialize> Serialize for TrainJob<C> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let e = &self.env;
        TrainJobFile {
            map: e.map.as_ref().map(map_arg),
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

impl<'de, C: DeserializeOwned> Deserialize<'de> for TrainJob<C> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = TrainJobFile::<C>::deserialize(d)?;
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
pub struct TrainRun<'a, C> {
    /// The job.
    pub job: &'a TrainJob<C>,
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
    /// Where progress goes: `None` for the trainer's own bar, else transitions are reported as
    /// [`Reporter::advance`] (a sweep's single bar).
    pub progress: Option<&'a dyn Reporter>,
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

/// What the binary plugs into the job runners: loading learned policies and training them.
pub trait Plugins: Sync {
    /// The trainer's configuration: built from a sweep's `train` entry, or by
    /// [`crate::run_training`] from its defaults, a `--config` file and flags.
    type TrainConfig: Clone + Default + Serialize + DeserializeOwned + Send + Sync;

    /// A factory of the policy stored in `model` (a model file).
    ///
    /// # Errors
    /// [`JobError::Input`] naming the file when it does not load.
    fn load_policy(&self, model: &Path) -> Result<BoxedFactory, JobError>;

    /// The trainer's configuration of one training job of a sweep: `spec` (the entry, with its
    /// further trainer fields in `spec.dqn`) and the job's `seed`. `field` names the entry in
    /// messages.
    ///
    /// # Errors
    /// [`JobError::Input`] naming `field` when a setting is not allowed.
    fn train_config(
        &self,
        spec: &TrainSpec,
        seed: u64,
        field: &str,
    ) -> Result<Self::TrainConfig, JobError>;

    /// Range checks of a trainer configuration.
    ///
    /// # Errors
    /// The first setting that is not allowed.
    fn check_train_config(&self, _config: &Self::TrainConfig) -> Result<(), ConfigFault> {
        Ok(())
    }

    /// Trains `run.job` into `run.dir` (or resumes it there), leaving [`MODEL_FILE`].
    ///
    /// # Errors
    /// Bad input (a saved state that does not load) or a failure while training.
    fn train(&self, run: &TrainRun<'_, Self::TrainConfig>) -> Result<TrainReport, JobError>;

    /// The checkpoint in `dir` a resume of `job` would continue (`None`: there is none).
    ///
    /// # Errors
    /// [`JobError::Input`] when the checkpoint does not read.
    fn saved_checkpoint(
        &self,
        _job: &TrainJob<Self::TrainConfig>,
        _dir: &Path,
    ) -> Result<Option<SavedCheckpoint>, JobError> {
        Ok(None)
    }

    /// Removes an old run's files (its checkpoint first) from `dir` before a new run starts.
    ///
    /// # Errors
    /// A file that cannot be removed.
    fn clear_run(&self, _dir: &Path) -> Result<(), JobError> {
        Ok(())
    }

    /// The trainer configuration as the training cache keys it: every field that can change
    /// the trained model (the training seed too); fields that cannot (thread counts, a kernel
    /// proven bit-identical) may be left out so that they do not split the cache.
    ///
    /// # Errors
    /// A configuration that does not serialise.
    fn cache_config(
        &self,
        config: &Self::TrainConfig,
    ) -> Result<serde_json::Value, serde_json::Error> {
        serde_json::to_value(config)
    }

    /// The files of a finished run that the training cache keeps and copies back (besides
    /// `train.resolved.toml`, which the runner writes itself).
    fn run_files(&self) -> Vec<&'static str> {
        vec![MODEL_FILE]
    }
}

/// Rule strategies only: every model file or training is refused with a clear message.
#[derive(Debug, Clone, Copy, Default)]
pub struct RulesOnly;

impl Plugins for RulesOnly {
    type TrainConfig = toml::Table;

    fn load_policy(&self, model: &Path) -> Result<BoxedFactory, JobError> {
        Err(JobError::Input(format!(
            "{}: this runner has no model loader (rule strategies only)",
            model.display()
        )))
    }

    fn train_config(
        &self,
        _spec: &TrainSpec,
        _seed: u64,
        field: &str,
    ) -> Result<toml::Table, JobError> {
        Err(JobError::Input(format!(
            "{field}: this runner has no trainer (rule strategies only)"
        )))
    }

    fn train(&self, run: &TrainRun<'_, toml::Table>) -> Result<TrainReport, JobError> {
        Err(JobError::Input(format!(
            "{}: this runner has no trainer (rule strategies only)",
            run.dir.display()
        )))
    }
}

/// The factory of a non-learned strategy: a rule, a `nav2-*` trigger or a `bt:FILE.xml` tree,
/// parsed and built by [`StrategySpec`] (a tree file is read once, here). Nodes of an imported
/// tree outside the replanning decision are listed through `reporter`.
///
/// # Errors
/// [`JobError::Input`] naming the strategy: unknown, bad parameters, a tree that does not load.
pub fn rule_factory(name: &str, reporter: &dyn Reporter) -> Result<BoxedFactory, JobError> {
    let spec_error = |e: SpecError| match e {
        SpecError::Unknown { .. } => JobError::Input(format!(
            "--strategy {name}: unknown (expected all, dqn or one of {})",
            StrategySpec::names().join(", ")
        )),
        SpecError::Bt(e) => JobError::Input(format!("--strategy {name}: {e}")),
        e => JobError::Input(format!("--strategy {e}")),
    };
    let spec: StrategySpec = name.parse().map_err(spec_error)?;
    let prepared = spec.prepare().map_err(spec_error)?;
    if !prepared.ignored().is_empty() {
        reporter.note(&format!(
            "{name}: nodes outside the replanning decision (ignored): {}",
            prepared.ignored().join(", ")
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

/// The factory of a policy: a rule by name, or a model file through `plugins`. `model_path`
/// turns a model as written into the file to open; a [`PolicySpec::Trained`] model is opened in
/// `trained_dir(id)`.
///
/// # Errors
/// Unknown rules, model files that do not load.
pub fn policy_factory<P: Plugins>(
    policy: &PolicySpec,
    plugins: &P,
    model_path: &dyn Fn(&str) -> Result<PathBuf, JobError>,
    trained_dir: &dyn Fn(&str) -> PathBuf,
    reporter: &dyn Reporter,
) -> Result<BoxedFactory, JobError> {
    match policy {
        PolicySpec::Rule(name) => rule_factory(name, reporter),
        PolicySpec::Model(written) => plugins.load_policy(&model_path(written)?),
        PolicySpec::Trained(id) => plugins.load_policy(&trained_dir(id).join(MODEL_FILE)),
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
