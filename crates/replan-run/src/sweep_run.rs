//! Running a sweep: an experiment's job list (or one shard of it) into its folder, skipping jobs
//! already done, then the merged tables once every evaluation job is done. See [`crate::sweep`]
//! for the folder layout, the done markers and the shard rule.

use std::path::{Path, PathBuf};
use std::time::Instant;

use replan_pomdp::{EnvSpec, ResolvedEnv};
use serde::Serialize;

use crate::eval_job::{PreparedCell, check_seed_range, run_cells, write_results};
use crate::experiment::{EvalJobSpec, Experiment, ImitateJobSpec, Job, JobKind, PolicySpec};
use crate::imitate_job::{ImitateJob, Imitated, RunHow};
use crate::job::{BoxedFactory, JobError, Reporter, TrainJob, policy_factory, rule_factory};
use crate::settings::{Settings, Source};
use crate::sweep::{Commit, Shard, SweepDir, merge, plan_shard};
use crate::train_cache::TrainCache;
use crate::train_run::{JobRun, Trained, train_job};
use replan_eval::aggregate_seeds;
use replan_eval::{CONFIG_FILE, TABLE_MD_FILE, TABLE_TEX_FILE, write_atomic};
use replan_eval::{SummaryConfig, summarise_with};
use replan_eval::{Table, TableFormat};

/// Most transitions of one training (`--train-timesteps`).
pub const MAX_TRAIN_TIMESTEPS: u64 = crate::experiment::MAX_TIMESTEPS;

/// The flags of `replan sweep` that override the experiment file (`None`: not given).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SweepConfig {
    /// Output folder (default `runs/NAME`).
    pub out: Option<PathBuf>,
    /// Evaluation episodes per cell.
    pub episodes: Option<u64>,
    /// Transitions of every training.
    pub train_timesteps: Option<u64>,
    /// The shard to run.
    pub shard: Shard,
    /// The folder `${SHARED}` stands for.
    pub shared: Option<PathBuf>,
    /// Jobs run side by side (`None`: one per thread of the pool, at most one per job).
    pub jobs: Option<usize>,
    /// The training cache (`None`: every training job trains).
    pub cache: Option<TrainCache>,
    /// Transitions between a training job's resumable checkpoints (0: none), so that a killed
    /// sweep run again continues its trainings instead of starting them over.
    pub checkpoint_every: u64,
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// The sweep folder.
    pub out: PathBuf,
    /// The experiment's name.
    pub name: String,
    /// The shard run.
    pub shard: Shard,
    /// Jobs run now.
    pub ran: usize,
    /// Jobs of the shard already done.
    pub skipped: usize,
    /// The merged table, when every evaluation job of the sweep is done.
    pub table: Option<Table>,
    /// Evaluation jobs of other shards still missing.
    pub missing: usize,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// The sweep's `config.resolved.toml`: the overridable settings with their sources.
#[derive(Debug, Serialize)]
struct ResolvedSweep<'a> {
    command: &'static str,
    experiment: String,
    settings: &'a Settings,
}

/// A job with its inputs resolved.
enum Work {
    /// The job and its transitions.
    Train(Box<TrainJob>, u64),
    /// An imitation job (resolved, checked) and its episodes.
    Imitate(Box<ImitateJob>, u64),
    Eval(Box<EvalWork>),
}

struct EvalWork {
    spec: EvalJobSpec,
    job: Job,
    env: ResolvedEnv,
    /// `None` for a model trained in the sweep: loaded when the job runs, after its training.
    factory: Option<BoxedFactory>,
}

