//! Running a training job (`replan train`, and the training jobs of a sweep): a new run into an
//! empty (or forced) folder, or a resume of a stopped or killed one. The trainer itself is
//! `crate::dqn`'s; this module owns the folder rules, the job file
//! (`train.resolved.toml`) and the checks that run before anything is written.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use nav_agents::MapRef;
use replan_dqn::DqnConfig;
use replan_pomdp::{EnvSpec, ResolvedEnv, map_text};

use crate::job::{JobError, MODEL_FILE, Reporter, TrainJob, TrainReport, TrainRun};
use crate::train_cache::{CacheKey, Found, TrainCache, TrainingKey, canonical_text, key_of_text};
use crate::train_settings::{Contradiction, TrainFlags, TrainSettings};
use replan_eval::write_atomic;

/// Written next to the model: everything needed to rebuild the environments on `--resume`,
/// and (from `replan train`) a `[provenance]` table: default, file or flag for every value.
pub const TRAIN_CONFIG_FILE: &str = "train.resolved.toml";
/// Key of the provenance table in train.resolved.toml.
const PROVENANCE: &str = "provenance";

/// Where a training starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TrainStart {
    /// A new run into `out`; `force`: an existing folder's old run is cleared first.
    New {
        /// The output folder.
        out: PathBuf,
        /// Write into a non-empty folder.
        force: bool,
    },
    /// Continue the run saved in this folder; flags given must agree with it.
    Resume(PathBuf),
}

/// A training as `replan train` asks for it.
#[derive(Debug, Clone)]
pub struct TrainRequest {
    /// What the user typed.
    pub flags: TrainFlags,
    /// New run or resume.
    pub start: TrainStart,
    /// Set by a signal: checkpoint and stop at the next step.
    pub stop: Option<Arc<AtomicBool>>,
    /// Transitions between periodic resumable checkpoints (0: only when stopped).
    pub checkpoint_every: Option<u64>,
    /// The training cache to reuse and fill (`None`: `--no-cache`, or no cache folder).
    pub cache: Option<TrainCache>,
    /// Environment threads (`None`: one per environment, at most the cores).
    pub threads: Option<usize>,
}

/// What [`run_training`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum TrainOutcome {
    /// The saved run had already reached its budget: nothing was done.
    AlreadyFinished {
        /// Its transitions.
        timesteps: u64,
        /// Its model file.
        model: PathBuf,
    },
    /// The run trained until its budget or a stop request.
    Trained {
        /// What it reports.
        report: TrainReport,
        /// Its model file.
        model: PathBuf,
    },
    /// The same training was in the cache: its files were copied, nothing was trained.
    Reused {
        /// The cached run's report.
        report: TrainReport,
        /// Its model file (the copy).
        model: PathBuf,
        /// The cache entry it came from.
        entry: PathBuf,
    },
}

/// What a training job did: trained, or copied from the cache.
#[derive(Debug, Clone, PartialEq)]
pub enum Trained {
    /// Trained now (and stored in the cache when it finished and a cache is in use).
    Ran(TrainReport),
    /// Continued from the checkpoint a killed sweep left, then as [`Trained::Ran`].
    Resumed {
        /// The whole run's report.
        report: TrainReport,
        /// Transitions of the checkpoint it continued.
        from: u64,
    },
    /// Copied from this cache entry.
    Reused {
        /// The cached run's report.
        report: TrainReport,
        /// The entry.
        entry: PathBuf,
    },
}

impl Trained {
    /// The run's report, trained or cached.
    pub fn report(&self) -> &TrainReport {
        match self {
            Trained::Ran(r)
            | Trained::Resumed { report: r, .. }
            | Trained::Reused { report: r, .. } => r,
        }
    }
}

/// A training's cache key and its canonical text.
fn key_of(env: &ResolvedEnv, config: &DqnConfig) -> Result<(CacheKey, String), JobError> {
    let fail = |e: serde_json::Error| JobError::Failed(format!("training cache key: {e}"));
    let key =
        TrainingKey::of(env, crate::dqn::cache_config(config).map_err(fail)?).map_err(fail)?;
    let text = canonical_text(&key).map_err(fail)?;
    Ok((key_of_text(&text), text))
}

