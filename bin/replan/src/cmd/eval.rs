//! `replan eval`: seeded episodes of (map x strategy) cells, the paper's table, a results folder.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use replan_eval::{
    Cell, EpisodeRecord, ResultsDir, SummaryOptions, Table, TableFormat, TimingRecord, run_cell,
};
use replan_pomdp::{EnvConfig, Fidelity};
use serde::Serialize;

use super::Common;
use super::plan::preset;
use super::threads::env_pool;
use crate::failure::bad_input;
use crate::maps::{resolve_maps, scenario_for};
use crate::output::{print_json, print_text, progress};
use crate::policies::{expand_strategies, policy_factory};

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Maps: pillar counts and/or ROS map YAML paths, comma-separated (e.g. 9,16,25).
    #[arg(long, default_value = "16")]
    pub map: String,
    /// Strategies: a name, a comma list, or `all` (no-replan, distance-based, stuck-based,
    /// time-based, time-with-patience). Also: random, dqn (needs --model), the Nav2 triggers
    /// (nav2-rate, nav2-distance, nav2-speed, nav2-path-expiring, nav2-path-invalid,
    /// nav2-consistent) and bt:FILE.xml. Parameters follow a colon: stuck-based:stuck_time=5,
    /// nav2-rate:hz=2.
    #[arg(long, default_value = "all")]
    pub strategy: String,
    /// Episodes per cell; seeds run from --seed to --seed + episodes - 1.
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    /// First episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long = "global", default_value = "dijkstra")]
    pub global: String,
    #[arg(long = "local", default_value = "dwa")]
    pub local: String,
    /// A DQN model for `--strategy dqn`: our model.safetensors or an SB3 zip (told by content).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Scenario TOML (default: the paper's scenario of the map).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original (default) or fixed.
    #[arg(long, default_value = "original")]
    pub preset: String,
    /// Results folder (default runs/eval-MAPS-GLOBAL-LOCAL-sSEED-nEPISODES).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing results folder.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Random source: chacha (default) or numpy (the original's NumPy streams, so seed s is
    /// the paper's scenario s). With --scenario-set the default is the set's.
    #[arg(long)]
    pub rng: Option<String>,
    /// A scenario set (from `replan scenarios`): evaluate exactly its scenarios, on its map and
    /// seeds (so not with --map, --seed or --episodes).
    #[arg(long, conflicts_with_all = ["map", "seed", "episodes"])]
    pub scenario_set: Option<PathBuf>,
}

/// What `config.resolved.toml` records: everything needed to rerun the evaluation.
#[derive(Debug, Serialize)]
struct ResolvedEval {
    command: &'static str,
    maps: Vec<String>,
    strategies: Vec<String>,
    episodes: u64,
    seed: u64,
    preset: String,
    model: Option<String>,
    scenario_set: Option<String>,
    env: EnvConfig,
    scenarios: Vec<nav_agents::Scenario>,
}

#[derive(Debug, Serialize)]
struct EvalJson<'a> {
    out: String,
    episodes_total: u64,
    results: &'a [replan_eval::Summary],
}

