//! Strategy names -> policy factories (the rule strategies and the DQN).

use std::path::Path;
use std::sync::Arc;

use anyhow::Result;
use replan_dqn::DqnPolicy;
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
