//! `replan tune`: sweep a strategy's parameters over maps (as a `replan sweep` of a generated
//! experiment, so folders, shards and resume are the sweep's), then print the comparison with
//! the Nav2 default and the time-based rule, draw SR against replans per minute with the Pareto
//! front, and print the recommended value as a Nav2 BT XML snippet. See `replan_run::tune`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use replan_eval::figures::{ParetoSeries, write_pareto};
use replan_eval::{CONFIG_FILE, SummaryConfig, summarise_with, write_atomic};
use replan_run::experiment::Experiment;
use replan_run::sweep::{SweepDir, merge};
use replan_run::tune::{ParamRange, analyse, grid, recommend, render_markdown};
use replan_run::{Settings, Source};
use replan_strategies::{StrategySpec, bt};
use serde::Serialize;

use super::Common;
use super::sweep::SweepArgs;
use crate::failure::bad_input;
use crate::output::print_text;

/// The generated experiment inside the output folder.
const TUNE_FILE: &str = "tune.toml";
/// The table and the recommendation.
const TUNE_MD: &str = "tune.md";
const RECOMMENDED_XML: &str = "recommended.xml";
const TIME_BASED: &str = "time-based";

#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The strategy to tune, e.g. nav2-path-expiring (other parameters may be fixed:
    /// nav2-consistent:hz=4).
    #[arg(long)]
    pub strategy: String,
    /// A parameter grid NAME=START:STOP:STEP (both ends included), NAME=A,B,C or NAME=V;
    /// repeat for a grid over several parameters.
    #[arg(long = "param", required = true)]
    pub params: Vec<String>,
    /// Maps: pillar counts and/or ROS map YAML paths, comma-separated [default: 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Evaluation episodes per (map, value) [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Global planner [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Output folder (a sweep folder; rerun to resume).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only shard K of N of the sweep (1-based); merge by rerunning without it.
    #[arg(long)]
    pub shard: Option<String>,
}

/// The tuning's settings, each through `Settings::pick` (default < flag; tune has no config
/// file of its own), so `config.resolved.toml` records every value and its source.
struct Tune {
    map: String,
    episodes: u64,
    seed: u64,
    global: String,
    local: String,
    preset: String,
    settings: Settings,
}

impl Tune {
    fn resolve(a: &TuneArgs) -> Tune {
        let mut s = Settings::default();
        s.record("strategy", &a.strategy, Source::Flag);
        s.record("param", &a.params, Source::Flag);
        s.record("out", &a.out, Source::Flag);
        s.pick("shard", a.shard.clone(), None, "1/1".to_owned());
        Tune {
            map: s.pick("map", a.map.clone(), None, "16".to_owned()),
            episodes: s.pick("episodes", a.episodes, None, 100),
            seed: s.pick("seed", a.seed, None, 0),
            global: s.pick("global", a.global.clone(), None, "dijkstra".to_owned()),
            local: s.pick("local", a.local.clone(), None, "dwa".to_owned()),
            preset: s.pick("preset", a.preset.clone(), None, "original".to_owned()),
            settings: s,
        }
    }
}

/// What `config.resolved.toml` of `replan tune` records (it replaces the record of the sweep
/// it runs, whose settings all come from the generated experiment).
#[derive(Serialize)]
struct ResolvedTune<'a> {
    command: &'static str,
    experiment: String,
    settings: &'a Settings,
}

