//! Strategy names -> policies, and the plug-in through which replan-eval's job runners load DQN
//! models and train them (replan-eval does not depend on replan-dqn). Every non-learned strategy
//! (rules, `nav2-*`, `bt:FILE`) is parsed and built by `replan_strategies::StrategySpec` (through
//! `replan_eval::rule_factory`); the DQN is wired in here.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use replan_dqn::{
    DqnConfig, DqnError, DqnPolicy, META_FILE, MODEL_FILE, OPTIMIZER_FILE, REPLAY_FILE, ReplayKind,
    RunMeta, RunStatus, Trainer,
};
use replan_eval::experiment::{PolicySpec, TrainSpec};
use replan_eval::{
    BoxedFactory, ConfigFault, JobError, OracleSpec, Plugins, Reporter, SavedCheckpoint,
    StrategyRow, TrainJob, TrainReport, TrainRun, TrainerFlag, rule_factory,
};
use replan_pomdp::ReplanPolicy;
use replan_strategies::{RULE_STRATEGIES, SpecError, StrategySpec, split_strategies};

use crate::cmd::Common;
use crate::cmd::threads::env_pool;
use crate::failure::bad_input;
use crate::output::progress;

/// `all`, a name, or a comma list, as canonical strategy strings (the table labels), in order,
/// each once.
pub fn expand_strategies(arg: &str, model: Option<&Path>) -> Result<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for s in split_strategies(arg) {
        if s == "all" {
            out.extend(RULE_STRATEGIES.iter().map(|s| s.to_string()));
        } else if s == "dqn" {
            out.push(s);
        } else if let Some(spec) = OracleSpec::parse(&s) {
            out.push(oracle_name(spec, model)?);
        } else {
            let spec: StrategySpec = s.parse().map_err(|e| spec_error(&s, e))?;
            out.push(spec.to_string());
        }
    }
    if out.is_empty() {
        return Err(bad_input("--strategy: expected at least one strategy"));
    }
    if out.iter().any(|s| s == "dqn") && model.is_none() {
        return Err(bad_input(
            "--strategy dqn: needs --model (a model.safetensors or an SB3 zip)",
        ));
    }
    let mut seen = std::collections::BTreeSet::new();
    out.retain(|s| seen.insert(s.clone()));
    Ok(out)
}

fn spec_error(s: &str, e: SpecError) -> anyhow::Error {
    match e {
        SpecError::Unknown { .. } => bad_input(format!(
            "--strategy {s}: unknown (expected all, dqn or one of {})",
            StrategySpec::names().join(", ")
        )),
        SpecError::Bt(e) => bad_input(format!("--strategy {s}: {e}")),
        e => bad_input(format!("--strategy {e}")),
    }
}

/// Checks an `oracle...` name (its continuation must be a strategy other than an oracle, or
/// `dqn` with a model) and returns its canonical form.
fn oracle_name(
    spec: std::result::Result<OracleSpec, String>,
    model: Option<&Path>,
) -> Result<String> {
    let mut spec = spec.map_err(|e| bad_input(format!("--strategy {e}")))?;
    if spec.continuation == "dqn" {
        if model.is_none() {
            return Err(bad_input(format!(
                "--strategy {}: needs --model (a model.safetensors or an SB3 zip)",
                spec.name()
            )));
        }
    } else {
        let name = spec.name();
        let p: StrategySpec = spec.continuation.parse().map_err(|e| match e {
            SpecError::Unknown { .. } => bad_input(format!(
                "--strategy {name}: continue={} is unknown (expected dqn or one of {})",
                spec.continuation,
                StrategySpec::names().join(", ")
            )),
            e => bad_input(format!("--strategy {name}: continue={e}")),
        })?;
        spec.continuation = p.to_string();
    }
    Ok(spec.name())
}

