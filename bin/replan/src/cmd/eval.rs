//! `replan eval`: seeded episodes of (map x strategy) cells, the paper's table, a results folder.
//! Arguments become a `replan_run::EvalJob`; the library resolves, runs and writes it.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use replan_eval::TableFormat;
use replan_eval::replan_metrics::replanning_table;
use replan_pomdp::{EnvSpec, Preset, map_label};
use replan_run::{EvalJob, OutDir, Settings, Source};
use serde::Serialize;

use super::Common;
use super::threads::env_pool;
use crate::failure::{bad_input, job_error, setting_error};
use crate::maps::env_spec;
use crate::output::{Bars, print_json, print_text};

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Maps: pillar counts and/or ROS map YAML paths, comma-separated (e.g. 9,16,25)
    /// [default: the --scenario file's map, else 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Strategies: a name, a comma list, or `all` (no-replan, distance-based, stuck-based,
    /// time-based, time-with-patience). Also: random, dqn (needs --model), the Nav2 triggers
    /// (nav2-rate, nav2-distance, nav2-speed, nav2-path-expiring, nav2-path-invalid,
    /// nav2-consistent) and bt:FILE.xml. Parameters follow a colon: stuck-based:stuck_time=5,
    /// nav2-rate:hz=2. And the hindsight oracle `oracle[:continue=P][:horizon=H]`, a reference
    /// that sees the future, not a deployable strategy (docs/metrics.md) [default: all].
    #[arg(long)]
    pub strategy: Option<String>,
    /// Episodes per cell, 1 to 1000000; seeds run from --seed to --seed + episodes - 1
    /// [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner: dwa or mpc [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// A DQN model for `--strategy dqn`: our model.safetensors or an SB3 zip (told by content).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Scenario TOML; its `map` is used unless --map is given, and a different --map is an
    /// error [default: the paper's scenario of the map, or one derived from a YAML map's size].
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Results folder [default: runs/eval-MAPS-GLOBAL-LOCAL-sSEED-nEPISODES].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing results folder.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Random source: chacha or numpy (the original's NumPy streams, so seed s is the paper's
    /// scenario s) [default: the --scenario-set's, else chacha].
    #[arg(long)]
    pub rng: Option<String>,
    /// A scenario set (from `replan scenarios`): evaluate exactly its scenarios, on its map and
    /// seeds (so not with --map, --seed or --episodes).
    #[arg(long, conflicts_with_all = ["map", "seed", "episodes"])]
    pub scenario_set: Option<PathBuf>,
    /// Also measure the replanning itself (plan flips, Frechet change between plans, commitment,
    /// continuous clearance, jerk; docs/metrics.md) into replanning.csv and a second table; the
    /// paper's table is unchanged.
    #[arg(long)]
    pub replan_metrics: bool,
}

#[derive(Debug, Serialize)]
struct EvalJson<'a> {
    out: String,
    episodes_total: u64,
    results: &'a [replan_eval::Summary],
}

