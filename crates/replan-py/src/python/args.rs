//! Python arguments to the Rust half's types, each error naming its keyword.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyList, PyString, PyTuple};

use crate::error::ArgError;
use crate::spec::EnvArgs;

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A map: a pillar count or a ROS map YAML path (str or path-like).
pub fn map_arg(obj: &Bound<'_, PyAny>) -> Result<String, ArgError> {
    if !obj.is_instance_of::<PyBool>()
        && let Ok(n) = obj.extract::<i64>()
    {
        return Ok(n.to_string());
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(s.to_string());
    }
    if let Ok(p) = obj.extract::<std::path::PathBuf>() {
        return Ok(p.to_string_lossy().into_owned());
    }
    Err(ArgError::new(
        "map",
        format!(
            "expected a pillar count ({:?}) or a ROS map YAML path, got a {}",
            nav_world::PILLAR_COUNTS,
            type_name(obj)
        ),
    ))
}

/// One map or a list/tuple of maps.
pub fn maps_arg(obj: &Bound<'_, PyAny>) -> Result<Vec<String>, ArgError> {
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        // One past the cap is enough for check_maps to refuse a huge list.
        let maps = obj
            .try_iter()
            .map_err(|e| ArgError::new("map", e))?
            .take(crate::eval::MAX_MAPS + 1)
            .map(|m| map_arg(&m.map_err(|e| ArgError::new("map", e))?))
            .collect::<Result<Vec<_>, _>>()?;
        if maps.is_empty() {
            return Err(ArgError::new("map", "expected at least one map"));
        }
        return Ok(maps);
    }
    Ok(vec![map_arg(obj)?])
}

/// A seed: an integer in [0, 2**64).
pub fn seed_arg(arg: &'static str, obj: &Bound<'_, PyAny>) -> Result<u64, ArgError> {
    if !obj.is_instance_of::<PyBool>() {
        if let Ok(s) = obj.extract::<u64>() {
            return Ok(s);
        }
        if let Ok(s) = obj.extract::<i64>() {
            return Err(ArgError::new(
                arg,
                format!("expected a non-negative integer, got {s}"),
            ));
        }
    }
    let shown = obj
        .repr()
        .map_or_else(|_| type_name(obj), |r| r.to_string());
    Err(ArgError::new(
        arg,
        format!("expected a non-negative integer below 2**64, got {shown}"),
    ))
}

/// A count (`num_envs`, `threads`): a positive integer.
pub fn count_arg(arg: &'static str, obj: &Bound<'_, PyAny>) -> Result<usize, ArgError> {
    match obj.extract::<i64>() {
        Ok(n) if n >= 1 && !obj.is_instance_of::<PyBool>() => Ok(n as usize),
        _ => {
            let shown = obj
                .repr()
                .map_or_else(|_| type_name(obj), |r| r.to_string());
            Err(ArgError::new(
                arg,
                format!("expected a positive integer, got {shown}"),
            ))
        }
    }
}

/// An optional count (`None` for the default).
pub fn opt_count_arg(
    arg: &'static str,
    obj: Option<&Bound<'_, PyAny>>,
) -> Result<Option<usize>, ArgError> {
    match obj {
        Some(o) if !o.is_none() => count_arg(arg, o).map(Some),
        _ => Ok(None),
    }
}

/// An optional seed (`None` continues the environment's sequence).
pub fn opt_seed_arg(
    arg: &'static str,
    obj: Option<&Bound<'_, PyAny>>,
) -> Result<Option<u64>, ArgError> {
    match obj {
        Some(o) if !o.is_none() => seed_arg(arg, o).map(Some),
        _ => Ok(None),
    }
}

/// An action: an integer (Python or NumPy); the range is checked by the environment.
pub fn action_arg(arg: &'static str, obj: &Bound<'_, PyAny>) -> Result<i64, ArgError> {
    obj.extract::<i64>().map_err(|_| {
        let shown = obj
            .repr()
            .map_or_else(|_| type_name(obj), |r| r.to_string());
        ArgError::new(arg, format!("expected 0 (keep) or 1 (replan), got {shown}"))
    })
}

/// The environment keywords shared by `Env`, `VecEnv` and `evaluate`.
pub fn env_args(
    map: Option<String>,
    global_planner: Option<&str>,
    local_planner: Option<&str>,
    preset: Option<&str>,
    rng: Option<&str>,
    scenario: Option<std::path::PathBuf>,
) -> EnvArgs {
    EnvArgs {
        map,
        global_planner: global_planner.map(str::to_owned),
        local_planner: local_planner.map(str::to_owned),
        preset: preset.map(str::to_owned),
        rng: rng.map(str::to_owned),
        scenario,
    }
}
