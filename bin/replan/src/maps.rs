//! `--map` (a built-in pillar count or a ROS map YAML) and its scenario, as input errors naming
//! the flag. The resolution itself is `nav_agents::ResolvedMap`, shared with the Python package.

use std::path::PathBuf;

use anyhow::Result;
use nav_agents::{MapArgError, Scenario};

use crate::failure::bad_input;

pub use nav_agents::ResolvedMap;

/// `--map 16` or `--map path/to/map.yaml`.
pub fn resolve_map(arg: &str) -> Result<ResolvedMap> {
    ResolvedMap::from_arg(arg).map_err(|e| match e {
        MapArgError::Ros(e) => bad_input(e),
        e => bad_input(format!("--map {arg}: {e}")),
    })
}

/// Comma-separated `--map 9,16,25`.
pub fn resolve_maps(arg: &str) -> Result<Vec<ResolvedMap>> {
    arg.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(resolve_map)
        .collect()
}

/// The scenario of a map: `--scenario FILE` when given, else the paper's scenario of that
/// pillar count, else the paper's 16-pillar scenario with the map replaced.
pub fn scenario_for(map: &ResolvedMap, file: Option<&PathBuf>) -> Result<Scenario> {
    map.scenario(file.map(PathBuf::as_path)).map_err(bad_input)
}
