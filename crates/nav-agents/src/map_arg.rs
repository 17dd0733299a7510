//! A map as front ends take it (`--map 16`, `map="floor.yaml"`): a built-in pillar count or a
//! ROS map YAML path, resolved to its grid, its table label and the scenario it runs by default.
//! The CLI and the Python bindings both resolve maps here, so they accept and refuse the same.

use std::path::Path;
use std::sync::Arc;

use nav_world::{MapError, OccupancyGrid, PILLAR_COUNTS, StaticLayer, load_ros_map, pillar_map};

use crate::{MapRef, Scenario, ScenarioError};

/// A map argument that does not resolve (one line; the caller names the argument).
#[derive(Debug, thiserror::Error)]
pub enum MapArgError {
    /// An integer that is not one of the built-in pillar counts.
    #[error(
        "no built-in map with {0} pillars (expected one of {PILLAR_COUNTS:?} or a ROS map YAML path)"
    )]
    NoPillarMap(u32),
    /// Neither a pillar count nor an existing file.
    #[error("not a pillar count ({PILLAR_COUNTS:?}) and no such file")]
    NotFound,
    /// The YAML or its image does not load.
    #[error(transparent)]
    Ros(#[from] MapError),
}

/// A resolved map: its table label, the grid, and where it came from.
#[derive(Debug, Clone)]
pub struct ResolvedMap {
    /// `16`, or the YAML's stem (its folder's name for a file called `map.yaml`).
    pub label: String,
    pub grid: OccupancyGrid,
    pub source: MapRef,
}

impl ResolvedMap {
    /// `16` (a built-in pillar floor) or `path/to/map.yaml`.
    ///
    /// # Errors
    /// [`MapArgError`] when `arg` is neither.
    pub fn from_arg(arg: &str) -> Result<ResolvedMap, MapArgError> {
        if let Ok(n) = arg.parse::<u32>() {
            let grid = pillar_map(n).ok_or(MapArgError::NoPillarMap(n))?;
            return Ok(ResolvedMap {
                label: n.to_string(),
                grid,
                source: MapRef::Pillars(n),
            });
        }
        let path = Path::new(arg);
        if !path.exists() {
            return Err(MapArgError::NotFound);
        }
        let map = load_ros_map(path)?;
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

    /// The static layer (distance field, inflation) of the grid.
    pub fn layer(&self) -> Arc<StaticLayer> {
        Arc::new(StaticLayer::new(self.grid.clone()))
    }

    /// The map's scenario: `file` when given, else the paper's scenario of its pillar count,
    /// else the paper's 16-pillar scenario; its `map` is this map.
    ///
    /// # Errors
    /// [`ScenarioError`] when `file` does not load.
    pub fn scenario(&self, file: Option<&Path>) -> Result<Scenario, ScenarioError> {
        let mut sc = match file {
            Some(f) => Scenario::from_toml_file(f)?,
            None => match self.source {
                MapRef::Pillars(n) => Scenario::paper_or_sixteen(n),
                MapRef::Path(_) => Scenario::paper_or_sixteen(16),
            },
        };
        sc.map = self.source.clone();
        Ok(sc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pillar_counts_and_missing_files() {
        let m = ResolvedMap::from_arg("9").unwrap();
        assert_eq!((m.label.as_str(), &m.source), ("9", &MapRef::Pillars(9)));
        assert_eq!(m.scenario(None).unwrap().map, MapRef::Pillars(9));
        // 4 and 32 pillars have no paper scenario: the 16-pillar one on their map
        let s = ResolvedMap::from_arg("32").unwrap().scenario(None).unwrap();
        assert_eq!(s.map, MapRef::Pillars(32));
        assert!(matches!(
            ResolvedMap::from_arg("17"),
            Err(MapArgError::NoPillarMap(17))
        ));
        assert!(matches!(
            ResolvedMap::from_arg("no/such/map.yaml"),
            Err(MapArgError::NotFound)
        ));
    }
}