pub fn run(a: TuneArgs, common: &Common) -> Result<()> {
    let t = Tune::resolve(&a);
    let base: StrategySpec = a
        .strategy
        .parse()
        .map_err(|e| bad_input(format!("--strategy {e}")))?;
    let default_spec = match &base {
        StrategySpec::Nav2 { kind, .. } => StrategySpec::nav2_default(*kind),
        StrategySpec::Rule { name, .. } if !base.params().is_empty() => {
            StrategySpec::rule(name).unwrap_or_else(|| base.clone())
        }
        _ => {
            return Err(bad_input(format!(
                "--strategy {}: has no parameters to tune (expected a nav2-* strategy, distance-based, stuck-based or time-with-patience)",
                a.strategy
            )));
        }
    };
    let ranges = a
        .params
        .iter()
        .map(|p| ParamRange::parse(p).map_err(|e| bad_input(format!("--param {e}"))))
        .collect::<Result<Vec<_>>>()?;
    let points = grid(&base, &ranges).map_err(|e| bad_input(format!("--param: {e}")))?;
    if t.episodes == 0 {
        return Err(bad_input("--episodes: expected at least 1"));
    }
    let default = default_spec.to_string();
    let labels: Vec<String> = points.iter().map(ToString::to_string).collect();
    let mut strategies = vec![TIME_BASED.to_owned(), default.clone()];
    for l in &labels {
        if !strategies.contains(l) {
            strategies.push(l.clone());
        }
    }
    let maps = map_items(&t.map)?;
    let text = experiment_text(&t, base.name(), &maps, &strategies);
    let file = a.out.join(TUNE_FILE);
    // Validate (and refuse a folder of another tuning) before writing anything.
    let exp = Experiment::parse(&text, &file, &a.out).map_err(bad_input)?;
    SweepDir::at(&a.out).check(&exp).map_err(bad_input)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| bad_input(format!("{}: cannot create: {e}", a.out.display())))?;
    write_atomic(&file, text.as_bytes())?;
    super::sweep::run(
        SweepArgs {
            experiment: file.clone(),
            out: Some(a.out.clone()),
            episodes: None,
            shard: a.shard.clone(),
            shared: None,
            train_timesteps: None,
            jobs: None,
            no_cache: false,
        },
        common,
    )?;
    let record = ResolvedTune {
        command: "tune",
        experiment: file.display().to_string(),
        settings: &t.settings,
    };
    let record = toml::to_string(&record).context("serialising the tune settings")?;
    write_atomic(&a.out.join(CONFIG_FILE), record.as_bytes())?;
    let dir = SweepDir::at(&a.out);
    let merged = merge(&dir, &exp).map_err(bad_input)?;
    if !merged.missing.is_empty() {
        return Ok(());
    }
    let order = SummaryConfig {
        strategy_order: merged.strategy_order.clone(),
        ..SummaryConfig::default()
    };
    let summaries = summarise_with(&merged.records, &order);
    let rows = analyse(
        &merged.records,
        &summaries,
        &strategies[1..],
        &default,
        TIME_BASED,
    );
    let mut report = format!(
        "## {} tuned on maps {} ({} episodes each, seeds {}..{})\n\n{}",
        base.name(),
        t.map,
        t.episodes,
        t.seed,
        t.seed + t.episodes - 1,
        render_markdown(&rows, &default, TIME_BASED)
    );
    let mut series: Vec<ParetoSeries> = Vec::new();
    for r in &rows {
        if !labels.contains(&r.strategy) {
            continue;
        }
        let p = (r.replans_per_min, r.summary.sr);
        match series.iter_mut().find(|s| s.map == r.map) {
            Some(s) => s.points.push(p),
            None => series.push(ParetoSeries {
                map: r.map.clone(),
                points: vec![p],
            }),
        }
    }
    let figs = write_pareto(&series, &a.out).map_err(anyhow::Error::new)?;
    if let Some(best) = recommend(&rows, &labels) {
        let spec: StrategySpec = best.parse().map_err(anyhow::Error::new)?;
        report.push_str(&format!(
            "\nRecommended: {best} (highest SR averaged over the maps, ties to fewer replans per minute).\n"
        ));
        if let Some(tree) = spec.tree() {
            let snippet = bt::to_xml(&tree);
            write_atomic(
                &a.out.join(RECOMMENDED_XML),
                bt::to_xml_file(&tree, "NavigateWithTunedReplanning").as_bytes(),
            )?;
            report.push_str(&format!(
                "Paste into the PipelineSequence of a Nav2 tree, in place of its replanning branch:\n\n```xml\n{snippet}```\n"
            ));
        }
    }
    write_atomic(&a.out.join(TUNE_MD), report.as_bytes())?;
    print_text(&report)?;
    print_text(&format!(
        "figures: {}; report: {}",
        figs.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        a.out.join(TUNE_MD).display()
    ))
}

/// TOML items of `--map`: pillar counts as numbers, YAML paths made absolute (the experiment
/// file lives in the output folder).
fn map_items(arg: &str) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for m in arg.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if m.parse::<u32>().is_ok() {
            out.push(m.to_owned());
        } else {
            let p = Path::new(m)
                .canonicalize()
                .map_err(|e| bad_input(format!("--map {m}: {e}")))?;
            out.push(toml_string(&p.to_string_lossy()));
        }
    }
    if out.is_empty() {
        return Err(bad_input("--map: expected at least one map"));
    }
    Ok(out)
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn experiment_text(a: &Tune, name: &str, maps: &[String], strategies: &[String]) -> String {
    let strategies: Vec<String> = strategies.iter().map(|s| toml_string(s)).collect();
    format!(
        "# written by `replan tune`; rerun the same command to resume\nname = {}\nmaps = [{}]\nplanners = [[{}, {}]]\nstrategies = [{}]\nepisodes = {}\nseed0 = {}\npreset = {}\n",
        toml_string(&format!("tune-{name}")),
        maps.join(", "),
        toml_string(&a.global),
        toml_string(&a.local),
        strategies.join(", "),
        a.episodes,
        a.seed,
        toml_string(&a.preset)
    )
}
