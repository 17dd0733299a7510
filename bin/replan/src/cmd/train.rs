//! `replan train`: the DQN replanner on one map and planner pair. Periodic checkpoints; SIGINT
//! or SIGTERM checkpoint and stop (exit 130 / 143); `--resume` continues the run exactly.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use nav_world::StaticLayer;
use replan_dqn::{
    DqnConfig, META_FILE, MODEL_FILE, OPTIMIZER_FILE, REPLAY_FILE, RunMeta, RunStatus, Trainer,
};
use replan_pomdp::{EnvSpec, Fidelity, Preset, ReplanEnv, map_ref_from_arg};

use super::Common;
use super::plan::preset;
use super::threads::env_pool;
use super::train_settings::{Contradiction, TrainFlags, TrainSettings};
use crate::failure::{Stopped, bad_input};
use crate::maps::{resolve_env, resolve_map, scenario_for};
use crate::output::{print_text, progress};
use crate::signals::StopSignals;

/// Written next to the model: everything needed to rebuild the environments on `--resume`,
/// and (from `replan train`) a `[provenance]` table: default, file or flag for every value.
pub const TRAIN_CONFIG_FILE: &str = "train.resolved.toml";
/// Key of the provenance table in train.resolved.toml.
const PROVENANCE: &str = "provenance";
/// Default `--checkpoint-every`: a kill loses at most 10 % of the paper's 100k-transition run.
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 10_000;

/// Values not given come from `--config`, else from the built-in defaults shown.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML [default: 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner: dwa or mpc [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// Environment transitions to collect (POMDP steps over all environments); the config
    /// file's total_timesteps [default: 100000].
    #[arg(long)]
    pub timesteps: Option<u64>,
    /// Run seed (weights, exploration, replay sampling, episode seeds); the config file's
    /// seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Parallel environments; the config file's n_envs [default: 20].
    #[arg(long)]
    pub envs: Option<usize>,
    /// Replay: per-q (the paper's), per-td or uniform; the config file's replay [default: per-q].
    #[arg(long)]
    pub replay: Option<String>,
    /// Replay capacity in transitions (the shipped models used 800000); the config file's
    /// buffer_size [default: 100000].
    #[arg(long)]
    pub buffer: Option<usize>,
    /// A DqnConfig TOML: its keys replace the defaults, the flags given replace its keys.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// A scenario TOML [default: the map's built-in scenario].
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Output folder: model.safetensors, checkpoint.json, progress.csv, train.resolved.toml.
    #[arg(long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Write into an existing output folder (the old run there is cleared first).
    #[arg(long)]
    pub force: bool,
    /// Continue the stopped or killed run in this folder from its last checkpoint; flags
    /// that are given must agree with the saved run.
    #[arg(long, conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
    /// Write a resumable checkpoint every this many transitions (0: only when stopped).
    #[arg(long, default_value_t = DEFAULT_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
}

impl TrainArgs {
    fn flags(&self) -> TrainFlags {
        TrainFlags {
            map: self.map.clone(),
            global: self.global.clone(),
            local: self.local.clone(),
            preset: self.preset.clone(),
            scenario: self.scenario.clone(),
            seed: self.seed,
            timesteps: self.timesteps,
            envs: self.envs,
            buffer: self.buffer,
            replay: self.replay.clone(),
            config: self.config.clone(),
        }
    }
}

/// A training job, as the CLI or a sweep describes it (the library's, with the DQN settings).
pub type TrainJob = replan_eval::TrainJob<DqnConfig>;
pub use replan_eval::TrainReport;

/// Run-time options of a training (none of them changes its result).
#[derive(Debug, Clone, Default)]
pub struct TrainOptions {
    /// Set by a signal: checkpoint and stop at the next vector step.
    pub stop: Option<Arc<AtomicBool>>,
    /// Transitions between periodic resumable checkpoints (None or 0: none).
    pub checkpoint_every: Option<u64>,
    /// The `[provenance]` table written into train.resolved.toml.
    pub provenance: Option<toml::Table>,
}

