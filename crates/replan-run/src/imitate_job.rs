//! `replan imitate`: DAgger from a teacher strategy on one environment (docs/imitation.md).
//! Everything is resolved and checked before anything is written; the run itself is
//! [`replan_imitate::Dagger`]. With a cache ([`ImitateJob::run_cached`]) a run equal to one
//! already made (same teacher, environment and config) is copied from it
//! ([`crate::train_cache`]: which files an entry keeps).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use replan_eval::Cell;
use replan_imitate::{
    CURVES_FILE, DATASET_FILE, Dagger, DaggerProgress, DaggerReport, DaggerStatus, ImitateConfig,
    ImitateError, IterationRow, Loss, RunState, STATE_FILE, read_state,
};
use replan_pomdp::{EnvSpec, SettingError};
use replan_strategies::DEFAULT_CONTINUATION;

use crate::eval_job::{StrategyRow, row_factory};
use crate::job::{JobError, Reporter};
use crate::rows::one_strategy_row;
use crate::train_cache::{Found, IMITATE_DIR, TrainCache, imitation_key};

/// The settings a front end was given; unset ones come from the `config` file, else the
/// defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImitateFlags {
    pub iterations: Option<u32>,
    pub episodes_per_iteration: Option<u32>,
    pub beta: Option<f64>,
    /// `ce` or `regret`.
    pub loss: Option<String>,
    pub history: Option<usize>,
    pub epochs: Option<u32>,
    pub seed: Option<u64>,
    /// Score each iteration's student on this many held-out episodes and return the best.
    pub select_episodes: Option<u32>,
    /// An `ImitateConfig` TOML.
    pub config: Option<PathBuf>,
}

impl ImitateFlags {
    /// Defaults < the config file < the settings given, checked.
    ///
    /// # Errors
    /// One line naming the file or the setting and what is expected.
    pub fn resolve(&self) -> Result<ImitateConfig, JobError> {
        let mut c = match &self.config {
            None => ImitateConfig::default(),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| JobError::Input(format!("⟨config⟩ {}: {e}", p.display())))?;
                toml::from_str(&text).map_err(|e| {
                    let msg = e.message().replace('\n', " ");
                    JobError::Input(format!("⟨config⟩ {}: {msg}", p.display()))
                })?
            }
        };
        let set = |dst: &mut u32, v: Option<u32>| *dst = v.unwrap_or(*dst);
        set(&mut c.iterations, self.iterations);
        set(&mut c.episodes_per_iteration, self.episodes_per_iteration);
        set(&mut c.epochs, self.epochs);
        set(&mut c.select_episodes, self.select_episodes);
        c.beta = self.beta.unwrap_or(c.beta);
        c.history = self.history.unwrap_or(c.history);
        c.seed = self.seed.unwrap_or(c.seed);
        if let Some(v) = &self.loss {
            c.loss = match v.as_str() {
                "ce" => Loss::Ce,
                "regret" => Loss::Regret,
                _ => return Err(SettingError::new("loss", v, "expected ce or regret").into()),
            };
        }
        c.validate().map_err(|e| {
            JobError::Input(match &self.config {
                Some(p) => format!("{e} ({})", p.display()),
                None => e.to_string(),
            })
        })?;
        Ok(c)
    }
}

/// What `replan imitate` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ImitateJob {
    pub env: EnvSpec,
    /// The teacher as given: `oracle[:continue=P]`, a lookahead, a rule, a Nav2 trigger.
    pub teacher: String,
    pub config: ImitateConfig,
}

/// The teacher that labels: its canonical name and the row that builds it. The oracle is its
/// lookahead twin `lookahead:belief=truth:horizon=end` (the same decisions and values, tested
/// in replan-eval's lookahead tests), which can be asked on any visited state.
fn teacher_row(arg: &str) -> Result<(String, StrategyRow), JobError> {
    let row = one_strategy_row(arg, "teacher", None)?;
    if row.label == "dqn" {
        return Err(SettingError::new(
            "teacher",
            arg,
            "a DQN cannot teach here (expected oracle, a lookahead or a rule)",
        )
        .into());
    }
    let Some(oracle) = &row.oracle else {
        return Ok((row.label.clone(), row));
    };
    if oracle.horizon.is_some() {
        return Err(SettingError::new(
            "teacher",
            arg,
            "an oracle with a horizon cannot teach (use lookahead:belief=truth:horizon=S)",
        )
        .into());
    }
    let p = if oracle.continuation.is_empty() {
        DEFAULT_CONTINUATION
    } else {
        &oracle.continuation
    };
    let twin = format!("lookahead:belief=truth:horizon=end:continue={p}");
    let twin_row = one_strategy_row(&twin, "teacher", None)?;
    Ok((row.label.clone(), twin_row))
}

/// How an imitation job ended: run now (and stored in the cache when it finished and a cache
/// is in use), or copied from the cache.
#[derive(Debug, Clone)]
pub enum Imitated {
    /// Run now (finished or stopped).
    Ran(DaggerReport),
    /// Copied from this cache entry: a finished run.
    Reused {
        /// The copied run (its state as stored; `wall_s` is 0).
        report: DaggerReport,
        /// The entry.
        entry: PathBuf,
    },
}