/// The row of one canonical strategy label: its policy (an oracle's continuation) and oracle.
fn row(label: String, model: Option<&Path>) -> StrategyRow {
    let oracle = OracleSpec::parse(&label).and_then(std::result::Result::ok);
    let policy_name = oracle.as_ref().map_or(label.as_str(), |o| &o.continuation);
    let policy = match (policy_name, model) {
        ("dqn", Some(m)) => PolicySpec::Model(m.to_string_lossy().into_owned()),
        _ => PolicySpec::Rule(policy_name.to_owned()),
    };
    StrategyRow {
        label,
        policy,
        oracle,
    }
}

/// The rows of `--strategy` (and `--model` for `dqn`).
pub fn strategy_rows(arg: &str, model: Option<&Path>) -> Result<Vec<StrategyRow>> {
    Ok(expand_strategies(arg, model)?
        .into_iter()
        .map(|label| row(label, model))
        .collect())
}

/// Exactly one strategy row; `flag` names the option in messages.
pub fn one_strategy_row(arg: &str, flag: &str, model: Option<&Path>) -> Result<StrategyRow> {
    let mut rows = strategy_rows(arg, model)
        .map_err(|e| bad_input(e.to_string().replacen("--strategy", flag, 1)))?;
    if rows.len() != 1 || arg.trim() == "all" {
        return Err(bad_input(format!(
            "{flag} {arg}: expected exactly one strategy"
        )));
    }
    Ok(rows.remove(0))
}

/// One policy factory for `render` (a name from [`expand_strategies`]).
pub fn policy_factory(
    name: &str,
    model: Option<&Path>,
    reporter: &dyn Reporter,
) -> Result<BoxedFactory> {
    let plugins = DqnPlugins {
        common: Common {
            quiet: true,
            threads: None,
        },
    };
    let r = match (name, model) {
        ("dqn", Some(m)) => plugins.load_policy(m),
        ("dqn", None) => Err(JobError::Input("--strategy dqn: needs --model".into())),
        _ => rule_factory(name, reporter),
    };
    r.map_err(crate::failure::job_error)
}

/// The DQN settings `replan train` has flags for (`None`: not given).
pub struct DqnFlags<'a> {
    pub seed: Option<u64>,
    pub timesteps: Option<u64>,
    pub envs: Option<usize>,
    pub buffer: Option<usize>,
    pub replay: Option<&'a str>,
}

/// The DqnConfig fields the given flags set (`--timesteps` sets `total_timesteps` ...), for
/// `replan_eval::TrainSettings`.
pub fn dqn_flags(f: DqnFlags<'_>) -> Result<Vec<TrainerFlag>> {
    let mut out = Vec::new();
    let mut int = |field: &str, flag: &str, v: Option<u64>| -> Result<()> {
        if let Some(v) = v {
            let value =
                i64::try_from(v).map_err(|_| bad_input(format!("{flag} {v}: too large")))?;
            out.push(TrainerFlag {
                field: field.to_owned(),
                flag: flag.to_owned(),
                value: toml::Value::Integer(value),
            });
        }
        Ok(())
    };
    int("seed", "--seed", f.seed)?;
    int("total_timesteps", "--timesteps", f.timesteps)?;
    int("n_envs", "--envs", f.envs.map(|v| v as u64))?;
    int("buffer_size", "--buffer", f.buffer.map(|v| v as u64))?;
    if let Some(name) = f.replay {
        let kind = ReplayKind::from_cli_name(name).ok_or_else(|| {
            bad_input(format!(
                "--replay {name}: expected per-q, per-td or uniform"
            ))
        })?;
        out.push(TrainerFlag {
            field: "replay".to_owned(),
            flag: "--replay".to_owned(),
            value: toml::Value::String(kind.cli_name().to_owned()),
        });
    }
    Ok(out)
}

/// DQN models (ours or SB3 zips) and DQN training, for replan-eval's job runners.
pub struct DqnPlugins {
    /// Threads and progress bars of trainings.
    pub common: Common,
}

impl Plugins for DqnPlugins {
    type TrainConfig = DqnConfig;

    fn load_policy(&self, model: &Path) -> Result<BoxedFactory, JobError> {
        let policy = Arc::new(DqnPolicy::load(model).map_err(|e| JobError::Input(e.to_string()))?);
        Ok(Box::new(move || {
            Box::new((*policy).clone()) as Box<dyn ReplanPolicy>
        }))
    }