/// Loads `experiment`, applies the options (flags over the file's values), and runs the
/// shard's jobs that are not done yet into the sweep folder. Every input of the shard is
/// resolved before anything is written.
///
/// # Errors
/// Bad input (experiment, maps, models, a folder of another experiment, a corrupt job folder)
/// before anything is written; training and environment failures while running.
pub fn run_sweep(
    experiment: &Path,
    options: &SweepConfig,
    pool: &rayon::ThreadPool,
    reporter: &dyn Reporter,
) -> Result<SweepReport, JobError> {
    let (exp, mut settings) = load_experiment(experiment, options)?;
    let out = settings.pick(
        "out",
        options.out.clone(),
        None,
        PathBuf::from("runs").join(&exp.file.name),
    );
    let probe = SweepDir::at(&out);
    probe.check(&exp)?;
    let jobs = exp.jobs();
    let plan = plan_shard(&jobs, options.shard, &|j| probe.is_done(j))?;
    let mut prepared = Vec::with_capacity(plan.run.len());
    for &i in &plan.run {
        prepared.push(prepare(
            &exp,
            &jobs[i],
            options.shared.as_deref(),
            reporter,
        )?);
    }
    let dir = SweepDir::create(&out, &exp)?;
    write_atomic(
        &out.join(CONFIG_FILE),
        toml::to_string(&ResolvedSweep {
            command: "sweep",
            experiment: exp.path.display().to_string(),
            settings: &settings,
        })
        .map_err(|e| JobError::Failed(format!("serialising {CONFIG_FILE}: {e}")))?
        .as_bytes(),
    )?;
    reporter.line(&format!(
        "sweep {} (shard {}/{}): {} jobs to run, {} already done; results in {}",
        exp.file.name,
        options.shard.k,
        options.shard.n,
        plan.run.len(),
        plan.skipped,
        out.display()
    ));
    let t_all = Instant::now();
    let works: Vec<(usize, Work)> = plan.run.iter().copied().zip(prepared).collect();
    let units: u64 = works.iter().map(|(_, w)| w.units()).sum();
    reporter.begin(units, &format!("sweep {}", exp.file.name));
    let ctx = RunCtx {
        jobs: &jobs,
        dir: &dir,
        reporter,
        cache: options.cache.as_ref(),
        checkpoint_every: options.checkpoint_every,
        total: plan.run.len(),
    };
    let ran = run_parallel(&ctx, works, options.jobs, pool);
    reporter.end();
    ran?;
    let merged = merge(&dir, &exp)?;
    let missing = merged.missing.len();
    let table = if missing == 0 {
        Some(write_tables(&out, merged)?)
    } else {
        None
    };
    Ok(SweepReport {
        out,
        name: exp.file.name.clone(),
        shard: options.shard,
        ran: plan.run.len(),
        skipped: plan.skipped,
        table,
        missing,
        wall_s: t_all.elapsed().as_secs_f64(),
    })
}

/// The experiment with the options' overrides (episodes, training timesteps), and the settings
/// record begun.
fn load_experiment(
    experiment: &Path,
    options: &SweepConfig,
) -> Result<(Experiment, Settings), JobError> {
    let mut exp = Experiment::load(experiment)?;
    let mut settings = Settings::default();
    let file = || experiment.to_path_buf();
    let episodes = settings.pick(
        "episodes",
        options.episodes,
        Some((exp.file.episodes, file())),
        exp.file.episodes,
    );
    check_seed_range(exp.file.seed0, episodes, "⟨episodes⟩")?;
    // Only a flag overrides every cell; the file's value leaves per-entry `episodes` alone.
    if options.episodes.is_some() {
        exp.set_episodes(episodes);
    }
    if let Some(t) = options.train_timesteps {
        if t == 0 || t > MAX_TRAIN_TIMESTEPS {
            return Err(JobError::Input(format!(
                "⟨train_timesteps⟩ {t}: expected 1 to {MAX_TRAIN_TIMESTEPS}"
            )));
        }
        exp.set_train_timesteps(t);
        settings.record("train_timesteps", &t, Source::Flag);
    } else {
        settings.record("train_timesteps", &"per train entry", Source::File(file()));
    }
    Ok((exp, settings))
}

/// The table `replan table` prints by default (training seeds aggregated), written as
/// Markdown and LaTeX into the sweep folder.
fn write_tables(out: &Path, merged: crate::sweep::Merged) -> Result<Table, JobError> {
    let order = SummaryConfig {
        strategy_order: merged.strategy_order,
        ..SummaryConfig::default()
    };
    let summaries = summarise_with(&merged.records, &order);
    let rows = aggregate_seeds(
        &merged.records,
        &summaries,
        &merged.seed_groups,
        &order.bootstrap,
    );
    let table = Table::with_spreads(&rows.summaries, &rows.spreads);
    write_atomic(
        &out.join(TABLE_MD_FILE),
        table.to_string_in(TableFormat::Markdown).as_bytes(),
    )?;
    write_atomic(
        &out.join(TABLE_TEX_FILE),
        table.to_string_in(TableFormat::Latex).as_bytes(),
    )?;
    Ok(table)
}

/// An evaluation episode in progress units: about the CPU time of 35 training transitions
/// (Dijkstra + DWA, 16 pillars: ~50 ms against ~1.4 ms), so one bar's ETA weighs both kinds.
const EPISODE_UNITS: u64 = 35;