impl Imitated {
    /// The run's report, run or copied.
    pub fn report(&self) -> &DaggerReport {
        match self {
            Imitated::Ran(r) | Imitated::Reused { report: r, .. } => r,
        }
    }
}

/// Checks an imitation's config and teacher (a regret loss needs branch values): the teacher's
/// canonical name and its row.
///
/// # Errors
/// [`JobError::Input`] / [`JobError::Setting`] naming the field.
pub(crate) fn check_teacher(
    teacher: &str,
    config: &ImitateConfig,
) -> Result<(String, StrategyRow), JobError> {
    let (name, row) = teacher_row(teacher)?;
    if config.loss == Loss::Regret && !row.label.starts_with("lookahead") {
        return Err(SettingError::new(
            "loss",
            "regret",
            format!(
                "needs a teacher that scores both actions (oracle or lookahead:...), not {name}"
            ),
        )
        .into());
    }
    Ok((name, row))
}

/// The teacher's progress as the reporter's phases.
struct Phases<'a> {
    reporter: &'a dyn Reporter,
    iterations: u32,
}

impl DaggerProgress for Phases<'_> {
    fn iteration_started(&self, iteration: u32, episodes: u32) {
        self.reporter.begin(
            u64::from(episodes),
            &format!("DAgger iteration {}/{}", iteration + 1, self.iterations),
        );
    }
    fn episode_done(&self) {
        self.reporter.tick();
    }
    fn iteration_done(&self, row: &IterationRow) {
        self.reporter.end();
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1} %", 100.0 * v));
        self.reporter.line(&format!(
            "iteration {}: beta {:.3}, {} decisions ({} in all), driven SR {:.1} %, agreement {}, held-out accuracy {}, {:.1} s",
            row.iteration,
            row.beta,
            row.decisions,
            row.rows,
            row.drive_sr,
            opt(row.agreement),
            opt(row.val_acc),
            row.wall_s
        ));
    }
}

fn imitate_error(e: ImitateError) -> JobError {
    match e {
        ImitateError::Config { .. } | ImitateError::State { .. } => JobError::Input(e.to_string()),
        e => JobError::Failed(e.to_string()),
    }
}

impl ImitateJob {
    /// Checks the config and the teacher (a regret loss needs branch values).
    ///
    /// # Errors
    /// [`JobError::Input`] / [`JobError::Setting`] naming the field.
    pub fn validate(&self) -> Result<(String, StrategyRow), JobError> {
        self.config.validate().map_err(imitate_error)?;
        check_teacher(&self.teacher, &self.config)
    }

    /// Runs the job into `out`: a new folder (an existing one only with `force`, and only an
    /// imitation folder), or with `resume` the stopped run there.
    ///
    /// # Errors
    /// Bad input before anything is written; environment and I/O errors while running.
    pub fn run(
        &self,
        out: &Path,
        force: bool,
        resume: bool,
        pool: &rayon::ThreadPool,
        stop: Option<Arc<AtomicBool>>,
        reporter: &dyn Reporter,
    ) -> Result<DaggerReport, JobError> {
        let how = RunHow {
            force,
            resume,
            cache: None,
        };
        self.run_cached(out, how, pool, stop, reporter)
            .map(|r| r.report().clone())
    }

