//! The flags of one environment (map, planners, scenario, preset, random source), shared by the
//! subcommands that run a single map; resolved through `Settings::pick` so each value's source
//! is recorded.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_pomdp::{EnvSpec, Preset, map_label};
use replan_run::{Settings, Source};

use crate::failure::bad_input;
use crate::maps::env_spec;

#[derive(Debug, Args)]
pub struct EnvArgs {
    /// One map: a pillar count or a ROS map YAML path [default: the --scenario file's map,
    /// else 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner: dwa or mpc [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// Scenario TOML; its `map` is used unless --map is given [default: the paper's scenario
    /// of the map, or one derived from a YAML map's size].
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Random source: chacha or numpy (the original's NumPy streams) [default: chacha].
    #[arg(long)]
    pub rng: Option<String>,
}

impl EnvArgs {
    /// The environment: flags over defaults, the scenario file giving the map when --map is
    /// not given.
    pub fn spec(&self, settings: &mut Settings) -> Result<EnvSpec> {
        if self.map.as_deref().is_some_and(|m| m.contains(',')) {
            return Err(bad_input(format!(
                "--map {}: expected one map",
                self.map.as_deref().unwrap_or_default()
            )));
        }
        let flag = |v: &Option<String>| v.clone();
        let global: GlobalPlannerKind = settings
            .pick("global", flag(&self.global), None, "dijkstra".to_owned())
            .parse()
            .map_err(|e| bad_input(format!("--global: {e}")))?;
        let local: LocalPlannerKind = settings
            .pick("local", flag(&self.local), None, "dwa".to_owned())
            .parse()
            .map_err(|e| bad_input(format!("--local: {e}")))?;
        let preset: Preset = settings
            .pick("preset", flag(&self.preset), None, "original".to_owned())
            .parse()
            .map_err(|e| bad_input(format!("--preset: {e}")))?;
        let rng_name = settings.pick("rng", flag(&self.rng), None, "chacha".to_owned());
        let mut spec = env_spec(
            self.map.as_deref(),
            self.scenario.as_ref(),
            global,
            local,
            preset,
        );
        spec.rng = super::scenarios::rng_source(&rng_name)?;
        let map = spec
            .map_ref()
            .map_err(|e| bad_input(format!("--scenario: {e}")))?;
        let from = match (&self.map, &self.scenario) {
            (Some(_), _) => Source::Flag,
            (None, Some(f)) => Source::File(f.clone()),
            (None, None) => Source::Default,
        };
        settings.record("map", &map_label(&map), from);
        if let Some(f) = &self.scenario {
            settings.record("scenario", f, Source::Flag);
        }
        Ok(spec)
    }
}