/// Copies the cached run of `key` into `dir`, if the cache has a verified one. A broken entry
/// is one warning, discarded, and trained again; under `--cache-only` a missing or broken entry
/// is an input error naming it.
fn reuse(
    cache: &TrainCache,
    (key, text): &(CacheKey, String),
    dir: &Path,
    reporter: &dyn Reporter,
) -> Result<Option<(TrainReport, PathBuf)>, JobError> {
    let found = cache.find(key, text, &crate::dqn::run_files());
    if let Some(refusal) = cache.refusal(key, &found, crate::train_cache::TRAIN_DIR) {
        return Err(JobError::Input(refusal));
    }
    let entry = match found {
        Found::Miss => return Ok(None),
        Found::Broken { ref entry, .. } => {
            if let Some(w) = found.warning() {
                reporter.note(&w);
            }
            cache.discard(entry);
            return Ok(None);
        }
        Found::Hit(entry) => entry,
    };
    let report = cache
        .restore(&entry, dir, &crate::dqn::run_files())
        .map_err(|e| {
            JobError::Failed(format!(
                "{e}; delete the cache entry {} or pass ⟨no_cache⟩",
                entry.display()
            ))
        })?;
    Ok(Some((report, entry)))
}

/// Stores a finished run; a cache that cannot be written only costs a warning.
fn remember(
    cache: &TrainCache,
    (key, text): &(CacheKey, String),
    dir: &Path,
    report: &TrainReport,
    reporter: &dyn Reporter,
) {
    if !report.finished {
        return;
    }
    if let Err(e) = cache.store_run(key, text, dir, &crate::dqn::run_files(), report) {
        reporter.note(&format!("replan: warning: training cache not written: {e}"));
    }
}

/// Runs `replan train`: resolves the settings (default < `--config` < flags), checks everything
/// that can be checked before a file is written (settings, environment, output folder, a
/// resume's flags against the saved run and its checkpoint), then trains the DQN.
///
/// # Errors
/// [`JobError::Input`] naming the flag, file or key at fault (nothing written); a failure
/// while training.
pub fn run_training(req: &TrainRequest, reporter: &dyn Reporter) -> Result<TrainOutcome, JobError> {
    let settings = TrainSettings::resolve(&req.flags).map_err(JobError::Input)?;
    let (job, env, dir, provenance) = match &req.start {
        TrainStart::Resume(dir) => {
            let job = read_job(dir)?;
            check_resume(dir, &req.flags, &settings, &job)?;
            let env = resolve(&job.env)?;
            (job, env, dir.clone(), None)
        }
        TrainStart::New { out, force } => {
            settings
                .validate(crate::dqn::check_train_config)
                .map_err(JobError::Input)?;
            let (job, env) = job_from_settings(&settings)?;
            check_out_dir(out, *force)?;
            (job, env, out.clone(), Some(settings.provenance()))
        }
    };
    probe(&env)?;
    let model = dir.join(MODEL_FILE);
    // Only a new run is looked up: a resume continues its own folder.
    let cached = match (&provenance, &req.cache) {
        (Some(_), Some(c)) => Some((c, key_of(&env, &job.dqn)?)),
        _ => None,
    };
    match &provenance {
        None => {
            if let Some(timesteps) = saved_checkpoint(&dir, &job)? {
                return Ok(TrainOutcome::AlreadyFinished { timesteps, model });
            }
        }
        Some(p) => {
            // --cache-only refuses before anything is written
            if let Some((cache, (key, text))) = &cached {
                let found = cache.find(key, text, &crate::dqn::run_files());
                if let Some(refusal) = cache.refusal(key, &found, crate::train_cache::TRAIN_DIR) {
                    return Err(JobError::Input(refusal));
                }
            }
            prepare_dir(&dir)?;
            write_job(&dir, &job, Some(p))?;
            if let Some((cache, key)) = &cached
                && let Some((report, entry)) = reuse(cache, key, &dir, reporter)?
            {
                return Ok(TrainOutcome::Reused {
                    report,
                    model,
                    entry,
                });
            }
        }
    }
    let report = crate::dqn::train(&TrainRun {
        job: &job,
        env: &env,
        dir: &dir,
        resume: provenance.is_none(),
        stop: req.stop.clone(),
        checkpoint_every: req.checkpoint_every,
        threads: req.threads,
        progress: reporter,
        own_bar: true,
    })?;
    if let Some((cache, key)) = &cached {
        remember(cache, key, &dir, &report, reporter);
    }
    Ok(TrainOutcome::Trained { report, model })
}

