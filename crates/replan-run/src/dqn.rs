//! The DQN in the job runners: model files as policies, a sweep entry's trainer configuration,
//! and a training (or its resume) with its checkpoint and run files.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use replan_dqn::{
    DqnConfig, DqnError, DqnPolicy, META_FILE, MODEL_FILE, OPTIMIZER_FILE, REPLAY_FILE, ReplayKind,
    RunMeta, RunStatus, Trainer,
};
use replan_pomdp::ReplanPolicy;
use serde::Deserialize;

use crate::experiment::TrainSpec;
use crate::job::{BoxedFactory, ConfigFault, JobError, SavedCheckpoint, TrainReport, TrainRun};
use crate::threads::env_pool;

/// The trainer's progress file in a run's folder.
const PROGRESS_FILE: &str = "progress.csv";

/// `--allow-unfinished`: evaluate models whose training stopped before its budget. One switch
/// for the process (the binary sets it from its flag before any job runs), because every path
/// that opens a model (eval, sweeps, counterfactuals, imitation teachers) goes through
/// [`load_policy`].
static ALLOW_UNFINISHED: AtomicBool = AtomicBool::new(false);

/// Lets [`load_policy`] open models whose `checkpoint.json` says `"finished": false`.
pub fn allow_unfinished(allow: bool) {
    ALLOW_UNFINISHED.store(allow, Ordering::Relaxed);
}

/// A factory of the policy stored in `model` (our `model.safetensors` or an SB3 zip).
///
/// # Errors
/// [`JobError::Input`] naming the file when it does not load, or when its `checkpoint.json`
/// says the training did not finish (a killed or stopped run) and [`allow_unfinished`] is off.
pub fn load_policy(model: &Path) -> Result<BoxedFactory, JobError> {
    let policy = Arc::new(DqnPolicy::load(model).map_err(|e| JobError::Input(e.to_string()))?);
    if let Some(meta) = policy.meta()
        && !meta.finished
        && !ALLOW_UNFINISHED.load(Ordering::Relaxed)
    {
        let dir = model.parent().filter(|_| model.is_file()).unwrap_or(model);
        return Err(JobError::Input(format!(
            "{}: its training did not finish ({} of {} transitions; {} says \"finished\": \
             false): resume it with `replan train --resume {}`, or pass ⟨allow_unfinished⟩ to \
             evaluate it anyway",
            model.display(),
            meta.counters.num_timesteps,
            meta.config.total_timesteps,
            dir.join(META_FILE).display(),
            dir.display()
        )));
    }
    Ok(Box::new(move || {
        Box::new((*policy).clone()) as Box<dyn ReplanPolicy>
    }))
}

/// The DQN configuration of one training job of a sweep: the defaults, the entry's `dqn` table,
/// then its named fields, and the job's `seed`. `field` names the entry in messages.
///
/// # Errors
/// [`JobError::Input`] naming `field` when a setting is not allowed.
pub fn train_config(t: &TrainSpec, seed: u64, field: &str) -> Result<DqnConfig, JobError> {
    let mut dqn = match &t.dqn {
        Some(table) => DqnConfig::deserialize(toml::Value::Table(table.clone()))
            .map_err(|e| JobError::Input(format!("{field}: {}", e.message().trim())))?,
        None => DqnConfig::default(),
    };
    dqn.seed = seed;
    dqn.total_timesteps = t.timesteps;
    dqn.n_envs = t.envs;
    dqn.buffer_size = t.buffer;
    dqn.replay = ReplayKind::from_cli_name(t.replay.name())
        .ok_or_else(|| JobError::Input(format!("{field}: unknown replay")))?;
    dqn.validate()
        .map_err(|e| JobError::Input(format!("{field}: {e}")))?;
    Ok(dqn)
}

/// Range checks of a DQN configuration.
///
/// # Errors
/// The first setting that is not allowed.
pub fn check_train_config(c: &DqnConfig) -> Result<(), ConfigFault> {
    c.validate().map_err(|e| match e {
        DqnError::Config { field, detail } => ConfigFault {
            field: Some(field.to_owned()),
            detail,
        },
        e => ConfigFault {
            field: None,
            detail: e.to_string(),
        },
    })
}

