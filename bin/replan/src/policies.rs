//! Strategy names -> policy factories. Every non-learned strategy (rules, `nav2-*`, `bt:FILE`)
//! is parsed and built by `replan_pomdp::StrategySpec`; the DQN is wired in here.

use std::path::Path;
use std::sync::Arc;

use anyhow::Result;
use replan_dqn::DqnPolicy;
use replan_pomdp::{RULE_STRATEGIES, ReplanPolicy, SpecError, StrategySpec, split_strategies};

use crate::failure::bad_input;

/// A factory building one policy per worker.
pub type Factory = Box<dyn Fn() -> Box<dyn ReplanPolicy> + Sync>;

/// `all`, a name, or a comma list, as canonical strategy strings (the table labels).
pub fn expand_strategies(arg: &str, model: Option<&Path>) -> Result<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for s in split_strategies(arg) {
        if s == "all" {
            out.extend(RULE_STRATEGIES.iter().map(|s| s.to_string()));
        } else if s == "dqn" {
            out.push(s);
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

pub fn policy_factory(name: &str, model: Option<&Path>) -> Result<Factory> {
    if name == "dqn" {
        let path = model.ok_or_else(|| bad_input("--strategy dqn: needs --model"))?;
        let policy = Arc::new(DqnPolicy::load(path).map_err(bad_input)?);
        return Ok(Box::new(move || {
            Box::new((*policy).clone()) as Box<dyn ReplanPolicy>
        }));
    }
    let spec: StrategySpec = name.parse().map_err(|e| spec_error(name, e))?;
    let prepared = spec.prepare().map_err(|e| spec_error(name, e))?;
    if !prepared.ignored().is_empty() {
        #[allow(clippy::print_stderr)] // listed once per imported tree
        {
            eprintln!(
                "{name}: nodes outside the replanning decision (ignored): {}",
                prepared.ignored().join(", ")
            );
        }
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