/// Transitions between a sweep training's resumable checkpoints, unless the sweep says
/// otherwise (`replan train`'s default too).
pub const SWEEP_CHECKPOINT_EVERY: u64 = 10_000;

/// How a sweep runs one training job.
#[derive(Clone, Copy)]
pub struct JobRun<'a> {
    /// The training cache (`None`: always train).
    pub cache: Option<&'a TrainCache>,
    /// Environment threads of the job (`None`: the trainer's choice).
    pub threads: Option<usize>,
    /// Transitions between resumable checkpoints (0: none).
    pub checkpoint_every: u64,
    /// Progress as transitions (a sweep's one bar).
    pub progress: &'a dyn Reporter,
    /// Warnings.
    pub reporter: &'a dyn Reporter,
}

/// The transitions of the unfinished checkpoint of `job` in `dir`, when a resume can continue
/// it: written by this very job (same job file, trainer settings and planners). Anything else
/// (no checkpoint, another run's, a finished one) starts over.
fn resumable(job: &TrainJob, dir: &Path) -> Option<u64> {
    let saved = crate::dqn::saved_checkpoint(job, dir).ok().flatten()?;
    let same_job = read_job(dir).is_ok_and(|j| j == *job);
    (saved.same_run && !saved.finished && same_job).then_some(saved.timesteps)
}

/// Trains `job` into `dir` (a sweep's resumable job folder), or copies the cached run of the
/// same training: periodic resumable checkpoints, `train.resolved.toml` without provenance. A
/// checkpoint of this job left in `dir` by a killed sweep is continued, which gives the same
/// bytes as a run that was never stopped (as `replan train --resume`).
///
/// # Errors
/// The environment does not build; a failure while training; a broken cache entry.
pub fn train_job(job: &TrainJob, dir: &Path, how: JobRun<'_>) -> Result<Trained, JobError> {
    let env = resolve(&job.env)?;
    probe(&env)?;
    let cached = match how.cache {
        Some(c) => Some((c, key_of(&env, &job.dqn)?)),
        None => None,
    };
    let resume_from = resumable(job, dir);
    if resume_from.is_none() {
        prepare_dir(dir)?;
        write_job(dir, job, None)?;
        if let Some((cache, key)) = &cached
            && let Some((report, entry)) = reuse(cache, key, dir, how.reporter)?
        {
            how.progress.advance(report.timesteps);
            return Ok(Trained::Reused { report, entry });
        }
    }
    how.progress.advance(resume_from.unwrap_or(0));
    let report = crate::dqn::train(&TrainRun {
        job,
        env: &env,
        dir,
        resume: resume_from.is_some(),
        stop: None,
        checkpoint_every: Some(how.checkpoint_every),
        threads: how.threads,
        progress: how.progress,
        own_bar: false,
    })?;
    if let Some((cache, key)) = &cached {
        remember(cache, key, dir, &report, how.reporter);
    }
    Ok(match resume_from {
        Some(from) => Trained::Resumed { report, from },
        None => Trained::Ran(report),
    })
}

/// Resolves a spec; errors name `map` or `scenario`.
fn resolve(spec: &EnvSpec) -> Result<ResolvedEnv, JobError> {
    Ok(spec.resolve_named()?)
}

/// Builds and resets one environment so that errors surface before anything is written.
fn probe(env: &ResolvedEnv) -> Result<(), JobError> {
    let input = |e: replan_pomdp::EnvError| JobError::Input(e.to_string());
    env.build().map_err(input)?.try_reset(0).map_err(input)?;
    Ok(())
}