/// The checkpoint in `dir` a resume of `job` would continue (`None`: there is none).
///
/// # Errors
/// [`JobError::Input`] when the checkpoint does not read.
pub fn saved_checkpoint(
    job: &crate::job::TrainJob,
    dir: &Path,
) -> Result<Option<SavedCheckpoint>, JobError> {
    let path = dir.join(META_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let meta = replan_dqn::read_meta(&path).map_err(|e| JobError::Input(e.to_string()))?;
    Ok(Some(SavedCheckpoint {
        same_run: meta.config == job.dqn
            && meta.meta.global_planner == job.env.global.to_string()
            && meta.meta.local_planner == job.env.local.to_string(),
        finished: meta.finished,
        timesteps: meta.counters.num_timesteps,
        file: path,
    }))
}

/// The configuration as the training cache keys it: `threads` and `learner` cannot change a
/// model (the learner kernels are bit-identical, `replan-dqn` tests), so they do not split it.
///
/// # Errors
/// A configuration that does not serialise.
pub fn cache_config(c: &DqnConfig) -> Result<serde_json::Value, serde_json::Error> {
    let mut v = serde_json::to_value(c)?;
    if let serde_json::Value::Object(fields) = &mut v {
        fields.remove("threads");
        fields.remove("learner");
    }
    Ok(v)
}

/// The files of a finished run that the training cache keeps and copies back (besides
/// `train.resolved.toml`, which the runner writes itself).
pub fn run_files() -> Vec<&'static str> {
    vec![MODEL_FILE, META_FILE, PROGRESS_FILE]
}

/// Removes an old run's files from `dir`, the checkpoint first, then stale resume states.
///
/// # Errors
/// A file that cannot be removed.
pub fn clear_run(dir: &Path) -> Result<(), JobError> {
    for f in [
        META_FILE,
        OPTIMIZER_FILE,
        REPLAY_FILE,
        MODEL_FILE,
        PROGRESS_FILE,
    ] {
        let p = dir.join(f);
        if p.exists() {
            std::fs::remove_file(&p)
                .map_err(|e| JobError::Failed(format!("cannot remove {}: {e}", p.display())))?;
        }
    }
    replan_dqn::remove_stale_states(dir, None).map_err(|e| JobError::Failed(chain(&e)))
}

/// An error with its causes on one line, as the binary shows them.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// Trains `run.job` into `run.dir` (or resumes it there), leaving [`MODEL_FILE`]; environments
/// on their own pool, progress through `run.progress`.
///
/// # Errors
/// Bad input (a saved state that does not load) or a failure while training.
pub fn train(run: &TrainRun<'_>) -> Result<TrainReport, JobError> {
    let failed = |e: &dyn std::error::Error| JobError::Failed(chain(e));
    let factory = {
        let env = run.env.clone();
        move |_k: usize| {
            env.build()
                .unwrap_or_else(|e| unreachable!("validated by the probe: {e}"))
        }
    };
    let dqn = &run.job.dqn;
    let pool = env_pool(run.threads.or(Some(dqn.n_envs.min(num_cores()))))?;
    let mut trainer = if run.resume {
        Trainer::resume(run.dir, factory, &pool).map_err(|e| JobError::Input(e.to_string()))?
    } else {
        let meta = RunMeta {
            obs_layout: replan_pomdp::observation::LAYOUT.to_owned(),
            global_planner: run.job.env.global.to_string(),
            local_planner: run.job.env.local.to_string(),
            map: run.env.label.clone(),
        };
        Trainer::new(dqn.clone(), factory, &pool, meta, Some(run.dir)).map_err(|e| failed(&e))?
    };
    // A training of its own draws a bar; in a sweep it only advances the sweep's one bar.
    let progress = run.progress;
    if run.own_bar {
        progress.begin(dqn.total_timesteps, &format!("train map {}", run.env.label));
    }
    let t0 = Instant::now();
    let mut reported = trainer.counters().num_timesteps;
    progress.advance(if run.own_bar { reported } else { 0 });
    let mut on_step = |p: &replan_dqn::ProgressInfo| {
        progress.advance(p.total_timesteps.saturating_sub(reported));
        reported = p.total_timesteps;
        if let (true, Some(sr)) = (run.own_bar, p.success_rate) {
            progress.message(&format!(
                "success {:.0} %  eps {:.2}",
                sr * 100.0,
                p.exploration_rate
            ));
        }
    };
    let status = trainer
        .run(
            &pool,
            replan_dqn::RunControl {
                stop: run.stop.clone(),
                on_step: Some(&mut on_step),
                checkpoint_every: run.checkpoint_every,
            },
        )
        .map_err(|e| failed(&e))?;
    if run.own_bar {
        progress.end();
    }
    let c = trainer.counters();
    Ok(TrainReport {
        finished: matches!(status, RunStatus::Finished),
        timesteps: c.num_timesteps,
        episodes: c.episodes,
        updates: c.n_updates,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

fn num_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
