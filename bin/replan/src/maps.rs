//! Resolving `--map` (a built-in pillar count or a ROS map YAML) and its scenario.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Result;
use nav_agents::{MapRef, Scenario};
use nav_world::{OccupancyGrid, PILLAR_COUNTS, StaticLayer, load_ros_map, pillar_map};

use crate::failure::bad_input;

/// A resolved map: its table label, the grid, and where it came from.
pub struct ResolvedMap {
    pub label: String,
    pub grid: OccupancyGrid,
    pub source: MapRef,
}

impl ResolvedMap {
    pub fn layer(&self) -> Arc<StaticLayer> {
        Arc::new(StaticLayer::new(self.grid.clone()))
    }
}

/// `--map 16` or `--map path/to/map.yaml`.
pub fn resolve_map(arg: &str) -> Result<ResolvedMap> {
    if let Ok(n) = arg.parse::<u32>() {
        let grid = pillar_map(n).ok_or_else(|| {
            bad_input(format!(
                "--map {arg}: no built-in map with {n} pillars (expected one of {PILLAR_COUNTS:?} or a ROS map YAML path)"
            ))
        })?;
        return Ok(ResolvedMap {
            label: n.to_string(),
            grid,
            source: MapRef::Pillars(n),
        });
    }
    let path = Path::new(arg);
    if !path.exists() {
        return Err(bad_input(format!(
            "--map {arg}: not a pillar count ({PILLAR_COUNTS:?}) and no such file"
        )));
    }
    let map = load_ros_map(path).map_err(bad_input)?;
    let label = path
        .parent()
        .and_then(|p| p.file_name())
        .filter(|_| path.file_stem().is_some_and(|s| s == "map"))
        .or(path.file_stem())
        .map_or_else(|| arg.to_owned(), |s| s.to_string_lossy().into_owned());
    Ok(ResolvedMap {
        label,
        grid: map.grid,
        source: MapRef::Path(arg.to_owned()),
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
    let mut sc = match file {
        Some(f) => Scenario::from_toml_file(f).map_err(bad_input)?,
        None => match map.source {
            MapRef::Pillars(n) => Scenario::builtin_for_pillars(n)
                .or_else(|| Scenario::builtin_for_pillars(16))
                .ok_or_else(|| anyhow::anyhow!("built-in scenario missing"))?,
            MapRef::Path(_) => Scenario::builtin_for_pillars(16)
                .ok_or_else(|| anyhow::anyhow!("built-in scenario missing"))?,
        },
    };
    sc.map = map.source.clone();
    Ok(sc)
}