/// A map or scenario path made absolute, so that `--resume` finds it from any folder.
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

fn absolute_map(m: MapRef) -> MapRef {
    match m {
        MapRef::Path(p) => MapRef::Path(absolute(Path::new(&p)).to_string_lossy().into_owned()),
        pillars => pillars,
    }
}

/// The job of the resolved settings, with its environment resolved (errors name the flag).
fn job_from_settings(s: &TrainSettings) -> Result<(TrainJob, ResolvedEnv), JobError> {
    let spec = s.env.clone();
    let env = resolve(&spec)?;
    let spec = EnvSpec {
        map: spec.map.map(absolute_map),
        scenario: spec.scenario.as_deref().map(absolute),
        ..spec
    };
    let job = TrainJob {
        env: spec,
        dqn: s.trainer.clone(),
    };
    Ok((job, env))
}

/// The first flag or config key given with `--resume` that differs from the saved run.
fn check_resume(
    dir: &Path,
    f: &TrainFlags,
    s: &TrainSettings,
    saved: &TrainJob,
) -> Result<(), JobError> {
    let c = |given: String, was: String| Some(Contradiction { given, saved: was });
    let env = &saved.env;
    let saved_map = env.map.as_ref().map(map_text).unwrap_or_default();
    let given = &f.env;
    let mut found = None;
    if let Some(m) = &given.map
        && Some(absolute_map(m.clone())) != env.map
    {
        found = c(
            format!("⟨map⟩ {}", map_text(m)),
            format!("map = {saved_map}"),
        );
    }
    if found.is_none()
        && let Some(g) = given.global
        && g != env.global
    {
        found = c(format!("⟨global⟩ {g}"), format!("global = {}", env.global));
    }
    if found.is_none()
        && let Some(l) = given.local
        && l != env.local
    {
        found = c(format!("⟨local⟩ {l}"), format!("local = {}", env.local));
    }
    if found.is_none()
        && let Some(p) = given.preset
        && p != env.preset
    {
        found = c(format!("⟨preset⟩ {p}"), format!("preset = {}", env.preset));
    }
    if found.is_none()
        && let Some(p) = &given.scenario
    {
        // The scenarios are compared, not the files' names.
        let map = given.map.clone().map(absolute_map).or(env.map.clone());
        let given = EnvSpec {
            map: map.clone(),
            scenario: Some(absolute(p)),
            ..EnvSpec::default()
        };
        let was = EnvSpec {
            map,
            scenario: env.scenario.clone(),
            ..EnvSpec::default()
        };
        if resolve(&given)?.scenario != resolve(&was)?.scenario {
            found = c(
                format!("⟨scenario⟩ {}", p.display()),
                format!("its scenario in {}", dir.join(TRAIN_CONFIG_FILE).display()),
            );
        }
    }
    if found.is_none() {
        found = s.trainer_contradiction(&saved.dqn);
    }
    match found {
        Some(c) => Err(JobError::Input(format!("⟨resume⟩ {}: {c}", dir.display()))),
        None => Ok(()),
    }
}

/// Refuses a non-empty `--out` without `--force` (nothing is written yet).
fn check_out_dir(dir: &Path, force: bool) -> Result<(), JobError> {
    let non_empty = dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
    if non_empty && !force {
        return Err(JobError::Input(format!(
            "⟨out⟩ {}: exists and is not empty (pass ⟨force⟩ to write into it)",
            dir.display()
        )));
    }
    Ok(())
}

/// Creates `dir` and clears an old run's files from it, the trainer's (its checkpoint first)
/// before the job file: otherwise a later `--resume` could continue the old run under this
/// run's train.resolved.toml.
fn prepare_dir(dir: &Path) -> Result<(), JobError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| JobError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    crate::dqn::clear_run(dir)?;
    let p = dir.join(TRAIN_CONFIG_FILE);
    if p.exists() {
        std::fs::remove_file(&p)
            .map_err(|e| JobError::Failed(format!("cannot remove {}: {e}", p.display())))?;
    }
    Ok(())
}

