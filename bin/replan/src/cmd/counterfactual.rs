//! `replan counterfactual`: the regret of every decision of a strategy, by forking the episode
//! at each decision and playing both actions with a continuation policy.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use replan_eval::counterfactual::{
    CF_EPISODES_FILE, CounterfactualConfig, DECISIONS_FILE, run_counterfactual, summarise_regret,
};
use replan_eval::{
    Actor, Cell, ForkError, Oracle, OracleSpec, ResultsDir, SummaryOptions, Table, TableFormat,
    TimingRecord,
};
use replan_pomdp::EnvConfig;
use serde::Serialize;

use super::Common;
use super::eval::default_out;
use super::plan::preset;
use super::threads::env_pool;
use crate::failure::bad_input;
use crate::maps::{resolve_map, scenario_for};
use crate::output::{print_json, print_text, progress};
use crate::policies::{Factory, expand_strategies, oracle_of, policy_factory};

/// One row per run.
const CF_SUMMARY_FILE: &str = "counterfactual_summary.csv";

#[derive(Debug, Args)]
pub struct CounterfactualArgs {
    /// One map: a pillar count or a ROS map YAML path.
    #[arg(long, default_value = "16")]
    pub map: String,
    /// The strategy S whose decisions are replayed (a rule, dqn, or an oracle name).
    #[arg(long)]
    pub strategy: String,
    /// Episodes; seeds run from --seed to --seed + episodes - 1.
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// POMDP steps per branch, the forced first step included (default: to the episode's end).
    #[arg(long)]
    pub horizon: Option<u32>,
    /// The policy P that plays each branch after its first action (default: S itself, or an
    /// oracle's own continuation).
    #[arg(long = "continue-with")]
    pub continue_with: Option<String>,
    #[arg(long = "global", default_value = "dijkstra")]
    pub global: String,
    #[arg(long = "local", default_value = "dwa")]
    pub local: String,
    /// A DQN model for `dqn` (as S, as P or as an oracle's continuation).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Scenario TOML (default: the paper's scenario of the map).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original (default) or fixed.
    #[arg(long, default_value = "original")]
    pub preset: String,
    /// Play the taken branch again even when it is the played episode (a self-check; slower).
    #[arg(long)]
    pub no_reuse: bool,
    /// Results folder (default runs/cf-MAP-STRATEGY-sSEED-nEPISODES).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing results folder.
    #[arg(long)]
    pub force: bool,
    /// Print the regret summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct ResolvedCounterfactual {
    command: &'static str,
    map: String,
    strategy: String,
    continue_with: String,
    horizon: Option<u32>,
    episodes: u64,
    seed: u64,
    preset: String,
    model: Option<String>,
    reuse_played: bool,
    env: EnvConfig,
    scenario: nav_agents::Scenario,
}

#[derive(Debug, Serialize)]
struct CfJson<'a> {
    out: String,
    summary: &'a replan_eval::counterfactual::RegretSummary,
}

/// Who acts: the oracle (with its continuation's factory) or a plain strategy.
enum Acting<'a> {
    Oracle(&'a OracleSpec, Factory),
    Plain(Factory),
}

/// One strategy name checked like `--strategy` of `replan eval`.
fn one_strategy(arg: &str, flag: &str, model: Option<&std::path::Path>) -> Result<String> {
    let mut v = expand_strategies(arg, model)?;
    if v.len() != 1 || arg.contains(',') || arg == "all" {
        return Err(bad_input(format!(
            "{flag} {arg}: expected exactly one strategy"
        )));
    }
    Ok(v.remove(0))
}