    /// [`ImitateJob::run`] through the cache `how.cache`: a run equal to a cached one is copied
    /// (into a new folder, or over a stopped run of the same settings when resuming); a run that
    /// finishes is stored. A finished run resumed has nothing to do.
    ///
    /// # Errors
    /// As [`ImitateJob::run`]; a broken cache entry.
    pub fn run_cached(
        &self,
        out: &Path,
        how: RunHow<'_>,
        pool: &rayon::ThreadPool,
        stop: Option<Arc<AtomicBool>>,
        reporter: &dyn Reporter,
    ) -> Result<Imitated, JobError> {
        let RunHow {
            force,
            resume,
            cache,
        } = how;
        let (name, row) = self.validate()?;
        let resume_asked = resume;
        let env = self.env.resolve()?;
        drop(env.build()?);
        let state = out.join(STATE_FILE);
        // A run killed before its first iteration was recorded leaves only files of its own:
        // resuming it starts it afresh.
        let resume = resume && state.is_file();
        if resume_asked && !resume && !only_run_files(out) {
            return Err(JobError::Input(format!(
                "⟨out⟩ {}: no imitation run to resume (no {STATE_FILE})",
                out.display()
            )));
        }
        if !resume && !resume_asked && out.exists() {
            let empty = out
                .read_dir()
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            if !empty && !force {
                return Err(JobError::Input(format!(
                    "⟨out⟩ {}: exists (pass ⟨force⟩ to overwrite, ⟨resume⟩ to continue)",
                    out.display()
                )));
            }
            if !empty && !state.is_file() {
                return Err(JobError::Input(format!(
                    "⟨out⟩ {}: not an imitation folder (no {STATE_FILE}); not overwritten",
                    out.display()
                )));
            }
            if !empty {
                std::fs::remove_dir_all(out)
                    .map_err(|e| JobError::Failed(format!("{}: {e}", out.display())))?;
            }
        }
        check_writable(out)?;
        // The stopped run's own settings, when it has them: only then may a copy replace it,
        // and a finished one is the answer as it is.
        let env_name = format!(
            "map {}, {} + {}",
            env.label, env.config.global, env.config.local
        );
        let same_run = resume
            && read_state(out)
                .is_ok_and(|s| s.teacher == name && s.env == env_name && s.config == self.config);
        if same_run
            && let Ok(s) = read_state(out)
            && s.finished
        {
            return Ok(Imitated::Ran(finished_report(out, s)));
        }
        let key = match cache {
            Some(c) => Some((
                c,
                imitation_key(&env, &name, &self.config)
                    .map_err(|e| JobError::Failed(format!("imitation cache key: {e}")))?,
            )),
            None => None,
        };
        let found = match &key {
            Some((c, (k, text))) if !resume || same_run => {
                let found = c.find_imitation(k, text);
                if let Some(refusal) = c.refusal(k, &found, IMITATE_DIR) {
                    return Err(JobError::Input(refusal));
                }
                if let Found::Broken { entry, .. } = &found {
                    if let Some(w) = found.warning() {
                        reporter.note(&w);
                    }
                    c.discard(entry);
                }
                found
            }
            _ => Found::Miss,
        };
        if let Some((c, _)) = &key
            && let Found::Hit(entry) = found
        {
            // Whatever a stopped run of these settings left is replaced by the whole run.
            if out.read_dir().is_ok_and(|mut d| d.next().is_some()) {
                std::fs::remove_dir_all(out)
                    .map_err(|e| JobError::Failed(format!("{}: {e}", out.display())))?;
                check_writable(out)?;
            }
            c.restore_imitation(&entry, out)?;
            let state = read_state(out)
                .map_err(|e| JobError::Failed(format!("cache entry {}: {e}", entry.display())))?;
            return Ok(Imitated::Reused {
                report: finished_report(out, state),
                entry,
            });
        }
        let factory = row_factory(&row, reporter)?;
        let dagger = Dagger {
            cell: Cell {
                map_label: env.label.clone(),
                scenario: &env.scenario,
                layer: env.layer.clone(),
                env: env.config.clone(),
                strategy: "imitate".into(),
            },
            teacher: &*factory,
            teacher_name: name,
            env_name,
            config: self.config.clone(),
        };
        let progress = Phases {
            reporter,
            iterations: self.config.iterations,
        };
        let report = dagger
            .run(out, resume, pool, stop, &progress)
            .map_err(imitate_error)?;
        if let Some((c, (k, text))) = &key
            && report.status == DaggerStatus::Finished
            && let Err(e) = c.store_imitation(k, text, out)
        {
            reporter.note(&format!(
                "replan: warning: imitation cache not written: {e}"
            ));
        }
        Ok(Imitated::Ran(report))
    }
}

/// How [`ImitateJob::run_cached`] treats the output folder and the cache.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunHow<'a> {
    /// Replace an existing imitation folder.
    pub force: bool,
    /// Continue the stopped run in the folder (a folder with only a run's files, or none,
    /// starts afresh).
    pub resume: bool,
    /// The cache (`None`: always run, store nothing).
    pub cache: Option<&'a TrainCache>,
}

/// The report of a finished run read from its folder.
fn finished_report(out: &Path, state: RunState) -> DaggerReport {
    DaggerReport {
        status: DaggerStatus::Finished,
        state,
        model: out.join(replan_dqn::MODEL_FILE),
        wall_s: 0.0,
    }
}

/// Whether `out` is a folder holding nothing but what a run writes before its first commit.
fn only_run_files(out: &Path) -> bool {
    const OURS: [&str; 4] = [
        "iterations",
        DATASET_FILE,
        CURVES_FILE,
        replan_dqn::MODEL_FILE,
    ];
    let Ok(entries) = out.read_dir() else {
        return false;
    };
    entries.flatten().all(|e| {
        let name = e.file_name();
        let name = name.to_string_lossy();
        OURS.contains(&name.as_ref()) || name.starts_with('.')
    })
}

/// Creates `out` and checks a file can be written there, before any episode is played.
fn check_writable(out: &Path) -> Result<(), JobError> {
    let fail = |p: &Path, e: std::io::Error| {
        JobError::Input(format!("⟨out⟩ {}: cannot write there: {e}", p.display()))
    };
    std::fs::create_dir_all(out).map_err(|e| fail(out, e))?;
    let probe: PathBuf = out.join(".write-probe");
    std::fs::write(&probe, b"").map_err(|e| fail(out, e))?;
    std::fs::remove_file(&probe).map_err(|e| fail(out, e))
}
