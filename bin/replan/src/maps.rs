//! `--map` and `--scenario` values: thin wrappers over `replan_pomdp::EnvSpec`, which owns map
//! loading and scenario resolution; errors name the flag and exit 2.

use std::path::PathBuf;

use anyhow::Result;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_pomdp::{EnvSpec, LoadedMap, Preset, ResolvedEnv, map_ref_from_arg};

use crate::failure::bad_input;

/// `--map 16` or `--map path/to/map.yaml`, loaded.
pub fn resolve_map(arg: &str) -> Result<LoadedMap> {
    LoadedMap::load(&map_ref_from_arg(arg)).map_err(|e| bad_input(format!("--map {arg}: {e}")))
}

/// The environment of one `--map` value (or of the scenario file's map when `map` is `None`).
pub fn env_spec(
    map: Option<&str>,
    scenario: Option<&PathBuf>,
    global: GlobalPlannerKind,
    local: LocalPlannerKind,
    preset: Preset,
) -> EnvSpec {
    EnvSpec {
        map: map.map(map_ref_from_arg),
        scenario: scenario.cloned(),
        global,
        local,
        preset,
        ..EnvSpec::default()
    }
}

/// Resolves a spec; errors name `--map` or `--scenario`.
pub fn resolve_env(spec: &EnvSpec) -> Result<ResolvedEnv> {
    spec.resolve().map_err(|e| {
        let flag = match (&spec.map, &spec.scenario) {
            (_, Some(f)) => format!("--scenario {}", f.display()),
            (Some(nav_agents::MapRef::Pillars(n)), None) => format!("--map {n}"),
            (Some(nav_agents::MapRef::Path(p)), None) => format!("--map {p}"),
            (None, None) => "--map".to_owned(),
        };
        bad_input(format!("{flag}: {e}"))
    })
}