pub fn run(a: TrainArgs, common: &Common) -> Result<()> {
    // first, so that a signal at any later point is seen as a stop request
    let signals = StopSignals::install()?;
    let flags = a.flags();
    let settings = TrainSettings::resolve(&flags).map_err(bad_input)?;
    let (job, dir, provenance, resume) = match &a.resume {
        Some(dir) => {
            let (job, provenance) = read_job(dir)?;
            check_resume(dir, &flags, &settings, &job)?;
            (job, dir.clone(), provenance, true)
        }
        None => {
            settings.validate().map_err(bad_input)?;
            let job = job_from_settings(&settings)?;
            let dir = a.out.clone().ok_or_else(|| bad_input("--out: required"))?;
            check_out_dir(&dir, a.force)?;
            (job, dir, settings.provenance(), false)
        }
    };
    let envs = probe(&job)?;
    if resume {
        if let Some(done) = saved_checkpoint(&dir, &job)? {
            return print_text(&format!(
                "training already finished: {done} transitions; model in {}",
                dir.join(MODEL_FILE).display()
            ));
        }
    } else {
        prepare_dir(&dir)?;
    }
    let opts = TrainOptions {
        stop: Some(signals.flag()),
        checkpoint_every: Some(a.checkpoint_every),
        provenance: Some(provenance),
    };
    let report = train_probed(&job, &envs, &dir, resume, common, opts)?;
    let status = if report.finished {
        "finished"
    } else {
        "stopped (resume with --resume)"
    };
    print_text(&format!(
        "training {status}: {} transitions, {} episodes, {} updates in {:.1} s ({:.0} transitions/s); model in {}",
        report.timesteps,
        report.episodes,
        report.updates,
        report.wall_s,
        report.timesteps as f64 / report.wall_s.max(1e-9),
        dir.join(MODEL_FILE).display()
    ))?;
    if report.finished {
        return Ok(());
    }
    let (name, code) = signals.seen();
    Err(anyhow::Error::new(Stopped {
        code,
        message: format!(
            "training stopped by {name} at {} transitions, checkpoint saved; continue with: replan train --resume {}",
            report.timesteps,
            dir.display()
        ),
    }))
}

fn job_from_settings(s: &TrainSettings) -> Result<TrainJob> {
    let spec = EnvSpec {
        map: Some(map_ref_from_arg(&s.map.value)),
        scenario: s.scenario.value.clone(),
        global: super::global_kind(&s.global.value)?,
        local: super::local_kind(&s.local.value)?,
        preset: s
            .preset
            .value
            .parse::<Preset>()
            .map_err(|e| bad_input(format!("--preset: {e}")))?,
        ..EnvSpec::default()
    };
    let env = resolve_env(&spec)?;
    Ok(TrainJob {
        map: s.map.value.clone(),
        scenario: env.scenario,
        env: env.config,
        dqn: s.dqn.clone(),
    })
}

/// The first flag or config key given with `--resume` that differs from the saved run.
fn check_resume(dir: &Path, f: &TrainFlags, s: &TrainSettings, saved: &TrainJob) -> Result<()> {
    let c = |given: String, was: String| Some(Contradiction { given, saved: was });
    let preset_name = |fid: &Fidelity| {
        ["original", "fixed"]
            .into_iter()
            .find(|n| Fidelity::preset(n).as_ref() == Some(fid))
            .unwrap_or("custom")
    };
    let mut found = None;
    if let Some(m) = &f.map
        && *m != saved.map
    {
        found = c(format!("--map {m}"), format!("map = {}", saved.map));
    }
    if found.is_none()
        && let Some(g) = &f.global
        && super::global_kind(g)? != saved.env.global
    {
        found = c(
            format!("--global {g}"),
            format!("global = {}", saved.env.global),
        );
    }
    if found.is_none()
        && let Some(l) = &f.local
        && super::local_kind(l)? != saved.env.local
    {
        found = c(
            format!("--local {l}"),
            format!("local = {}", saved.env.local),
        );
    }
    if found.is_none()
        && let Some(p) = &f.preset
        && preset(p)? != saved.env.fidelity
    {
        let was = preset_name(&saved.env.fidelity);
        found = c(format!("--preset {p}"), format!("preset = {was}"));
    }
    if found.is_none()
        && let Some(p) = &f.scenario
    {
        let map = resolve_map(f.map.as_deref().unwrap_or(&saved.map))?;
        if scenario_for(&map, Some(p))? != saved.scenario {
            found = c(
                format!("--scenario {}", p.display()),
                format!("its scenario in {}", dir.join(TRAIN_CONFIG_FILE).display()),
            );
        }
    }
    if found.is_none() {
        found = s.dqn_contradiction(&saved.dqn);
    }
    match found {
        Some(c) => Err(bad_input(format!("--resume {}: {c}", dir.display()))),
        None => Ok(()),
    }
}

/// Refuses a non-empty `--out` without `--force` (nothing is written yet).
fn check_out_dir(dir: &Path, force: bool) -> Result<()> {
    let non_empty = dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
    if non_empty && !force {
        return Err(bad_input(format!(
            "--out {}: exists and is not empty (pass --force to write into it)",
            dir.display()
        )));
    }
    Ok(())
}