impl Work {
    fn units(&self) -> u64 {
        match self {
            Work::Train(_, timesteps) => *timesteps,
            Work::Imitate(_, episodes) => episodes * EPISODE_UNITS,
            Work::Eval(e) => e.spec.episodes * EPISODE_UNITS,
        }
    }

    /// The training job this job needs done first.
    fn needs(&self) -> Option<&str> {
        match self {
            Work::Eval(e) => match &e.spec.policy {
                PolicySpec::Trained(id) => Some(id),
                _ => None,
            },
            Work::Train(..) | Work::Imitate(..) => None,
        }
    }

    /// A job that makes a model (a training or an imitation), which evaluations may wait for.
    fn makes_model(&self) -> bool {
        matches!(self, Work::Train(..) | Work::Imitate(..))
    }
}

/// One job's progress into the sweep's single bar: its phases are not shown on their own.
struct JobTicks<'a>(&'a dyn Reporter);

impl Reporter for JobTicks<'_> {
    fn tick(&self) {
        self.0.advance(EPISODE_UNITS);
    }
    fn advance(&self, n: u64) {
        self.0.advance(n);
    }
    fn line(&self, text: &str) {
        self.0.line(text);
    }
    fn note(&self, text: &str) {
        self.0.note(text);
    }
}

struct RunCtx<'a> {
    jobs: &'a [Job],
    dir: &'a SweepDir,
    reporter: &'a dyn Reporter,
    cache: Option<&'a TrainCache>,
    checkpoint_every: u64,
    total: usize,
}

/// The jobs still to start, the training jobs not yet finished, the jobs done so far and the
/// first failure (by job order).
struct Queue {
    waiting: Vec<Option<(usize, Work)>>,
    training: Vec<String>,
    done: usize,
    failed: Option<(usize, JobError)>,
}

/// Runs `works` on `workers` threads (default: the pool's), each job on its share of the
/// pool's threads. A job starts once the training it evaluates is done; startable evaluations go
/// before trainings, each kind in job order. Every job writes only its own
/// folder and depends only on its inputs, so the results do not depend on the schedule. After a
/// failure no new job starts; the error returned is that of the first failed job in job order.
fn run_parallel(
    ctx: &RunCtx<'_>,
    works: Vec<(usize, Work)>,
    workers: Option<usize>,
    pool: &rayon::ThreadPool,
) -> Result<(), JobError> {
    let threads = pool.current_num_threads().max(1);
    let workers = workers.unwrap_or(threads).clamp(1, works.len().max(1));
    let training = works
        .iter()
        .filter(|(_, w)| w.makes_model())
        .map(|(i, _)| ctx.jobs[*i].id.clone())
        .collect();
    let queue = std::sync::Mutex::new(Queue {
        waiting: works.into_iter().map(Some).collect(),
        training,
        done: 0,
        failed: None,
    });
    let wake = std::sync::Condvar::new();
    if workers == 1 {
        worker(ctx, &queue, &wake, pool, None);
    } else {
        let share = (threads / workers).max(1);
        let pools = (0..workers)
            .map(|_| rayon::ThreadPoolBuilder::new().num_threads(share).build())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| JobError::Failed(format!("cannot start the job threads: {e}")))?;
        std::thread::scope(|s| {
            for p in &pools {
                let (queue, wake) = (&queue, &wake);
                s.spawn(move || worker(ctx, queue, wake, p, Some(share)));
            }
        });
    }
    let q = queue
        .into_inner()
        .map_err(|_| JobError::Failed("a sweep job panicked".to_owned()))?;
    match q.failed {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}

