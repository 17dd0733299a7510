//! Strategy lists as evaluation rows: each canonical label with its policy (an oracle's
//! continuation) and oracle. The list itself is parsed by `replan_strategies::parse_strategy_list`.

use std::path::Path;

use replan_pomdp::SettingError;
use replan_strategies::{OracleSpec, parse_strategy_list};

use crate::eval_job::StrategyRow;
use crate::experiment::PolicySpec;

/// The row of one canonical strategy label: its policy (an oracle's continuation) and oracle.
fn row(label: String, model: Option<&Path>) -> StrategyRow {
    let oracle = OracleSpec::parse(&label).and_then(Result::ok);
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

/// The rows of a strategy list (and the `model` for `dqn`).
///
/// # Errors
/// The list's first bad entry, naming the `strategy` setting.
pub fn strategy_rows(arg: &str, model: Option<&Path>) -> Result<Vec<StrategyRow>, SettingError> {
    Ok(parse_strategy_list(arg, model.is_some())?
        .into_iter()
        .map(|label| row(label, model))
        .collect())
}

/// Exactly one strategy row; `setting` names the setting in messages (`continue_with` ...).
///
/// # Errors
/// A bad entry, a list of more than one, or `all`.
pub fn one_strategy_row(
    arg: &str,
    setting: &'static str,
    model: Option<&Path>,
) -> Result<StrategyRow, SettingError> {
    let mut rows = strategy_rows(arg, model).map_err(|e| e.for_setting(setting))?;
    if rows.len() != 1 || arg.trim() == "all" {
        return Err(SettingError::new(
            setting,
            arg,
            "expected exactly one strategy",
        ));
    }
    Ok(rows.remove(0))
}