/// Creates `dir` and clears an old run's files from it, the checkpoint first: otherwise a
/// later `--resume` could continue the old run under this run's train.resolved.toml.
fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for f in [
        META_FILE,
        OPTIMIZER_FILE,
        REPLAY_FILE,
        MODEL_FILE,
        "progress.csv",
        TRAIN_CONFIG_FILE,
    ] {
        let p = dir.join(f);
        if p.exists() {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    replan_dqn::remove_stale_states(dir, None).map_err(anyhow::Error::new)
}

fn read_job(dir: &Path) -> Result<(TrainJob, toml::Table)> {
    let path = dir.join(TRAIN_CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad_input(format!(
            "--resume {}: cannot read {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    let bad = |e: toml::de::Error| bad_input(format!("{}: {}", path.display(), e.message()));
    let mut table: toml::Table = text.parse().map_err(bad)?;
    let provenance = match table.remove(PROVENANCE) {
        Some(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    let job = toml::Value::Table(table).try_into().map_err(bad)?;
    Ok((job, provenance))
}

/// The checkpoint `--resume` will continue: Some(transitions) if the run already finished.
fn saved_checkpoint(dir: &Path, job: &TrainJob) -> Result<Option<u64>> {
    let path = dir.join(META_FILE);
    if !path.exists() {
        return Err(bad_input(format!(
            "--resume {}: no checkpoint yet (the run ended before its first one); start it again with --out {} --force",
            dir.display(),
            dir.display()
        )));
    }
    let meta = replan_dqn::read_meta(&path).map_err(bad_input)?;
    if meta.config != job.dqn
        || meta.meta.global_planner != job.env.global.to_string()
        || meta.meta.local_planner != job.env.local.to_string()
    {
        return Err(bad_input(format!(
            "{}: belongs to another run than {} (its settings differ); start again with --out {} --force",
            path.display(),
            TRAIN_CONFIG_FILE,
            dir.display()
        )));
    }
    Ok(meta.finished.then_some(meta.counters.num_timesteps))
}

/// The map layer of a job whose environments were built and reset once.
pub struct ProbedEnvs {
    label: String,
    layer: Arc<StaticLayer>,
}

/// Builds and resets one environment so that errors surface before anything is written.
pub fn probe(job: &TrainJob) -> Result<ProbedEnvs> {
    let map = resolve_map(&job.map)?;
    let layer = map.layer();
    let mut probe =
        ReplanEnv::new(job.env.clone(), &job.scenario, layer.clone()).map_err(bad_input)?;
    probe.try_reset(0).map_err(bad_input)?;
    Ok(ProbedEnvs {
        label: map.label,
        layer,
    })
}

/// Trains `job` into `dir` (or resumes it). Used by sweeps (no periodic checkpoints).
pub fn train(
    job: &TrainJob,
    dir: &Path,
    resume: bool,
    common: &Common,
    stop: Option<Arc<AtomicBool>>,
) -> Result<TrainReport> {
    let envs = probe(job)?;
    let opts = TrainOptions {
        stop,
        ..TrainOptions::default()
    };
    train_probed(job, &envs, dir, resume, common, opts)
}

/// Trains (or resumes) `job` into `dir` with environments checked by [`probe`].
pub fn train_probed(
    job: &TrainJob,
    envs: &ProbedEnvs,
    dir: &Path,
    resume: bool,
    common: &Common,
    opts: TrainOptions,
) -> Result<TrainReport> {
    let factory = {
        let (env, scenario, layer) = (job.env.clone(), job.scenario.clone(), envs.layer.clone());
        move |_k: usize| {
            ReplanEnv::new(env.clone(), &scenario, layer.clone())
                .unwrap_or_else(|e| unreachable!("validated by the probe: {e}"))
        }
    };
    let pool = env_pool(common.threads.or(Some(job.dqn.n_envs.min(num_cores()))))?;
    let mut trainer = if resume {
        Trainer::resume(dir, factory, &pool).map_err(bad_input)?
    } else {
        let text = match &opts.provenance {
            None => toml::to_string(job),
            Some(p) => {
                let mut t = toml::Table::try_from(job).context("serialising the training job")?;
                t.insert(PROVENANCE.to_owned(), toml::Value::Table(p.clone()));
                toml::to_string(&t)
            }
        }
        .context("serialising the training job")?;
        replan_eval::write_atomic(&dir.join(TRAIN_CONFIG_FILE), text.as_bytes())?;
        let meta = RunMeta {
            obs_layout: replan_pomdp::observation::LAYOUT.to_owned(),
            global_planner: job.env.global.to_string(),
            local_planner: job.env.local.to_string(),
            map: envs.label.clone(),
        };
        Trainer::new(job.dqn.clone(), factory, &pool, meta, Some(dir))?
    };
    let target = job.dqn.total_timesteps;
    let bar = progress(target, &format!("train map {}", envs.label), common.quiet);
    let t0 = Instant::now();
    let mut on_step = |p: &replan_dqn::ProgressInfo| {
        bar.set_position(p.total_timesteps);
        if let Some(sr) = p.success_rate {
            bar.set_message(format!(
                "success {:.0} %  eps {:.2}",
                sr * 100.0,
                p.exploration_rate
            ));
        }
    };
    let status = trainer.run(
        &pool,
        replan_dqn::RunControl {
            stop: opts.stop,
            on_step: Some(&mut on_step),
            checkpoint_every: opts.checkpoint_every,
        },
    )?;
    bar.finish_and_clear();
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
