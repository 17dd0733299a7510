//! `replan sweep`: run an experiment's job list (or one shard of it) into `runs/NAME/jobs/`,
//! skipping jobs that are already done. See `replan_eval::sweep` for the folder layout, the done
//! markers and the shard rule.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_dqn::{DqnConfig, ReplayKind};
use replan_eval::experiment::{
    EvalJobSpec, Experiment, Job, JobKind, MapSpec, PolicySpec, TrainJobSpec,
};
use replan_eval::sweep::{Commit, Shard, SweepDir, merge, plan_shard};
use replan_eval::{
    Cell, EpisodeRecord, ResultsDir, SummaryOptions, TABLE_MD_FILE, TABLE_TEX_FILE, Table,
    TableFormat, TimingRecord, run_cell, summarise_with, write_atomic,
};
use replan_pomdp::EnvConfig;

use super::Common;
use super::plan::preset;
use super::threads::env_pool;
use super::train::{TrainJob, train};
use crate::failure::bad_input;
use crate::maps::{ResolvedMap, resolve_map, scenario_for};
use crate::output::{print_text, progress};
use crate::policies::{Factory, policy_factory};

/// Name of the model file a training job leaves in its folder.
const MODEL_FILE: &str = "model.safetensors";

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The experiment TOML (maps, planner pairs, strategies, episodes, seeds).
    #[arg(long)]
    pub experiment: PathBuf,
    /// Output folder (default runs/NAME, the experiment's name); shards of one sweep share it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Evaluation episodes per cell, overriding the experiment's `episodes`.
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Run only shard K of N (1-based). Default: SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT
    /// when set, else everything.
    #[arg(long)]
    pub shard: Option<String>,
    /// The shared data folder that `${SHARED}` in model paths stands for (default: $REPLAN_SHARED).
    #[arg(long)]
    pub shared: Option<PathBuf>,
    /// Transitions of every training, overriding the experiment (for smoke tests).
    #[arg(long)]
    pub train_timesteps: Option<u64>,
}

