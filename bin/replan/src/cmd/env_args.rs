//! The environment flags (map, planners, scenario, preset, random source): one clap group that
//! every subcommand running episodes flattens in, turned into the library's typed
//! `replan_pomdp::EnvLayer`; defaults are the library's (`EnvSpec::default`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_pomdp::{EnvLayer, EnvText};

use crate::failure::setting_error;

#[derive(Debug, Args)]
pub struct EnvArgs {
    /// Map: a pillar count (4, 9, 16, 25, 32) or a ROS map YAML path; `eval` and `tune` take a
    /// comma list (e.g. 9,16,25) [default: the --scenario file's map, else 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner: dwa or mpc [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// Scenario TOML; its `map` is used unless --map is given, and a different --map is an
    /// error [default: the paper's scenario of the map, or one derived from a YAML map's size].
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Random source: chacha or numpy (the original's NumPy streams, so seed s is the paper's
    /// scenario s) [default: a --scenario-set's, else chacha].
    #[arg(long)]
    pub rng: Option<String>,
}

impl EnvArgs {
    /// The typed layer of one map (a comma list is refused).
    pub fn layer(&self) -> Result<EnvLayer> {
        self.layer_of(self.map.as_deref())
    }

    /// The typed layer without the map, and the map list as written (`None`: not given).
    pub fn layer_and_maps(&self) -> Result<(EnvLayer, Option<Vec<String>>)> {
        let maps = self
            .map
            .as_ref()
            .map(|m| m.split(',').map(|s| s.trim().to_owned()).collect());
        Ok((self.layer_of(None)?, maps))
    }

    fn layer_of(&self, map: Option<&str>) -> Result<EnvLayer> {
        let layer = EnvLayer::parse(EnvText {
            map,
            global: self.global.as_deref(),
            local: self.local.as_deref(),
            preset: self.preset.as_deref(),
            rng: self.rng.as_deref(),
        })
        .map_err(setting_error)?;
        Ok(EnvLayer {
            scenario: self.scenario.clone(),
            ..layer
        })
    }
}
