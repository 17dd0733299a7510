//! TEMPORARY resolution of the environment arguments (map, planners, preset, scenario, rng)
//! into an environment configuration, as `replan eval` resolves its flags. It goes away when the
//! library's `EnvSpec` lands (issue 9): the bindings will then only translate keyword arguments
//! into an `EnvSpec` and call the library.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nav_agents::{MapRef, Scenario};
use nav_world::{PILLAR_COUNTS, StaticLayer, load_ros_map, pillar_map};
use replan_pomdp::{EnvConfig, Fidelity};

use crate::error::ArgError;

/// The environment arguments as the user gave them (CLI spellings).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvArgs {
    /// A pillar count (`16`) or a ROS map YAML path.
    pub map: String,
    /// `dijkstra`, `prm` or `rrt-star`.
    pub global_planner: String,
    /// `dwa` or `mpc`.
    pub local_planner: String,
    /// `original` or `fixed`.
    pub preset: String,
    /// `chacha` (`numpy` is wired by the NumPy-stream work).
    pub rng: String,
    /// A scenario TOML; default: the paper's scenario of the map.
    pub scenario: Option<PathBuf>,
}

impl Default for EnvArgs {
    fn default() -> Self {
        Self {
            map: "16".into(),
            global_planner: "dijkstra".into(),
            local_planner: "dwa".into(),
            preset: "original".into(),
            rng: "chacha".into(),
            scenario: None,
        }
    }
}

/// Everything an environment is built from.
#[derive(Debug, Clone)]
pub struct ResolvedEnv {
    /// The map's label in tables (`16`, or the YAML's stem).
    pub map_label: String,
    pub scenario: Scenario,
    pub layer: Arc<StaticLayer>,
    pub config: EnvConfig,
}

/// The random sources `rng` accepts.
pub const RNG_SOURCES: [&str; 2] = ["chacha", "numpy"];

impl EnvArgs {
    /// Checks every argument and loads the map and scenario.
    ///
    /// # Errors
    /// [`ArgError`] naming the argument at fault.
    pub fn resolve(&self) -> Result<ResolvedEnv, ArgError> {
        let global = self
            .global_planner
            .parse()
            .map_err(|e| ArgError::new("global_planner", e))?;
        let local = self
            .local_planner
            .parse()
            .map_err(|e| ArgError::new("local_planner", e))?;
        let fidelity = Fidelity::preset(&self.preset).ok_or_else(|| {
            ArgError::new(
                "preset",
                format!(
                    "unknown preset {:?}; expected original or fixed",
                    self.preset
                ),
            )
        })?;
        match self.rng.as_str() {
            "chacha" => {}
            "numpy" => {
                return Err(ArgError::new(
                    "rng",
                    "\"numpy\" (the original's NumPy streams) is not available in this build; expected chacha",
                ));
            }
            other => {
                return Err(ArgError::new(
                    "rng",
                    format!("unknown random source {other:?}; expected one of chacha, numpy"),
                ));
            }
        }
        let (map_label, grid, source) = resolve_map(&self.map)?;
        let mut scenario = match &self.scenario {
            Some(f) => Scenario::from_toml_file(f).map_err(|e| ArgError::new("scenario", e))?,
            None => match source {
                MapRef::Pillars(n) => Scenario::builtin_for_pillars(n),
                MapRef::Path(_) => None,
            }
            .or_else(|| Scenario::builtin_for_pillars(16))
            .ok_or_else(|| ArgError::new("scenario", "the built-in scenario is missing"))?,
        };
        scenario.map = source;
        Ok(ResolvedEnv {
            map_label,
            scenario,
            layer: Arc::new(StaticLayer::new(grid)),
            config: EnvConfig {
                global,
                local,
                fidelity,
                ..EnvConfig::default()
            },
        })
    }
}

fn resolve_map(arg: &str) -> Result<(String, nav_world::OccupancyGrid, MapRef), ArgError> {
    if let Ok(n) = arg.parse::<u32>() {
        let grid = pillar_map(n).ok_or_else(|| {
            ArgError::new(
                "map",
                format!("no built-in map with {n} pillars (expected one of {PILLAR_COUNTS:?} or a ROS map YAML path)"),
            )
        })?;
        return Ok((n.to_string(), grid, MapRef::Pillars(n)));
    }
    let path = Path::new(arg);
    if !path.exists() {
        return Err(ArgError::new(
            "map",
            format!("{arg:?} is not a pillar count ({PILLAR_COUNTS:?}) and no such file"),
        ));
    }
    let map = load_ros_map(path).map_err(|e| ArgError::new("map", e))?;
    let label = path
        .parent()
        .and_then(|p| p.file_name())
        .filter(|_| path.file_stem().is_some_and(|s| s == "map"))
        .or(path.file_stem())
        .map_or_else(|| arg.to_owned(), |s| s.to_string_lossy().into_owned());
    Ok((label, map.grid, MapRef::Path(arg.to_owned())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(f: impl FnOnce(&mut EnvArgs)) -> EnvArgs {
        let mut a = EnvArgs::default();
        f(&mut a);
        a
    }

    #[test]
    fn defaults_resolve_to_the_papers_16_pillar_setup() {
        let r = EnvArgs::default().resolve().unwrap();
        assert_eq!(r.map_label, "16");
        assert_eq!(r.config, EnvConfig::default());
        assert_eq!(r.scenario.map, MapRef::Pillars(16));
    }

    #[test]
    fn every_bad_argument_is_named() {
        let cases = [
            (args(|a| a.map = "17".into()), "map"),
            (args(|a| a.map = "no/such.yaml".into()), "map"),
            (
                args(|a| a.global_planner = "astar".into()),
                "global_planner",
            ),
            (args(|a| a.local_planner = "teb".into()), "local_planner"),
            (args(|a| a.preset = "paperish".into()), "preset"),
            (args(|a| a.rng = "pcg".into()), "rng"),
            (
                args(|a| a.scenario = Some("no/such/scenario.toml".into())),
                "scenario",
            ),
        ];
        for (a, arg) in cases {
            let e = a.resolve().unwrap_err();
            assert_eq!(e.arg, arg);
            let line = e.to_string();
            assert!(line.starts_with(&format!("{arg}: ")), "{line}");
            assert!(!line.contains('\n'), "{line}");
        }
    }
}