pub fn run(a: SweepArgs, common: &Common) -> Result<()> {
    let mut exp = Experiment::load(&a.experiment).map_err(bad_input)?;
    if let Some(n) = a.episodes {
        if n == 0 {
            return Err(bad_input("--episodes: expected at least 1"));
        }
        exp.set_episodes(n);
    }
    if let Some(t) = a.train_timesteps {
        if t == 0 {
            return Err(bad_input("--train-timesteps: expected at least 1"));
        }
        exp.set_train_timesteps(t);
    }
    // Relative to where the user stands, not to the experiment's folder.
    let shared = a
        .shared
        .clone()
        .or_else(|| std::env::var_os("REPLAN_SHARED").map(PathBuf::from))
        .map(|p| std::path::absolute(&p).unwrap_or(p));
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(|e| bad_input(format!("--shard: {e}")))?,
        None => {
            let var = |k: &str| std::env::var(k).ok();
            Shard::from_slurm(
                var("SLURM_ARRAY_TASK_ID").as_deref(),
                var("SLURM_ARRAY_TASK_COUNT").as_deref(),
                var("SLURM_ARRAY_TASK_MIN").as_deref(),
            )
            .map_err(bad_input)?
            .unwrap_or(Shard::ALL)
        }
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&exp.file.name));
    let probe = SweepDir::at(&out);
    probe.check(&exp).map_err(bad_input)?;
    let jobs = exp.jobs();
    let plan = plan_shard(&jobs, shard, &|j| probe.is_done(j)).map_err(bad_input)?;
    // Resolve every input before writing anything, so a bad path fails before hours of work
    // and leaves no folder behind.
    let mut prepared = Vec::with_capacity(plan.run.len());
    for &i in &plan.run {
        prepared.push(prepare(&exp, &jobs[i], shared.as_deref())?);
    }
    let dir = SweepDir::create(&out, &exp).map_err(bad_input)?;
    let pool = env_pool(common.threads)?;
    print_text(&format!(
        "sweep {} (shard {}/{}): {} jobs to run, {} already done; results in {}",
        exp.file.name,
        shard.k,
        shard.n,
        plan.run.len(),
        plan.skipped,
        out.display()
    ))?;
    let t_all = Instant::now();
    for (step, (&i, work)) in plan.run.iter().zip(prepared).enumerate() {
        let job = &jobs[i];
        let t0 = Instant::now();
        let partial = dir.begin(job).map_err(anyhow::Error::new)?;
        let what = match work {
            Work::Train(tj) => {
                let report = train(&tj, partial.path(), false, common, None)?;
                if !report.finished {
                    anyhow::bail!("training job {} stopped before its end", job.id);
                }
                format!("{} transitions", report.timesteps)
            }
            Work::Eval(ev) => {
                let n = run_eval(&ev, &dir, partial.path(), &pool, common)?;
                format!("{n} episodes")
            }
        };
        let note = match partial.commit().map_err(anyhow::Error::new)? {
            Commit::Done => "",
            Commit::AlreadyDone => " (another process finished it first)",
        };
        print_text(&format!(
            "[{}/{}] {}: {what} in {:.1} s{note}",
            step + 1,
            plan.run.len(),
            job.id,
            t0.elapsed().as_secs_f64()
        ))?;
    }
    let merged = merge(&dir, &exp).map_err(bad_input)?;
    if merged.missing.is_empty() {
        let order = SummaryOptions {
            strategy_order: merged.strategy_order,
            ..SummaryOptions::default()
        };
        let table = Table::new(&summarise_with(&merged.records, &order));
        let md = table.to_string_in(TableFormat::Markdown);
        write_atomic(&out.join(TABLE_MD_FILE), md.as_bytes())?;
        write_atomic(
            &out.join(TABLE_TEX_FILE),
            table.to_string_in(TableFormat::Latex).as_bytes(),
        )?;
        print_text(&md)?;
        print_text(&format!(
            "all jobs done in {:.1} s; tables in {}",
            t_all.elapsed().as_secs_f64(),
            out.display()
        ))
    } else {
        print_text(&format!(
            "shard {}/{} done in {:.1} s; {} evaluation jobs of other shards still missing; merge with `replan table {}`",
            shard.k,
            shard.n,
            t_all.elapsed().as_secs_f64(),
            merged.missing.len(),
            out.display()
        ))
    }
}

/// A job with its inputs resolved.
enum Work {
    Train(TrainJob),
    Eval(EvalWork),
}

struct EvalWork {
    spec: EvalJobSpec,
    job: Job,
    map: ResolvedMap,
    env: EnvConfig,
    /// `None` for a model trained in the sweep: loaded when the job runs, after its training.
    factory: Option<Factory>,
}

fn prepare(exp: &Experiment, job: &Job, shared: Option<&Path>) -> Result<Work> {
    match &job.kind {
        JobKind::Train(t) => Ok(Work::Train(train_job(exp, t, &job.id)?)),
        JobKind::Eval(e) => {
            let map = map_of(exp, &e.map)?;
            let env = EnvConfig {
                rng: e.rng,
                ..env_config(&e.global, &e.local, &e.preset)?
            };
            let factory = match &e.policy {
                PolicySpec::Rule(name) => Some(policy_factory(&exp.resolve_strategy(name), None)?),
                PolicySpec::Model(written) => {
                    let path = exp.resolve_path(written, shared).map_err(bad_input)?;
                    if !path.is_file() {
                        return Err(bad_input(format!(
                            "{}: {}: model {} not found",
                            exp.path.display(),
                            exp.model_field(written),
                            path.display()
                        )));
                    }
                    Some(policy_factory("dqn", Some(&path))?)
                }
                PolicySpec::Trained(_) => None,
            };
            Ok(Work::Eval(EvalWork {
                spec: e.clone(),
                job: job.clone(),
                map,
                env,
                factory,
            }))
        }
    }
}

