//! Strategy names -> policy factories (the rule strategies and the DQN).

use std::path::Path;
use std::sync::Arc;

use anyhow::Result;
use replan_dqn::DqnPolicy;
use replan_eval::OracleSpec;
use replan_pomdp::{ALL_BUILTIN, RULE_STRATEGIES, ReplanPolicy, build_rule};

use crate::failure::bad_input;

/// A factory building one policy per worker.
pub type Factory = Box<dyn Fn() -> Box<dyn ReplanPolicy> + Sync>;

/// `all`, a name, or a comma list.
pub fn expand_strategies(arg: &str, model: Option<&Path>) -> Result<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for s in arg.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if s == "all" {
            out.extend(RULE_STRATEGIES.iter().map(|s| s.to_string()));
        } else if s == "dqn" || ALL_BUILTIN.contains(&s) {
            out.push(s.to_owned());
        } else if let Some(spec) = OracleSpec::parse(s) {
            out.push(oracle_name(spec, model)?);
        } else {
            return Err(bad_input(format!(
                "--strategy {s}: unknown (expected all, dqn or one of {})",
                ALL_BUILTIN.join(", ")
            )));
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

pub fn policy_factory(name: &str, model: Option<&Path>) -> Result<Factory> {
    if name == "dqn" {
        let path = model.ok_or_else(|| bad_input("--strategy dqn: needs --model"))?;
        let policy = Arc::new(DqnPolicy::load(path).map_err(bad_input)?);
        return Ok(Box::new(move || {
            Box::new((*policy).clone()) as Box<dyn ReplanPolicy>
        }));
    }
    build_rule(name).ok_or_else(|| bad_input(format!("--strategy {name}: unknown")))?;
    let name = name.to_owned();
    Ok(Box::new(move || {
        build_rule(&name).unwrap_or_else(|| Box::new(replan_pomdp::strategies::NoReplan))
    }))
}

/// Checks an `oracle...` name (its continuation must be a rule or `dqn` with a model) and
/// returns its canonical form.
fn oracle_name(
    spec: std::result::Result<OracleSpec, String>,
    model: Option<&Path>,
) -> Result<String> {
    let spec = spec.map_err(|e| bad_input(format!("--strategy {e}")))?;
    let c = spec.continuation.as_str();
    if !(c == "dqn" || ALL_BUILTIN.contains(&c)) {
        return Err(bad_input(format!(
            "--strategy {}: continue={c} is unknown (expected dqn or one of {})",
            spec.name(),
            ALL_BUILTIN.join(", ")
        )));
    }
    if c == "dqn" && model.is_none() {
        return Err(bad_input(format!(
            "--strategy {}: needs --model (a model.safetensors or an SB3 zip)",
            spec.name()
        )));
    }
    Ok(spec.name())
}

/// The oracle of a checked strategy name, if it is one (`replan_eval::run_oracle_cell` runs it
/// with the factory of its continuation).
pub fn oracle_of(name: &str) -> Option<OracleSpec> {
    OracleSpec::parse(name).and_then(|r| r.ok())
}

/// The policy a strategy name runs: the name itself, or an oracle's continuation.
pub fn policy_name(name: &str) -> String {
    oracle_of(name).map_or_else(|| name.to_owned(), |o| o.continuation)
}