/// Takes the next startable job until none is left (or one failed).
fn worker(
    ctx: &RunCtx<'_>,
    queue: &std::sync::Mutex<Queue>,
    wake: &std::sync::Condvar,
    pool: &rayon::ThreadPool,
    threads: Option<usize>,
) {
    loop {
        let next = {
            let Ok(mut q) = queue.lock() else { return };
            loop {
                if q.failed.is_some() || q.waiting.iter().all(Option::is_none) {
                    wake.notify_all();
                    return;
                }
                // Evaluations before trainings: rule cells and the cells of finished models
                // complete early, so an interrupted sweep has whole cells to show.
                let startable = |slot: &Option<(usize, Work)>, eval: bool| {
                    slot.as_ref().is_some_and(|(_, w)| match w {
                        Work::Train(..) | Work::Imitate(..) => !eval,
                        Work::Eval(_) => {
                            w.needs().is_none_or(|t| !q.training.iter().any(|x| x == t))
                        }
                    })
                };
                let ready = q
                    .waiting
                    .iter()
                    .position(|s| startable(s, true))
                    .or_else(|| q.waiting.iter().position(|s| startable(s, false)));
                match ready {
                    Some(k) => break q.waiting[k].take(),
                    None => match wake.wait(q) {
                        Ok(g) => q = g,
                        Err(_) => return,
                    },
                }
            }
        };
        let Some((i, work)) = next else { return };
        let t0 = Instant::now();
        let result = run_one(ctx, &ctx.jobs[i], work, pool, threads);
        let Ok(mut q) = queue.lock() else { return };
        match result {
            Ok(what) => {
                let id = &ctx.jobs[i].id;
                q.training.retain(|t| t != id);
                q.done += 1;
                ctx.reporter.line(&format!(
                    "[{}/{}] {id}: {what} in {:.1} s",
                    q.done,
                    ctx.total,
                    t0.elapsed().as_secs_f64()
                ));
            }
            Err(e) => {
                if q.failed.as_ref().is_none_or(|(k, _)| i < *k) {
                    q.failed = Some((i, e));
                }
            }
        }
        wake.notify_all();
    }
}

/// Runs one job into its folder and commits it; returns what it did, for the job's line.
fn run_one(
    ctx: &RunCtx<'_>,
    job: &Job,
    work: Work,
    pool: &rayon::ThreadPool,
    threads: Option<usize>,
) -> Result<String, JobError> {
    let partial = match &work {
        Work::Imitate(..) | Work::Train(..) => ctx.dir.begin_resumable(job)?,
        _ => ctx.dir.begin(job)?,
    };
    let ticks = JobTicks(ctx.reporter);
    let what = match work {
        Work::Imitate(ij, _) => {
            let lines = Prefixed {
                inner: &ticks,
                id: &job.id,
            };
            let how = RunHow {
                force: false,
                resume: true,
                cache: ctx.cache,
            };
            let done = ij.run_cached(partial.path(), how, pool, None, &lines)?;
            let state = &done.report().state;
            if !state.finished {
                return Err(JobError::Failed(format!(
                    "imitation job {} stopped before its end",
                    job.id
                )));
            }
            let rows = state.curve.last().map_or(0, |r| r.rows);
            match done {
                Imitated::Ran(_) => {
                    format!("{} iterations, {rows} decisions", state.iterations_done)
                }
                Imitated::Reused { .. } => {
                    // Its episodes, for the bar.
                    ticks.advance(
                        u64::from(state.config.iterations)
                            * u64::from(state.config.episodes_per_iteration)
                            * EPISODE_UNITS,
                    );
                    format!(
                        "{} iterations, {rows} decisions (from the training cache)",
                        state.iterations_done
                    )
                }
            }
        }
        Work::Train(tj, _) => {
            let how = JobRun {
                cache: ctx.cache,
                threads,
                checkpoint_every: ctx.checkpoint_every,
                progress: &ticks,
                reporter: ctx.reporter,
            };
            let trained = train_job(&tj, partial.path(), how)?;
            let report = trained.report();
            if !report.finished {
                return Err(JobError::Failed(format!(
                    "training job {} stopped before its end",
                    job.id
                )));
            }
            match trained {
                Trained::Ran(r) => format!("{} transitions", r.timesteps),
                Trained::Resumed { report, from } => format!(
                    "{} transitions (continued from the checkpoint at {from})",
                    report.timesteps
                ),
                Trained::Reused { report, .. } => {
                    format!("{} transitions (from the training cache)", report.timesteps)
                }
            }
        }
        Work::Eval(ev) => {
            let n = run_eval_job(&ev, ctx.dir, partial.path(), pool, &ticks)?;
            format!("{n} episodes")
        }
    };
    let note = match partial.commit()? {
        Commit::Done => "",
        Commit::AlreadyDone => " (another process finished it first)",
    };
    Ok(format!("{what}{note}"))
}

/// An imitation job's iteration lines, prefixed with its id.
struct Prefixed<'a> {
    inner: &'a dyn Reporter,
    id: &'a str,
}

impl Reporter for Prefixed<'_> {
    fn tick(&self) {
        self.inner.tick();
    }
    fn advance(&self, n: u64) {
        self.inner.advance(n);
    }
    fn line(&self, text: &str) {
        self.inner.line(&format!("{}: {text}", self.id));
    }
    fn note(&self, text: &str) {
        self.inner.note(text);
    }
}