fn map_of(exp: &Experiment, spec: &MapSpec) -> Result<ResolvedMap> {
    let arg = match spec {
        MapSpec::Pillars(n) => n.to_string(),
        MapSpec::Path(p) => exp.map_path(p).to_string_lossy().into_owned(),
    };
    let mut map = resolve_map(&arg)?;
    map.label = spec.label();
    Ok(map)
}

fn env_config(global: &str, local: &str, preset_name: &str) -> Result<EnvConfig> {
    let global: GlobalPlannerKind = global
        .parse()
        .map_err(|e| bad_input(format!("planner: {e}")))?;
    let local: LocalPlannerKind = local
        .parse()
        .map_err(|e| bad_input(format!("planner: {e}")))?;
    Ok(EnvConfig {
        global,
        local,
        fidelity: preset(preset_name)?,
        ..EnvConfig::default()
    })
}

/// The trainer's job: DqnConfig defaults, the entry's `dqn` table, then its named fields.
fn train_job(exp: &Experiment, t: &TrainJobSpec, id: &str) -> Result<TrainJob> {
    let map = map_of(exp, &t.map)?;
    let scenario = scenario_for(&map, None)?;
    let env = env_config(&t.global, &t.local, &t.preset)?;
    let field = || {
        format!(
            "{}: {}.dqn (job {id})",
            exp.path.display(),
            exp.train_field(&t.train)
        )
    };
    let mut dqn = match &t.train.dqn {
        Some(table) => {
            let text = toml::to_string(table).context("serialising train.dqn")?;
            toml::from_str::<DqnConfig>(&text)
                .map_err(|e| bad_input(format!("{}: {}", field(), e.message().trim())))?
        }
        None => DqnConfig::default(),
    };
    dqn.seed = t.seed;
    dqn.total_timesteps = t.train.timesteps;
    dqn.n_envs = t.train.envs;
    dqn.buffer_size = t.train.buffer;
    dqn.replay = ReplayKind::from_cli_name(t.train.replay.name())
        .ok_or_else(|| bad_input(format!("{}: unknown replay", field())))?;
    dqn.validate()
        .map_err(|e| bad_input(format!("{}: {e}", field())))?;
    let map_arg = match &t.map {
        MapSpec::Pillars(n) => n.to_string(),
        MapSpec::Path(p) => exp.map_path(p).to_string_lossy().into_owned(),
    };
    Ok(TrainJob {
        map: map_arg,
        scenario,
        env,
        dqn,
    })
}

fn run_eval(
    w: &EvalWork,
    dir: &SweepDir,
    out: &Path,
    pool: &rayon::ThreadPool,
    common: &Common,
) -> Result<u64> {
    let scenario = scenario_for(&w.map, None)?;
    let trained;
    let factory = match (&w.factory, &w.spec.policy) {
        (Some(f), _) => f,
        (None, PolicySpec::Trained(train_id)) => {
            // Its training job ran earlier in this shard, or in an earlier run.
            trained = policy_factory("dqn", Some(&dir.job_dir(train_id).join(MODEL_FILE)))?;
            &trained
        }
        (None, _) => anyhow::bail!("job {}: no policy", w.job.id),
    };
    let seeds = w.spec.seeds();
    let cell = Cell {
        map_label: w.map.label.clone(),
        scenario: &scenario,
        layer: w.map.layer(),
        env: w.env.clone(),
        strategy: w.spec.strategy.clone(),
    };
    let bar = progress(seeds.len() as u64, &w.job.id, common.quiet);
    let runs = run_cell(&cell, factory.as_ref(), &seeds, pool, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let (records, timings): (Vec<EpisodeRecord>, Vec<TimingRecord>) =
        runs.into_iter().map(|r| (r.record, r.timing)).unzip();
    let rd = ResultsDir::create(out, true)?;
    rd.write_config(&w.job)?;
    let order = SummaryOptions {
        strategy_order: vec![w.spec.strategy.clone()],
        ..SummaryOptions::default()
    };
    rd.write_run(&records, &order)?;
    rd.write_timings(&timings)?;
    Ok(seeds.len() as u64)
}