pub fn run(a: CounterfactualArgs, common: &Common) -> Result<()> {
    if a.episodes == 0 {
        return Err(bad_input("--episodes: expected at least 1"));
    }
    if a.horizon == Some(0) {
        return Err(bad_input("--horizon: expected at least 1 POMDP step"));
    }
    let model = a.model.as_deref();
    let strategy = one_strategy(&a.strategy, "--strategy", model)?;
    let oracle = oracle_of(&strategy);
    let continue_with = match (&a.continue_with, &oracle) {
        (Some(p), _) => one_strategy(p, "--continue-with", model)?,
        (None, Some(o)) => o.continuation.clone(),
        (None, None) => strategy.clone(),
    };
    if oracle_of(&continue_with).is_some() {
        return Err(bad_input(format!(
            "--continue-with {continue_with}: an oracle cannot continue a branch (it would fork inside every fork); name a rule or dqn"
        )));
    }
    let map = resolve_map(&a.map)?;
    let scenario = scenario_for(&map, a.scenario.as_ref())?;
    let env = EnvConfig {
        global: super::global_kind(&a.global)?,
        local: super::local_kind(&a.local)?,
        fidelity: preset(&a.preset)?,
        ..EnvConfig::default()
    };
    let continuation = policy_factory(&continue_with, model)?;
    let acting = match &oracle {
        Some(o) => Acting::Oracle(o, policy_factory(&o.continuation, model)?),
        None => Acting::Plain(policy_factory(&strategy, model)?),
    };
    let actor = || -> std::result::Result<Actor, ForkError> {
        match &acting {
            Acting::Oracle(spec, f) => Oracle::new(spec, f()).map(Actor::Oracle),
            Acting::Plain(f) => Ok(Actor::Policy(f())),
        }
    };
    let cfg = CounterfactualConfig {
        horizon: a.horizon,
        reuse_played: !a.no_reuse,
    };
    let out = a.out.clone().unwrap_or_else(|| {
        default_out(&format!(
            "cf-{}-{}-s{}-n{}",
            map.label,
            strategy.replace(':', "_"),
            a.seed,
            a.episodes
        ))
    });
    let dir = ResultsDir::create(&out, a.force).map_err(bad_input)?;
    let pool = env_pool(common.threads)?;
    let seeds: Vec<u64> = (a.seed..a.seed + a.episodes).collect();
    let cell = Cell {
        map_label: map.label.clone(),
        scenario: &scenario,
        layer: map.layer(),
        env: env.clone(),
        strategy: strategy.clone(),
    };
    let bar = progress(a.episodes, "episodes", common.quiet);
    bar.set_message(format!("map {} {strategy}", map.label));
    let t0 = Instant::now();
    let episodes = run_counterfactual(
        &cell,
        &actor,
        continuation.as_ref(),
        &continue_with,
        &cfg,
        &seeds,
        &pool,
        &|| bar.inc(1),
    )
    .map_err(|e| match e {
        ForkError::NotForkable { .. } => bad_input(e),
        _ => anyhow::Error::new(e),
    })?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    dir.write_config(&ResolvedCounterfactual {
        command: "counterfactual",
        map: map.label.clone(),
        strategy: strategy.clone(),
        continue_with: continue_with.clone(),
        horizon: a.horizon,
        episodes: a.episodes,
        seed: a.seed,
        preset: a.preset.clone(),
        model: a.model.as_ref().map(|p| p.display().to_string()),
        reuse_played: cfg.reuse_played,
        env,
        scenario,
    })?;
    let decisions: Vec<_> = episodes.iter().flat_map(|e| e.decisions.clone()).collect();
    let regrets: Vec<_> = episodes.iter().map(|e| e.regret.clone()).collect();
    dir.write_csv(DECISIONS_FILE, &decisions)?;
    dir.write_csv(CF_EPISODES_FILE, &regrets)?;
    let summary = summarise_regret(&episodes)
        .ok_or_else(|| anyhow::anyhow!("counterfactual: no episode was run"))?;
    dir.write_csv(CF_SUMMARY_FILE, std::slice::from_ref(&summary))?;
    let records: Vec<_> = episodes.iter().map(|e| e.run.record.clone()).collect();
    let timings: Vec<TimingRecord> = episodes.iter().map(|e| e.run.timing.clone()).collect();
    let summaries = dir.write_run(
        &records,
        &SummaryOptions {
            strategy_order: vec![strategy.clone()],
            ..SummaryOptions::default()
        },
    )?;
    dir.write_timings(&timings)?;
    if a.json {
        return print_json(&CfJson {
            out: out.display().to_string(),
            summary: &summary,
        });
    }
    print_text(&Table::new(&summaries).to_string_in(TableFormat::Markdown))?;
    let steps: u64 = timings.iter().map(|t| t.control_steps).sum();
    print_text(&format!(
        "\n{strategy} continued by {continue_with}, horizon {}: {} decisions, the other action better at {} ({:.1} %: keep {} / replan {}), regret {:.4} per decision, {:.4} per episode\n{} episodes in {wall:.1} s ({:.1} ms of CPU per played control step over {steps} steps); results in {}",
        a.horizon.map_or("to the end".to_owned(), |h| h.to_string()),
        summary.decisions,
        summary.other_better,
        100.0 * summary.other_better_share,
        summary.keep_better,
        summary.replan_better,
        summary.regret_per_decision,
        summary.regret_per_episode,
        a.episodes,
        wall * 1e3 / steps.max(1) as f64 * pool.current_num_threads() as f64,
        out.display()
    ))
}