pub fn run(a: EvalArgs, common: &Common) -> Result<()> {
    if a.episodes == 0 {
        return Err(bad_input("--episodes: expected at least 1"));
    }
    let set = super::scenarios::load_set(a.scenario_set.as_deref())?;
    let (map_arg, seeds) = match &set {
        Some((s, map)) => (map.clone(), s.seeds()),
        None => (a.map.clone(), (a.seed..a.seed + a.episodes).collect()),
    };
    let rng = match (&a.rng, &set) {
        (Some(r), _) => super::scenarios::rng_source(r)?,
        (None, Some((s, _))) => super::scenarios::rng_source(&s.rng)?,
        (None, None) => replan_pomdp::RngSource::ChaCha,
    };
    if rng == replan_pomdp::RngSource::NumPy
        && seeds
            .iter()
            .any(|&s| s >= nav_world::numpy::LEGACY_SEED_LIMIT)
    {
        return Err(bad_input(
            "--rng numpy: episode seeds must be below 2^32 (NumPy's seed range)",
        ));
    }
    let maps = resolve_maps(&map_arg)?;
    if maps.is_empty() {
        return Err(bad_input("--map: expected at least one map"));
    }
    let strategies = expand_strategies(&a.strategy, a.model.as_deref())?;
    let global = super::global_kind(&a.global)?;
    let local = super::local_kind(&a.local)?;
    let fidelity: Fidelity = preset(&a.preset)?;
    let env = EnvConfig {
        global,
        local,
        fidelity,
        rng,
        scenario_set: set.map(|(s, _)| std::sync::Arc::new(s)),
        ..EnvConfig::default()
    };
    let scenarios = maps
        .iter()
        .map(|m| scenario_for(m, a.scenario.as_ref()))
        .collect::<Result<Vec<_>>>()?;
    let factories = strategies
        .iter()
        .map(|s| policy_factory(s, a.model.as_deref()))
        .collect::<Result<Vec<_>>>()?;
    let out = a.out.clone().unwrap_or_else(|| {
        let labels: Vec<&str> = maps.iter().map(|m| m.label.as_str()).collect();
        default_out(&format!(
            "eval-{}-{global}-{local}-s{}-n{}",
            labels.join("_"),
            seeds[0],
            seeds.len()
        ))
    });
    let dir = ResultsDir::create(&out, a.force).map_err(bad_input)?;
    let pool = env_pool(common.threads)?;
    let total = (maps.len() * strategies.len()) as u64 * seeds.len() as u64;
    let bar = progress(total, "episodes", common.quiet);
    let t0 = Instant::now();
    let mut records: Vec<EpisodeRecord> = Vec::new();
    let mut timings: Vec<TimingRecord> = Vec::new();
    for (map, scenario) in maps.iter().zip(&scenarios) {
        let layer = map.layer();
        for (name, factory) in strategies.iter().zip(&factories) {
            let cell = Cell {
                map_label: map.label.clone(),
                scenario,
                layer: layer.clone(),
                env: env.clone(),
                strategy: name.clone(),
            };
            bar.set_message(format!("map {} {name}", map.label));
            let runs = run_cell(&cell, factory.as_ref(), &seeds, &pool, &|| bar.inc(1))?;
            for r in runs {
                records.push(r.record);
                timings.push(r.timing);
            }
        }
    }
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let resolved = ResolvedEval {
        command: "eval",
        maps: maps.iter().map(|m| m.label.clone()).collect(),
        strategies: strategies.clone(),
        episodes: seeds.len() as u64,
        seed: seeds[0],
        preset: a.preset.clone(),
        model: a.model.as_ref().map(|p| p.display().to_string()),
        scenario_set: a.scenario_set.as_ref().map(|p| p.display().to_string()),
        env,
        scenarios,
    };
    dir.write_config(&resolved)?;
    let order = SummaryOptions {
        strategy_order: strategies.clone(),
        ..SummaryOptions::default()
    };
    let summaries = dir.write_run(&records, &order)?;
    let table = Table::new(&summaries);
    dir.write_timings(&timings)?;
    if a.json {
        print_json(&EvalJson {
            out: out.display().to_string(),
            episodes_total: total,
            results: &summaries,
        })
    } else {
        let steps: u64 = timings.iter().map(|t| t.control_steps).sum();
        print_text(&table.to_string_in(TableFormat::Markdown))?;
        print_text(&format!(
            "\n{total} episodes in {wall:.1} s ({:.1} episodes/s, {:.1} us per control step over {steps} steps); results in {}",
            total as f64 / wall,
            wall * 1e6 / steps.max(1) as f64 * pool.current_num_threads() as f64,
            out.display()
        ))
    }
}

/// `runs/<name>`, or `runs/<name>-2`, `-3` ... if taken (generated names only).
pub fn default_out(name: &str) -> PathBuf {
    let base = PathBuf::from("runs").join(name);
    if !base.exists() {
        return base;
    }
    (2..)
        .map(|k| PathBuf::from("runs").join(format!("{name}-{k}")))
        .find(|p| !p.exists())
        .unwrap_or(base)
}
