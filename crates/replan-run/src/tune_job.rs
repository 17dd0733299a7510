//! `replan tune` as a job: a strategy's parameter grid over maps, run as a sweep of a generated
//! experiment (built as a value, written into the output folder as `tune.toml`, so folders,
//! shards and resume are the sweep's), then the comparison with the Nav2 default and the
//! time-based rule, SR against replans per minute with the Pareto front, and the recommended
//! value as a Nav2 BT XML snippet. The analysis itself is [`crate::tune`].

use std::path::{Path, PathBuf};

use replan_eval::{CONFIG_FILE, SummaryConfig, summarise_with, write_atomic};
use replan_figures::{ParetoSeries, write_pareto};
use replan_pomdp::{EnvLayer, SettingError};
use replan_strategies::{StrategySpec, bt};
use serde::Serialize;

use crate::eval_request::DEFAULT_EPISODES;
use crate::experiment::{Experiment, ExperimentFile, MapSpec, StrategySpec as Entry};
use crate::job::JobError;
use crate::settings::{Settings, Source};
use crate::sweep::{SweepDir, merge};
use crate::tune::{ParamRange, TuneRow, analyse, grid, recommend, render_markdown};

/// The generated experiment inside the output folder.
pub const TUNE_FILE: &str = "tune.toml";
/// The table and the recommendation.
pub const TUNE_MD: &str = "tune.md";
/// The recommended value as a Nav2 tree.
pub const RECOMMENDED_XML: &str = "recommended.xml";
const TIME_BASED: &str = "time-based";

/// A tuning as the user asks for it; `None`: not given.
#[derive(Debug, Clone, Default)]
pub struct TuneRequest {
    /// The strategy to tune (other parameters may be fixed: `nav2-consistent:hz=4`).
    pub strategy: String,
    /// Parameter grids `NAME=START:STOP:STEP`, `NAME=A,B,C` or `NAME=V`.
    pub params: Vec<String>,
    /// Maps as written (pillar counts, ROS map YAML paths); `None`: the default pillar map.
    pub maps: Option<Vec<String>>,
    /// Planners and preset (a scenario file or random source is not a tuning setting).
    pub env: EnvLayer,
    /// Evaluation episodes per (map, value).
    pub episodes: Option<u64>,
    /// First episode seed.
    pub seed: Option<u64>,
    /// The output folder (a sweep folder).
    pub out: PathBuf,
    /// `K/N`: one shard of the sweep.
    pub shard: Option<String>,
}

/// A prepared tuning: its experiment written, ready for the sweep.
pub struct TunePlan {
    /// The generated experiment file (in the output folder).
    pub file: PathBuf,
    out: PathBuf,
    exp: Experiment,
    settings: Settings,
    name: String,
    maps: String,
    episodes: u64,
    seed: u64,
    default: String,
    labels: Vec<String>,
    strategies: Vec<String>,
}

/// What a finished tuning reports.
pub struct TuneReport {
    /// The Markdown report (also in `tune.md`).
    pub text: String,
    /// The figure files.
    pub figures: Vec<PathBuf>,
    /// `tune.md`.
    pub report_file: PathBuf,
}

/// What `config.resolved.toml` of `replan tune` records (it replaces the record of the sweep
/// it runs, whose settings all come from the generated experiment).
#[derive(Serialize)]
struct ResolvedTune<'a> {
    command: &'static str,
    experiment: String,
    settings: &'a Settings,
}

/// The parameterless form of `base` (the Nav2 default, or the rule with its defaults).
fn default_of(base: &StrategySpec, written: &str) -> Result<StrategySpec, SettingError> {
    match base {
        StrategySpec::Nav2 { kind, .. } => Ok(StrategySpec::nav2_default(*kind)),
        StrategySpec::Rule { name, .. } if !base.params().is_empty() => {
            Ok(StrategySpec::rule(name).unwrap_or_else(|| base.clone()))
        }
        _ => Err(SettingError::new(
            "strategy",
            written,
            "has no parameters to tune (expected a nav2-* strategy, distance-based, stuck-based or time-with-patience)",
        )),
    }
}

