//! `replan dataset`: the hindsight oracle's decisions as labelled examples for imitation
//! learning (one CSV row per decision: observation, oracle label, both branch values).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::oracle::oracle_dataset;
use replan_eval::{Cell, ForkError, write_atomic};
use replan_pomdp::{EnvConfig, OBS_DIM};

use super::Common;
use super::plan::preset;
use super::threads::env_pool;
use crate::failure::bad_input;
use crate::maps::{resolve_map, scenario_for};
use crate::output::{print_text, progress};
use crate::policies::{expand_strategies, oracle_of, policy_factory};

#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// One map: a pillar count or a ROS map YAML path.
    #[arg(long, default_value = "16")]
    pub map: String,
    /// An oracle strategy: `oracle[:continue=P][:horizon=H]`.
    #[arg(long, default_value = "oracle")]
    pub strategy: String,
    /// Episodes; seeds run from --seed to --seed + episodes - 1.
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long = "global", default_value = "dijkstra")]
    pub global: String,
    #[arg(long = "local", default_value = "dwa")]
    pub local: String,
    /// A DQN model when the oracle continues with dqn.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Scenario TOML (default: the paper's scenario of the map).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original (default) or fixed.
    #[arg(long, default_value = "original")]
    pub preset: String,
    /// Output CSV file (written atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: DatasetArgs, common: &Common) -> Result<()> {
    if a.episodes == 0 {
        return Err(bad_input("--episodes: expected at least 1"));
    }
    if a.out.extension().and_then(|e| e.to_str()) != Some("csv") {
        return Err(bad_input(format!(
            "--out {}: expected a .csv file",
            a.out.display()
        )));
    }
    if a.out.exists() && !a.force {
        return Err(bad_input(format!(
            "--out {}: exists (pass --force to overwrite)",
            a.out.display()
        )));
    }
    let model = a.model.as_deref();
    let names = expand_strategies(&a.strategy, model)?;
    let spec = match (names.as_slice(), oracle_of(&a.strategy)) {
        ([_], Some(s)) => s,
        _ => {
            return Err(bad_input(format!(
                "--strategy {}: expected one oracle name, oracle[:continue=P][:horizon=H]",
                a.strategy
            )));
        }
    };
    let map = resolve_map(&a.map)?;
    let scenario = scenario_for(&map, a.scenario.as_ref())?;
    let env = EnvConfig {
        global: super::global_kind(&a.global)?,
        local: super::local_kind(&a.local)?,
        fidelity: preset(&a.preset)?,
        ..EnvConfig::default()
    };
    let continuation = policy_factory(&spec.continuation, model)?;
    let cell = Cell {
        map_label: map.label.clone(),
        scenario: &scenario,
        layer: map.layer(),
        env,
        strategy: spec.name(),
    };
    let pool = env_pool(common.threads)?;
    let seeds: Vec<u64> = (a.seed..a.seed + a.episodes).collect();
    let bar = progress(a.episodes, "episodes", common.quiet);
    let rows = oracle_dataset(&cell, &spec, continuation.as_ref(), &seeds, &pool, &|| {
        bar.inc(1)
    })
    .map_err(|e| match e {
        ForkError::NotForkable { .. } => bad_input(e),
        _ => anyhow::Error::new(e),
    })?;
    bar.finish_and_clear();
    let mut text = String::from("seed,decision");
    for k in 0..OBS_DIM {
        write!(text, ",obs_{k}")?;
    }
    text.push_str(",label,continuation,keep_value,replan_value\n");
    for r in &rows {
        write!(text, "{},{}", r.seed, r.decision)?;
        for x in &r.obs {
            // Shortest round-trip form: the f32 reads back exactly.
            write!(text, ",{x}")?;
        }
        let d = &r.decision_info;
        writeln!(
            text,
            ",{},{},{:.6},{:.6}",
            d.action.index(),
            d.continuation_action.index(),
            d.values[0].value,
            d.values[1].value
        )?;
    }
    write_atomic(&a.out, text.as_bytes())?;
    let replans = rows
        .iter()
        .filter(|r| r.decision_info.action.index() == 1)
        .count();
    print_text(&format!(
        "{} decisions from {} episodes ({replans} labelled replan) written to {}",
        rows.len(),
        a.episodes,
        a.out.display()
    ))
}