/// Writes train.resolved.toml (atomically), with the `[provenance]` table when given.
fn write_job(dir: &Path, job: &TrainJob, provenance: Option<&toml::Table>) -> Result<(), JobError> {
    let failed =
        |e: toml::ser::Error| JobError::Failed(format!("serialising the training job: {e}"));
    let mut t = toml::Table::try_from(job).map_err(failed)?;
    if let Some(p) = provenance {
        t.insert(PROVENANCE.to_owned(), toml::Value::Table(p.clone()));
    }
    let text = toml::to_string(&t).map_err(failed)?;
    write_atomic(&dir.join(TRAIN_CONFIG_FILE), text.as_bytes())?;
    Ok(())
}

/// The job saved in `dir` (its `[provenance]` table is only a record, not read back).
fn read_job(dir: &Path) -> Result<TrainJob, JobError> {
    let path = dir.join(TRAIN_CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        JobError::Input(format!(
            "⟨resume⟩ {}: cannot read {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    let bad = |e: toml::de::Error| JobError::Input(format!("{}: {}", path.display(), e.message()));
    let mut table: toml::Table = text.parse().map_err(bad)?;
    table.remove(PROVENANCE);
    toml::Value::Table(table).try_into().map_err(bad)
}

/// The checkpoint `--resume` will continue: Some(transitions) if the run already finished.
fn saved_checkpoint(dir: &Path, job: &TrainJob) -> Result<Option<u64>, JobError> {
    let Some(saved) = crate::dqn::saved_checkpoint(job, dir)? else {
        return Err(JobError::Input(format!(
            "⟨resume⟩ {}: no checkpoint yet (the run ended before its first one); start it again with ⟨out⟩ {} ⟨force⟩",
            dir.display(),
            dir.display()
        )));
    };
    if !saved.same_run {
        return Err(JobError::Input(format!(
            "{}: belongs to another run than {} (its settings differ); start again with ⟨out⟩ {} ⟨force⟩",
            saved.file.display(),
            TRAIN_CONFIG_FILE,
            dir.display()
        )));
    }
    Ok(saved.finished.then_some(saved.timesteps))
}

#[cfg(test)]
mod tests {
    use super::*;
    use replan_pomdp::Preset;

    #[test]
    fn the_job_file_round_trips_and_keeps_its_layout() {
        let job = TrainJob {
            env: EnvSpec {
                map: Some(MapRef::Pillars(4)),
                preset: Preset::Fixed,
                ..EnvSpec::default()
            },
            dqn: DqnConfig {
                seed: 3,
                ..DqnConfig::default()
            },
        };
        let dir = tempfile::tempdir().unwrap();
        let prov =
            toml::Table::from_iter([("map".to_owned(), toml::Value::String("flag".to_owned()))]);
        write_job(dir.path(), &job, Some(&prov)).unwrap();
        let text = std::fs::read_to_string(dir.path().join(TRAIN_CONFIG_FILE)).unwrap();
        let t: toml::Table = text.parse().unwrap();
        assert_eq!(t["map"].as_str(), Some("4"), "{text}");
        assert_eq!(t["env"]["global"].as_str(), Some("dijkstra"), "{text}");
        assert_eq!(t["env"]["preset"].as_str(), Some("fixed"), "{text}");
        assert_eq!(t["provenance"]["map"].as_str(), Some("flag"), "{text}");
        assert_eq!(t["dqn"]["seed"].as_integer(), Some(3), "{text}");
        assert_eq!(read_job(dir.path()).unwrap(), job);
    }

    #[test]
    fn a_non_empty_out_needs_force() {
        let dir = tempfile::tempdir().unwrap();
        assert!(check_out_dir(&dir.path().join("new"), false).is_ok());
        std::fs::write(dir.path().join("x"), "").unwrap();
        let e = check_out_dir(dir.path(), false).unwrap_err().to_string();
        assert!(e.contains("exists and is not empty"), "{e}");
        assert!(check_out_dir(dir.path(), true).is_ok());
    }
}