/// An imitation job of the sweep, resolved and checked (the map relative to the experiment's
/// folder, a tree teacher too).
fn prepare_imitate(exp: &Experiment, job: &Job, m: &ImitateJobSpec) -> Result<Work, JobError> {
    let env = m.env.relative_to(&exp.base_dir).resolve()?;
    drop(env.build()?);
    let spec = EnvSpec {
        map: Some(env.map.source.clone()),
        ..m.env.relative_to(&exp.base_dir)
    };
    let ij = ImitateJob {
        env: spec,
        teacher: exp.resolve_strategy(&m.imitate.teacher),
        config: m.config(),
    };
    ij.validate().map_err(|e| {
        JobError::Input(format!(
            "{}: {} (job {}): {e}",
            exp.path.display(),
            exp.imitate_field(&m.imitate),
            job.id
        ))
    })?;
    let episodes =
        u64::from(m.imitate.config.iterations) * u64::from(m.imitate.config.episodes_per_iteration);
    Ok(Work::Imitate(Box::new(ij), episodes))
}

fn prepare(
    exp: &Experiment,
    job: &Job,
    shared: Option<&Path>,
    reporter: &dyn Reporter,
) -> Result<Work, JobError> {
    match &job.kind {
        JobKind::Imitate(m) => prepare_imitate(exp, job, m),
        JobKind::Train(t) => {
            let env = t.env.relative_to(&exp.base_dir).resolve()?;
            let field = format!(
                "{}: {}.dqn (job {})",
                exp.path.display(),
                exp.train_field(&t.train),
                job.id
            );
            let dqn = crate::dqn::train_config(&t.train, t.seed, &field)?;
            // The map as the trainer reopens it: relative to the experiment's folder.
            let spec = EnvSpec {
                map: Some(env.map.source.clone()),
                ..t.env.relative_to(&exp.base_dir)
            };
            Ok(Work::Train(
                Box::new(TrainJob { env: spec, dqn }),
                t.train.timesteps,
            ))
        }
        JobKind::Eval(e) => {
            let env = e.env.relative_to(&exp.base_dir).resolve()?;
            drop(env.build()?);
            let factory = match &e.policy {
                PolicySpec::Trained(_) => None,
                // A tree path relative to the experiment's folder.
                PolicySpec::Rule(name) => {
                    Some(rule_factory(&exp.resolve_strategy(name), reporter)?)
                }
                policy => {
                    let model = |written: &str| -> Result<PathBuf, JobError> {
                        let path = exp.resolve_path(written, shared)?;
                        if !path.is_file() {
                            return Err(JobError::Input(format!(
                                "{}: {}: model {} not found",
                                exp.path.display(),
                                exp.model_field(written),
                                path.display()
                            )));
                        }
                        Ok(path)
                    };
                    let no_trained = |id: &str| PathBuf::from(id);
                    Some(policy_factory(policy, &model, &no_trained, reporter)?)
                }
            };
            Ok(Work::Eval(Box::new(EvalWork {
                spec: e.clone(),
                job: job.clone(),
                env,
                factory,
            })))
        }
    }
}

fn run_eval_job(
    w: &EvalWork,
    dir: &SweepDir,
    out: &Path,
    pool: &rayon::ThreadPool,
    reporter: &dyn Reporter,
) -> Result<u64, JobError> {
    let trained;
    let factory = match &w.factory {
        Some(f) => f,
        None => {
            // Its training job ran earlier in this shard, or in an earlier run.
            let no_model = |p: &str| -> Result<PathBuf, JobError> { Ok(PathBuf::from(p)) };
            let job_dir = |id: &str| dir.job_dir(id);
            trained = policy_factory(&w.spec.policy, &no_model, &job_dir, reporter)?;
            &trained
        }
    };
    let seeds = w.spec.seeds();
    let cell = PreparedCell {
        env: &w.env,
        strategy: &w.spec.strategy,
        factory,
        oracle: None,
    };
    let runs = run_cells(&[cell], &seeds, false, pool, reporter)?;
    let (records, timings) = (runs.records, runs.timings);
    let rd = replan_eval::ResultsDir::create(out, true)?;
    write_results(
        &rd,
        &w.job,
        &records,
        &timings,
        vec![w.spec.strategy.clone()],
    )?;
    Ok(seeds.len() as u64)
}
