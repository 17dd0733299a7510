//! `replan scenarios`: the accepted scenarios of a range of episode seeds, written as a scenario
//! set (TOML) that `replan eval --scenario-set` evaluates exactly.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use nav_agents::{MapRef, ScenarioSet};
use replan_eval::write_atomic;
use replan_pomdp::{EnvSpec, Preset, RngSource};
use replan_run::draw_scenario_set;

use super::Common;
use super::threads::env_pool;
use crate::failure::bad_input;
use crate::maps::{env_spec, resolve_env};
use crate::output::{print_text, progress};

#[derive(Debug, Args)]
pub struct ScenariosArgs {
    /// The map: a pillar count or a ROS map YAML path [default: the --scenario file's map,
    /// else 16].
    #[arg(long)]
    pub map: Option<String>,
    /// First episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of episode seeds (--seed to --seed + episodes - 1).
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    /// Random source: chacha (default) or numpy (the original's NumPy streams, so seed s is
    /// the original's scenario s).
    #[arg(long, default_value = "chacha")]
    pub rng: String,
    /// Scenario TOML (default: the paper's scenario of the map).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Global planner of the feasibility loop.
    #[arg(long = "global", default_value = "dijkstra")]
    pub global: String,
    /// Local planner (only its streams' seeding matters here).
    #[arg(long = "local", default_value = "dwa")]
    pub local: String,
    /// Fidelity preset: original (default) or fixed.
    #[arg(long, default_value = "original")]
    pub preset: String,
    /// The scenario set file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing --out file.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: ScenariosArgs, common: &Common) -> Result<()> {
    if a.episodes == 0 {
        return Err(bad_input("--episodes: expected at least 1"));
    }
    let end = a
        .seed
        .checked_add(a.episodes)
        .ok_or_else(|| bad_input("--seed + --episodes overflows u64"))?;
    let rng = rng_source(&a.rng)?;
    if a.out.exists() && !a.force {
        return Err(bad_input(format!(
            "--out {}: file exists (pass --force to overwrite it)",
            a.out.display()
        )));
    }
    // The scenario file's map unless --map is given (a contradiction is an error).
    let spec = EnvSpec {
        rng,
        ..env_spec(
            a.map.as_deref(),
            a.scenario.as_ref(),
            super::global_kind(&a.global)?,
            super::local_kind(&a.local)?,
            a.preset
                .parse::<Preset>()
                .map_err(|e| bad_input(format!("--preset: {e}")))?,
        )
    };
    let resolved = resolve_env(&spec)?;
    let (map, scenario, env) = (&resolved.map, &resolved.scenario, &resolved.config);
    let seeds: Vec<u64> = (a.seed..end).collect();
    let pool = env_pool(common.threads)?;
    let bar = progress(a.episodes, "scenarios", common.quiet);
    let set = draw_scenario_set(
        env,
        scenario,
        resolved.layer.clone(),
        map.source.clone(),
        &seeds,
        &pool,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    write_atomic(&a.out, set.to_toml_string().as_bytes())?;
    print_text(&format!(
        "{} scenarios of map {} (seeds {}..={}, rng {rng}) in {}",
        set.episodes.len(),
        map.label,
        a.seed,
        end - 1,
        a.out.display()
    ))
}

/// `--rng NAME`, as an input error naming the flag.
pub fn rng_source(name: &str) -> Result<RngSource> {
    name.parse().map_err(|e| bad_input(format!("--rng: {e}")))
}

/// `--scenario-set FILE`: the set and its map as a `--map` argument (a relative map path is
/// relative to the set file's folder).
pub fn load_set(path: Option<&Path>) -> Result<Option<(ScenarioSet, String)>> {
    let Some(path) = path else { return Ok(None) };
    let set = ScenarioSet::from_toml_file(path).map_err(bad_input)?;
    let map = match &set.map {
        MapRef::Pillars(n) => n.to_string(),
        MapRef::Path(_) => {
            let dir = path.parent().unwrap_or(Path::new("."));
            set.map
                .resolve(dir)
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        }
    };
    Ok(Some((set, map)))
}