/// Experiment maps: pillar counts as they are, YAML paths made absolute (the experiment file
/// lives in the output folder).
fn map_specs(maps: &[String]) -> Result<Vec<MapSpec>, SettingError> {
    let mut out = Vec::new();
    for m in maps.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        match m.parse::<u32>() {
            Ok(n) => out.push(MapSpec::Pillars(n)),
            Err(_) => {
                let p = Path::new(m)
                    .canonicalize()
                    .map_err(|e| SettingError::new("map", m, e.to_string()))?;
                out.push(MapSpec::Path(p.to_string_lossy().into_owned()));
            }
        }
    }
    if out.is_empty() {
        return Err(SettingError::bare("map", "expected at least one map"));
    }
    Ok(out)
}

impl TuneRequest {
    /// Checks every setting, builds the experiment, refuses a folder of another tuning and
    /// writes `tune.toml`.
    ///
    /// # Errors
    /// A setting at fault (nothing written), or the folder cannot be written.
    pub fn prepare(&self) -> Result<TunePlan, JobError> {
        let mut s = Settings::default();
        s.record("strategy", &self.strategy, Source::Flag);
        s.record("param", &self.params, Source::Flag);
        s.record("out", &self.out, Source::Flag);
        s.pick("shard", self.shard.clone(), None, "1/1".to_owned());
        let default_map = replan_pomdp::DEFAULT_PILLARS.to_string();
        let maps_text = s.pick(
            "map",
            self.maps.as_ref().map(|m| m.join(",")),
            None,
            default_map,
        );
        let episodes = s.pick("episodes", self.episodes, None, DEFAULT_EPISODES);
        let seed = s.pick("seed", self.seed, None, 0);
        let env = self.env.clone().finish();
        for (name, given, value) in [
            ("global", self.env.global.is_some(), env.global.to_string()),
            ("local", self.env.local.is_some(), env.local.to_string()),
            ("preset", self.env.preset.is_some(), env.preset.to_string()),
        ] {
            let from = if given { Source::Flag } else { Source::Default };
            s.record(name, &value, from);
        }
        let base: StrategySpec = self
            .strategy
            .parse()
            .map_err(|e| replan_strategies::spec_setting_error(&self.strategy, e))?;
        let default_spec = default_of(&base, &self.strategy)?;
        let ranges = self
            .params
            .iter()
            .map(|p| {
                ParamRange::parse(p)
                    .map_err(|e| JobError::Input(format!("{} {e}", SettingError::refer("param"))))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let fixed = replan_strategies::written_params(&self.strategy);
        let points = grid(&base, &fixed, &ranges).map_err(|e| SettingError::bare("param", e))?;
        if episodes == 0 {
            return Err(SettingError::bare("episodes", "expected at least 1").into());
        }
        let default = default_spec.to_string();
        let labels: Vec<String> = points.iter().map(ToString::to_string).collect();
        let mut strategies = vec![TIME_BASED.to_owned(), default.clone()];
        for l in &labels {
            if !strategies.contains(l) {
                strategies.push(l.clone());
            }
        }
        let maps: Vec<String> = maps_text.split(',').map(str::to_owned).collect();
        let file_value = ExperimentFile {
            name: format!("tune-{}", base.name()),
            maps: map_specs(&maps)?,
            planners: vec![[env.global.to_string(), env.local.to_string()]],
            strategies: strategies.iter().cloned().map(Entry::Rule).collect(),
            episodes,
            seed0: seed,
            preset: env.preset.to_string(),
            rng: env.rng,
        };
        let text = format!(
            "# written by `replan tune`; rerun the same command to resume\n{}",
            toml::to_string(&file_value)
                .map_err(|e| JobError::Failed(format!("serialising {TUNE_FILE}: {e}")))?
        );
        let file = self.out.join(TUNE_FILE);
        // Validate (and refuse a folder of another tuning) before writing anything.
        let exp = Experiment::parse(&text, &file, &self.out)?;
        SweepDir::at(&self.out).check(&exp)?;
        std::fs::create_dir_all(&self.out)
            .map_err(|e| JobError::Input(format!("{}: cannot create: {e}", self.out.display())))?;
        write_atomic(&file, text.as_bytes())?;
        Ok(TunePlan {
            file,
            out: self.out.clone(),
            exp,
            settings: s,
            name: base.name().to_owned(),
            maps: maps_text,
            episodes,
            seed,
            default,
            labels,
            strategies,
        })
    }
}

impl TunePlan {
    /// After the sweep: records the settings, and when every shard is in, writes the report,
    /// the figures and the recommended tree (`None` while shards are missing).
    ///
    /// # Errors
    /// The sweep folder does not merge, a file cannot be written.
    pub fn finish(&self) -> Result<Option<TuneReport>, JobError> {
        let record = ResolvedTune {
            command: "tune",
            experiment: self.file.display().to_string(),
            settings: &self.settings,
        };
        let record = toml::to_string(&record)
            .map_err(|e| JobError::Failed(format!("serialising the tune settings: {e}")))?;
        write_atomic(&self.out.join(CONFIG_FILE), record.as_bytes())?;
        let merged = merge(&SweepDir::at(&self.out), &self.exp)?;
        if !merged.missing.is_empty() {
            return Ok(None);
        }
        let order = SummaryConfig {
            strategy_order: merged.strategy_order.clone(),
            ..SummaryConfig::default()
        };
        let summaries = summarise_with(&merged.records, &order);
        let rows = analyse(
            &merged.records,
            &summaries,
            &self.strategies[1..],
            &self.default,
            TIME_BASED,
        );
        let mut text = format!(
            "## {} tuned on maps {} ({} episodes each, seeds {}..{})\n\n{}",
            self.name,
            self.maps,
            self.episodes,
            self.seed,
            self.seed + self.episodes - 1,
            render_markdown(&rows, &self.default, TIME_BASED)
        );
        let figures = write_pareto(&self.series(&rows), &self.out)
            .map_err(|e| JobError::Failed(e.to_string()))?;
        if let Some(best) = recommend(&rows, &self.labels) {
            text.push_str(&self.recommendation(best)?);
        }
        let report_file = self.out.join(TUNE_MD);
        write_atomic(&report_file, text.as_bytes())?;
        Ok(Some(TuneReport {
            text,
            figures,
            report_file,
        }))
    }

    /// SR against replans per minute of the grid's values, one series per map.
    fn series(&self, rows: &[TuneRow]) -> Vec<ParetoSeries> {
        let mut series: Vec<ParetoSeries> = Vec::new();
        for r in rows.iter().filter(|r| self.labels.contains(&r.strategy)) {
            let p = (r.replans_per_min, r.summary.sr);
            match series.iter_mut().find(|s| s.map == r.map) {
                Some(s) => s.points.push(p),
                None => series.push(ParetoSeries {
                    map: r.map.clone(),
                    points: vec![p],
                }),
            }
        }
        series
    }

    /// The recommendation's lines, and its tree written as `recommended.xml`.
    fn recommendation(&self, best: &str) -> Result<String, JobError> {
        let spec: StrategySpec = best
            .parse()
            .map_err(|e: replan_strategies::SpecError| JobError::Failed(e.to_string()))?;
        let mut text = format!(
            "\nRecommended: {best} (highest SR averaged over the maps, ties to fewer replans per minute).\n"
        );
        if let Some(tree) = spec.tree() {
            let snippet = bt::to_xml(&tree);
            write_atomic(
                &self.out.join(RECOMMENDED_XML),
                bt::to_xml_file(&tree, "NavigateWithTunedReplanning").as_bytes(),
            )?;
            text.push_str(&format!(
                "Paste into the PipelineSequence of a Nav2 tree, in place of its replanning branch:\n\n```xml\n{snippet}```\n"
            ));
        }
        Ok(text)
    }
}
