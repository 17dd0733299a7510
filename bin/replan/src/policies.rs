//! Strategy names -> policies, and the plug-in through which replan-eval's job runners load DQN
//! models and train them (replan-eval does not depend on replan-dqn). Every non-learned strategy
//! (rules, `nav2-*`, `bt:FILE`) is parsed and built by `replan_pomdp::StrategySpec` (through
//! `replan_eval::rule_factory`); the DQN is wired in here.

use std::path::Path;
use std::sync::Arc;

use anyhow::Result;
use replan_dqn::{DqnConfig, DqnPolicy, ReplayKind};
use replan_eval::experiment::{PolicySpec, TrainSpec};
use replan_eval::{
    BoxedFactory, JobError, OracleSpec, Plugins, Reporter, StrategyRow, TrainJob, TrainReport,
    rule_factory,
};
use replan_pomdp::{RULE_STRATEGIES, ReplanPolicy, SpecError, StrategySpec, split_strategies};

use crate::cmd::Common;
use crate::failure::{InputError, bad_input};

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

    fn train(&self, job: &TrainJob<DqnConfig>, dir: &Path) -> Result<TrainReport, JobError> {
        crate::cmd::train::train(job, dir, false, &self.common, None).map_err(|e| {
            let msg = format!("{e:#}");
            if e.chain().any(|c| c.is::<InputError>()) {
                JobError::Input(msg)
            } else {
                JobError::Failed(msg)
            }
        })
    }
}
