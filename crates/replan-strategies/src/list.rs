//! The one parser of strategy lists (`all`, a name, or a comma list), used by the CLI, experiment
//! files and the Python package alike. Every entry comes out canonical (the table label), in
//! order, each once; errors name the `strategy` setting, and front ends spell it.

use std::collections::BTreeSet;

use replan_pomdp::SettingError;

use crate::oracle_spec::OracleSpec;
use crate::rules::RULE_STRATEGIES;
use crate::spec::{SpecError, StrategySpec, split_strategies};

/// The setting every message of this module names.
pub const STRATEGY_SETTING: &str = "strategy";

/// What a learned `dqn` entry needs, as every message says it.
fn needs_model() -> String {
    format!(
        "needs {} (a model.safetensors or an SB3 zip)",
        SettingError::refer("model")
    )
}

/// A strategy string that does not parse, as an error of the `strategy` setting; `written` is
/// the entry as given.
pub fn spec_setting_error(written: &str, e: SpecError) -> SettingError {
    match e {
        SpecError::Unknown { .. } => SettingError::new(
            STRATEGY_SETTING,
            written,
            format!(
                "unknown (expected all, dqn or one of {})",
                StrategySpec::names().join(", ")
            ),
        ),
        SpecError::Bt(e) => SettingError::new(STRATEGY_SETTING, written, e.to_string()),
        SpecError::Param { strategy, message } => {
            SettingError::new(STRATEGY_SETTING, strategy, message)
        }
    }
}

/// `all`, a name, or a comma list as canonical strategy strings, in order, each once.
/// `has_model`: a model is given, so `dqn` (and an oracle continuing with it) is allowed.
///
/// # Errors
/// The first entry that does not parse, an empty list, `dqn` without a model.
pub fn parse_strategy_list(arg: &str, has_model: bool) -> Result<Vec<String>, SettingError> {
    let mut out: Vec<String> = Vec::new();
    for s in split_strategies(arg) {
        if s == "all" {
            out.extend(RULE_STRATEGIES.iter().map(|s| s.to_string()));
        } else if s == "dqn" {
            out.push(s);
        } else if let Some(spec) = OracleSpec::parse(&s) {
            out.push(oracle_name(spec, has_model)?);
        } else {
            let spec: StrategySpec = s.parse().map_err(|e| spec_setting_error(&s, e))?;
            out.push(spec.to_string());
        }
    }
    if out.is_empty() {
        return Err(SettingError::bare(
            STRATEGY_SETTING,
            "expected at least one strategy",
        ));
    }
    if out.iter().any(|s| s == "dqn") && !has_model {
        return Err(SettingError::new(STRATEGY_SETTING, "dqn", needs_model()));
    }
    let mut seen = BTreeSet::new();
    out.retain(|s| seen.insert(s.clone()));
    Ok(out)
}

/// Checks an `oracle...` name (its continuation must be a strategy other than an oracle, or
/// `dqn` with a model) and returns its canonical form.
fn oracle_name(
    spec: Result<OracleSpec, SpecError>,
    has_model: bool,
) -> Result<String, SettingError> {
    let mut spec = spec.map_err(|e| spec_setting_error("oracle", e))?;
    let name = spec.name();
    if spec.continuation == "dqn" {
        if !has_model {
            return Err(SettingError::new(STRATEGY_SETTING, name, needs_model()));
        }
        return Ok(name);
    }
    let p: StrategySpec = spec.continuation.parse().map_err(|e| match e {
        SpecError::Unknown { .. } => SettingError::new(
            STRATEGY_SETTING,
            &name,
            format!(
                "continue={} is unknown (expected dqn or one of {})",
                spec.continuation,
                StrategySpec::names().join(", ")
            ),
        ),
        e => SettingError::new(STRATEGY_SETTING, &name, format!("continue={e}")),
    })?;
    spec.continuation = p.to_string();
    Ok(spec.name())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flag(e: &SettingError) -> String {
        e.spelled(&|s| format!("--{s}"))
    }

    #[test]
    fn lists_expand_canonically_and_once() {
        let v = parse_strategy_list("all,time-based, stuck-based:stuck_time=3", false).unwrap();
        assert_eq!(v, RULE_STRATEGIES.to_vec());
        let v = parse_strategy_list("oracle,nav2-rate:hz=2.0,dqn", true).unwrap();
        assert_eq!(v, ["oracle:continue=time-based", "nav2-rate:hz=2", "dqn"]);
    }

    #[test]
    fn errors_name_the_strategy_setting() {
        let e = parse_strategy_list("dqn", false).unwrap_err();
        assert_eq!(
            flag(&e),
            "--strategy dqn: needs --model (a model.safetensors or an SB3 zip)"
        );
        let e = parse_strategy_list("wat", false).unwrap_err();
        assert!(flag(&e).starts_with("--strategy wat: unknown (expected all, dqn or one of"));
        let e = parse_strategy_list(" , ", false).unwrap_err();
        assert_eq!(flag(&e), "--strategy: expected at least one strategy");
        let e = parse_strategy_list("oracle:continue=wat", false).unwrap_err();
        assert!(
            flag(&e).starts_with("--strategy oracle:continue=wat: continue=wat is unknown"),
            "{e}"
        );
        let e = parse_strategy_list("oracle:horizon=0", false).unwrap_err();
        assert!(
            flag(&e).starts_with("--strategy oracle:horizon=0: horizon="),
            "{e}"
        );
        let e = parse_strategy_list("nav2-rate:hz=0", false).unwrap_err();
        assert!(flag(&e).starts_with("--strategy nav2-rate: "), "{e}");
    }
}