    /// DqnConfig defaults, the entry's `dqn` table, then its named fields.
    fn train_config(&self, t: &TrainSpec, seed: u64, field: &str) -> Result<DqnConfig, JobError> {
        let mut dqn = match &t.dqn {
            Some(table) => {
                let text = toml::to_string(table)
                    .map_err(|e| JobError::Failed(format!("serialising train.dqn: {e}")))?;
                toml::from_str::<DqnConfig>(&text)
                    .map_err(|e| JobError::Input(format!("{field}: {}", e.message().trim())))?
            }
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

    fn check_train_config(&self, c: &DqnConfig) -> Result<(), ConfigFault> {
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

    fn train(&self, run: &TrainRun<'_, DqnConfig>) -> Result<TrainReport, JobError> {
        train_dqn(run, &self.common)
    }

    fn saved_checkpoint(
        &self,
        job: &TrainJob<DqnConfig>,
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

    /// `threads` and `learner` cannot change a model (the learner kernels are bit-identical,
    /// `replan-dqn` tests), so they do not split the cache.
    fn cache_config(&self, c: &DqnConfig) -> Result<serde_json::Value, serde_json::Error> {
        let mut v = serde_json::to_value(c)?;
        if let serde_json::Value::Object(fields) = &mut v {
            fields.remove("threads");
            fields.remove("learner");
        }
        Ok(v)
    }

    fn run_files(&self) -> Vec<&'static str> {
        vec![MODEL_FILE, META_FILE, PROGRESS_FILE]
    }

    /// The checkpoint first, then the other files of a run and stale resume states.
    fn clear_run(&self, dir: &Path) -> Result<(), JobError> {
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
        replan_dqn::remove_stale_states(dir, None)
            .map_err(|e| JobError::Failed(format!("{:#}", anyhow::Error::new(e))))
    }
}

/// The trainer's progress file in a run's folder.
const PROGRESS_FILE: &str = "progress.csv";

/// A DQN training (or its resume) with a progress bar; environments on their own pool.
fn train_dqn(run: &TrainRun<'_, DqnConfig>, common: &Common) -> Result<TrainReport, JobError> {
    // Errors are shown as the binary shows them: the whole chain on one line.
    let failed = |e: anyhow::Error| JobError::Failed(format!("{e:#}"));
    let factory = {
        let env = run.env.clone();
        move |_k: usize| {
            env.build()
                .unwrap_or_else(|e| unreachable!("validated by the probe: {e}"))
        }
    };
    let dqn = &run.job.dqn;
    let threads = run.threads.or(common.threads);
    let pool = env_pool(threads.or(Some(dqn.n_envs.min(num_cores())))).map_err(failed)?;
    let mut trainer = if run.resume {
        Trainer::resume(run.dir, factory, &pool).map_err(|e| JobError::Input(e.to_string()))?
    } else {
        let meta = RunMeta {
            obs_layout: replan_pomdp::observation::LAYOUT.to_owned(),
            global_planner: run.job.env.global.to_string(),
            local_planner: run.job.env.local.to_string(),
            map: run.env.label.clone(),
        };
        Trainer::new(dqn.clone(), factory, &pool, meta, Some(run.dir))
            .map_err(|e| failed(e.into()))?
    };
    // A sweep draws one bar for all its jobs and gets the transitions instead.
    let bar = progress(
        dqn.total_timesteps,
        &format!("train map {}", run.env.label),
        common.quiet || run.progress.is_some(),
    );
    let t0 = Instant::now();
    let mut reported = trainer.counters().num_timesteps;
    let mut on_step = |p: &replan_dqn::ProgressInfo| {
        bar.set_position(p.total_timesteps);
        if let Some(sweep) = run.progress {
            sweep.advance(p.total_timesteps.saturating_sub(reported));
            reported = p.total_timesteps;
        }
        if let Some(sr) = p.success_rate {
            bar.set_message(format!(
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
        .map_err(|e| failed(e.into()))?;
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
