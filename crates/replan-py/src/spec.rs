//! The environment arguments (map, planners, preset, scenario, rng) resolved once by
//! `replan_pomdp::EnvSpec::resolve`, the resolver `replan eval` and `replan train` use (so the
//! same map rules hold: a scenario file's map unless a map is given, a YAML map's derived
//! scenario); only the argument names in the errors are the bindings' own.

use std::path::PathBuf;
use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::StaticLayer;
use nav_world::numpy::LEGACY_SEED_LIMIT;
use replan_pomdp::{
    DEFAULT_PILLARS, EnvConfig, EnvLayer, EnvSpecError, EnvText, Preset, RngSource,
    map_ref_from_arg,
};

use crate::error::ArgError;

/// The environment arguments as the user gave them (CLI spellings); `None`: not given, the
/// library's default (`replan_pomdp::EnvSpec::default`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnvArgs {
    /// A pillar count (`16`) or a ROS map YAML path; default: the scenario file's map, else 16.
    pub map: Option<String>,
    /// `dijkstra`, `prm` or `rrt-star`.
    pub global_planner: Option<String>,
    /// `dwa` or `mpc`.
    pub local_planner: Option<String>,
    /// `original` or `fixed`.
    pub preset: Option<String>,
    /// `chacha` (our streams) or `numpy` (the original's NumPy streams, seeds below 2^32).
    pub rng: Option<String>,
    /// A scenario TOML; default: the paper's scenario of the map.
    pub scenario: Option<PathBuf>,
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

impl ResolvedEnv {
    /// Checks that `seed` is an episode seed of this environment's random source (NumPy's
    /// streams take seeds below 2^32), naming `arg` otherwise.
    ///
    /// # Errors
    /// [`ArgError`] on `arg`.
    pub fn check_seed(&self, arg: &'static str, seed: u64) -> Result<(), ArgError> {
        check_seed(self.config.rng, arg, seed)
    }
}

/// See [`ResolvedEnv::check_seed`].
pub(crate) fn check_seed(rng: RngSource, arg: &'static str, seed: u64) -> Result<(), ArgError> {
    if rng == RngSource::NumPy && seed >= LEGACY_SEED_LIMIT {
        return Err(ArgError::new(
            arg,
            format!("{seed}: rng=\"numpy\" takes seeds below 2**32 (NumPy's seed range)"),
        ));
    }
    Ok(())
}

impl EnvArgs {
    /// Checks every argument and loads the map and scenario.
    ///
    /// # Errors
    /// [`ArgError`] naming the argument at fault.
    pub fn resolve(&self) -> Result<ResolvedEnv, ArgError> {
        if let Some(p) = self
            .preset
            .as_deref()
            .filter(|p| p.parse::<Preset>().is_err())
        {
            return Err(ArgError::new(
                "preset",
                format!("{p}: expected original or fixed"),
            ));
        }
        let layer = EnvLayer::parse(EnvText {
            map: None,
            global: self.global_planner.as_deref(),
            local: self.local_planner.as_deref(),
            preset: self.preset.as_deref(),
            rng: self.rng.as_deref(),
        })?;
        let spec = EnvLayer {
            map: self.map.as_deref().map(map_ref_from_arg),
            scenario: self.scenario.clone(),
            ..layer
        }
        .finish();
        let env = spec.resolve().map_err(|e| self.arg_error(e))?;
        Ok(ResolvedEnv {
            layer: env.layer,
            map_label: env.label,
            scenario: env.scenario,
            config: env.config,
        })
    }

    /// The keyword a resolution error is about: the scenario file's own errors and its points
    /// are `scenario`, the rest (the map does not load, is too small, or is not the file's) `map`.
    fn arg_error(&self, e: EnvSpecError) -> ArgError {
        match e {
            EnvSpecError::Scenario(_)
            | EnvSpecError::OutsideMap { .. }
            | EnvSpecError::Unreachable { .. }
                if self.scenario.is_some() =>
            {
                ArgError::new("scenario", e)
            }
            EnvSpecError::UnknownPillars(_) => {
                let default = DEFAULT_PILLARS.to_string();
                let map = self.map.as_deref().unwrap_or(&default);
                ArgError::new("map", format!("{map}: {e}"))
            }
            e => ArgError::new("map", e),
        }
    }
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
        assert_eq!(r.scenario.map, nav_agents::MapRef::Pillars(16));
        let numpy = EnvArgs {
            rng: Some("numpy".into()),
            ..EnvArgs::default()
        }
        .resolve()
        .unwrap();
        assert_eq!(numpy.config.rng, RngSource::NumPy);
        assert!(numpy.check_seed("seed", (1 << 32) - 1).is_ok());
        assert_eq!(numpy.check_seed("seed", 1 << 32).unwrap_err().arg, "seed");
        assert!(r.check_seed("seed", u64::MAX).is_ok());
    }

    #[test]
    fn every_bad_argument_is_named() {
        let cases = [
            (args(|a| a.map = Some("17".into())), "map"),
            (args(|a| a.map = Some("no/such.yaml".into())), "map"),
            (
                args(|a| a.global_planner = Some("astar".into())),
                "global_planner",
            ),
            (
                args(|a| a.local_planner = Some("teb".into())),
                "local_planner",
            ),
            (args(|a| a.preset = Some("paperish".into())), "preset"),
            (args(|a| a.rng = Some("pcg".into())), "rng"),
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