/// Flags over defaults (`eval` has no config file; the scenario file or the scenario set gives
/// the map, the set its seeds and its random source).
fn job_from_args(a: &EvalArgs, settings: &mut Settings) -> Result<EvalJob> {
    let set = super::scenarios::load_set(a.scenario_set.as_deref())?;
    let set_file = a.scenario_set.clone();
    let flag = |v: &Option<String>| v.as_deref().map(str::to_owned);
    let strategy = settings.pick("strategy", flag(&a.strategy), None, "all".to_owned());
    let strategies =
        replan_run::strategy_rows(&strategy, a.model.as_deref()).map_err(setting_error)?;
    let global: GlobalPlannerKind = settings
        .pick("global", flag(&a.global), None, "dijkstra".to_owned())
        .parse()
        .map_err(|e| bad_input(format!("--global: {e}")))?;
    let local: LocalPlannerKind = settings
        .pick("local", flag(&a.local), None, "dwa".to_owned())
        .parse()
        .map_err(|e| bad_input(format!("--local: {e}")))?;
    let preset: Preset = settings
        .pick("preset", flag(&a.preset), None, "original".to_owned())
        .parse()
        .map_err(|e| bad_input(format!("--preset: {e}")))?;
    let rng_name = settings.pick(
        "rng",
        flag(&a.rng),
        set.as_ref()
            .zip(set_file.clone())
            .map(|((s, _), f)| (s.rng.clone(), f)),
        "chacha".to_owned(),
    );
    let rng = super::scenarios::rng_source(&rng_name)?;
    let set_seeds = set.as_ref().map(|(s, _)| s.seeds());
    let episodes = settings.pick(
        "episodes",
        a.episodes,
        set_seeds
            .as_ref()
            .zip(set_file.clone())
            .map(|(s, f)| (s.len() as u64, f)),
        100,
    );
    let seed = settings.pick(
        "seed",
        a.seed,
        set_seeds
            .as_ref()
            .and_then(|s| s.first().copied())
            .zip(set_file.clone()),
        0,
    );
    let mut envs: Vec<EnvSpec> = match &a.map {
        Some(list) => {
            let maps: Vec<&str> = list
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect();
            for (i, m) in maps.iter().enumerate() {
                if maps[..i].contains(m) {
                    return Err(bad_input(format!("--map {list}: {m} listed twice")));
                }
            }
            settings.record("map", &maps, Source::Flag);
            maps.iter()
                .map(|m| env_spec(Some(m), a.scenario.as_ref(), global, local, preset))
                .collect()
        }
        None => {
            let spec = EnvSpec {
                scenario_set: a.scenario_set.clone(),
                ..env_spec(None, a.scenario.as_ref(), global, local, preset)
            };
            let map = spec.map_ref().map_err(|e| {
                let flag = if a.scenario_set.is_some() {
                    "--scenario-set"
                } else {
                    "--scenario"
                };
                bad_input(format!("{flag}: {e}"))
            })?;
            let from = match (&a.scenario_set, &a.scenario) {
                (Some(f), _) | (None, Some(f)) => Source::File(f.clone()),
                (None, None) => Source::Default,
            };
            settings.record("map", &[map_label(&map)], from);
            vec![spec]
        }
    };
    for e in &mut envs {
        e.rng = rng;
    }
    if let Some(f) = &a.scenario {
        settings.record("scenario", f, Source::Flag);
    }
    if let Some(f) = &a.scenario_set {
        settings.record("scenario_set", f, Source::Flag);
    }
    if a.replan_metrics {
        settings.record("replan_metrics", &true, Source::Flag);
    }
    Ok(EvalJob {
        envs,
        strategies,
        seed,
        episodes,
        replan_metrics: a.replan_metrics,
    })
}

pub fn run(a: EvalArgs, common: &Common) -> Result<()> {
    let mut settings = Settings::default();
    let job = job_from_args(&a, &mut settings)?;
    job.validate().map_err(job_error)?;
    let out = match &a.out {
        Some(o) => o.clone(),
        None => {
            let labels: Result<Vec<String>> = job
                .envs
                .iter()
                .map(|e| {
                    e.map_ref()
                        .map(|m| map_label(&m))
                        .map_err(|e| bad_input(format!("--scenario: {e}")))
                })
                .collect();
            let (g, l) = (job.envs[0].global, job.envs[0].local);
            default_out(&format!(
                "eval-{}-{g}-{l}-s{}-n{}",
                labels?.join("_"),
                job.seed,
                job.episodes
            ))
        }
    };
    // The folder is not recorded: the same evaluation gives the same bytes wherever it is written.
    let pool = env_pool(common.threads)?;
    let report = job
        .run(
            &OutDir {
                path: out.clone(),
                force: a.force,
            },
            &settings,
            &pool,
            &Bars::new(common.quiet),
        )
        .map_err(job_error)?;
    if a.json {
        print_json(&EvalJson {
            out: out.display().to_string(),
            episodes_total: report.episodes,
            results: &report.summaries,
        })
    } else {
        let (total, wall, steps) = (report.episodes, report.wall_s, report.control_steps);
        print_text(&report.table().to_string_in(TableFormat::Markdown))?;
        if !report.replanning.is_empty() {
            print_text(&replanning_table(&report.replanning))?;
        }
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
