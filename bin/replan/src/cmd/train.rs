//! `replan train`: the DQN replanner on one map and planner pair; resumable after Ctrl-C.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use replan_dqn::{DqnConfig, ReplayKind, RunStatus, Trainer};
use replan_pomdp::{EnvConfig, ReplanEnv};

use super::Common;
use super::plan::preset;
use super::threads::env_pool;
use crate::failure::bad_input;
use crate::maps::{resolve_map, scenario_for};
use crate::output::{print_text, progress};

/// Written next to the model: everything needed to rebuild the environments on `--resume`.
pub const TRAIN_CONFIG_FILE: &str = "train.resolved.toml";

#[derive(Debug, Args)]
pub struct TrainArgs {
    /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML.
    #[arg(long, default_value = "16")]
    pub map: String,
    #[arg(long = "global", default_value = "dijkstra")]
    pub global: String,
    #[arg(long = "local", default_value = "dwa")]
    pub local: String,
    /// Environment transitions to collect (POMDP steps over all environments).
    #[arg(long, default_value_t = 100_000)]
    pub timesteps: u64,
    /// Run seed (weights, exploration, replay sampling, episode seeds).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Parallel environments.
    #[arg(long, default_value_t = 20)]
    pub envs: usize,
    /// Replay: per-q (the paper's), per-td or uniform.
    #[arg(long, default_value = "per-q")]
    pub replay: String,
    /// Replay capacity in transitions (the shipped models used 800000).
    #[arg(long, default_value_t = 100_000)]
    pub buffer: usize,
    /// A DqnConfig TOML overriding the defaults (the flags above still apply on top).
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    #[arg(long, default_value = "original")]
    pub preset: String,
    /// Output folder: model.safetensors, checkpoint.json, progress.csv.
    #[arg(long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Write into an existing output folder.
    #[arg(long)]
    pub force: bool,
    /// Continue the interrupted run in this folder.
    #[arg(long, conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
}

/// A training job, as the CLI or a sweep describes it (the library's, with the DQN settings).
pub type TrainJob = replan_eval::TrainJob<DqnConfig>;
pub use replan_eval::TrainReport;

pub fn run(a: TrainArgs, common: &Common) -> Result<()> {
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C while saving falls through to the default handler's exit.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let (job, dir, resume) = match &a.resume {
        Some(dir) => (read_job(dir)?, dir.clone(), true),
        None => {
            let job = job_from_args(&a)?;
            let dir = a.out.clone().ok_or_else(|| bad_input("--out: required"))?;
            prepare_dir(&dir, a.force)?;
            (job, dir, false)
        }
    };
    let report = train(&job, &dir, resume, common, Some(stop))?;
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
        dir.join("model.safetensors").display()
    ))
}

fn job_from_args(a: &TrainArgs) -> Result<TrainJob> {
    let map = resolve_map(&a.map)?;
    let scenario = scenario_for(&map, a.scenario.as_ref())?;
    let global = super::global_kind(&a.global)?;
    let local = super::local_kind(&a.local)?;
    let env = EnvConfig {
        global,
        local,
        fidelity: preset(&a.preset)?,
        ..EnvConfig::default()
    };
    let mut dqn = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| bad_input(format!("--config {}: {e}", p.display())))?;
            toml::from_str::<DqnConfig>(&text)
                .map_err(|e| bad_input(format!("{}: {}", p.display(), e.message())))?
        }
        None => DqnConfig::default(),
    };
    dqn.seed = a.seed;
    dqn.total_timesteps = a.timesteps;
    dqn.n_envs = a.envs;
    dqn.buffer_size = a.buffer;
    dqn.replay = ReplayKind::from_cli_name(&a.replay).ok_or_else(|| {
        bad_input(format!(
            "--replay {}: expected per-q, per-td or uniform",
            a.replay
        ))
    })?;
    dqn.validate().map_err(bad_input)?;
    Ok(TrainJob {
        map: a.map.clone(),
        scenario,
        env,
        dqn,
    })
}

fn prepare_dir(dir: &Path, force: bool) -> Result<()> {
    if dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
        && !force
    {
        return Err(bad_input(format!(
            "--out {}: exists and is not empty (pass --force to write into it)",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))
}

fn read_job(dir: &Path) -> Result<TrainJob> {
    let path = dir.join(TRAIN_CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad_input(format!(
            "--resume {}: cannot read {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    toml::from_str(&text).map_err(|e| bad_input(format!("{}: {}", path.display(), e.message())))
}

/// Trains `job` into `dir` (or resumes it). Used by `replan train` and by sweeps.
pub fn train(
    job: &TrainJob,
    dir: &Path,
    resume: bool,
    common: &Common,
    stop: Option<Arc<AtomicBool>>,
) -> Result<TrainReport> {
    let map = resolve_map(&job.map)?;
    let layer = map.layer();
    // Probe once so that the factory below cannot fail.
    let mut probe =
        ReplanEnv::new(job.env.clone(), &job.scenario, layer.clone()).map_err(bad_input)?;
    probe.try_reset(0).map_err(bad_input)?;
    drop(probe);
    let factory = {
        let (env, scenario, layer) = (job.env.clone(), job.scenario.clone(), layer.clone());
        move |_k: usize| {
            ReplanEnv::new(env.clone(), &scenario, layer.clone())
                .unwrap_or_else(|e| unreachable!("validated by the probe: {e}"))
        }
    };
    let pool = env_pool(common.threads.or(Some(job.dqn.n_envs.min(num_cores()))))?;
    let mut trainer = if resume {
        Trainer::resume(dir, factory, &pool).map_err(bad_input)?
    } else {
        let text = toml::to_string(job).context("serialising the training job")?;
        replan_eval::write_atomic(&dir.join(TRAIN_CONFIG_FILE), text.as_bytes())?;
        let meta = replan_dqn::checkpoint::RunMeta {
            obs_layout: replan_pomdp::observation::LAYOUT.to_owned(),
            global_planner: job.env.global.to_string(),
            local_planner: job.env.local.to_string(),
            map: map.label.clone(),
        };
        Trainer::new(job.dqn.clone(), factory, &pool, meta, Some(dir))?
    };
    let target = job.dqn.total_timesteps;
    let bar = progress(target, &format!("train map {}", map.label), common.quiet);
    let t0 = Instant::now();
    let mut on_step = |p: &replan_dqn::progress::ProgressInfo| {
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
            stop,
            on_step: Some(&mut on_step),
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
