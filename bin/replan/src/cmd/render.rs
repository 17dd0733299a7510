//! `replan render`: one traced episode drawn like the paper's Fig. 3 (SVG or PNG, told by the
//! extension), optionally with an animated GIF of one frame per control step.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use replan_eval::write_atomic;
use replan_figures::{
    EpisodeFigure, FigureConfig, ImageFormat, check_gif_path, episode_figure, episode_gif,
    trace_episode,
};
use serde::Serialize;

use super::Common;
use super::env_args::EnvArgs;
use crate::failure::{bad_input, setting_error};
use crate::output::{Bars, print_json, print_text};

#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Exactly one strategy: no-replan, distance-based, stuck-based, time-based,
    /// time-with-patience, random, or dqn (needs --model).
    #[arg(long, default_value = "time-based")]
    pub strategy: String,
    /// A DQN model for `--strategy dqn`: our model.safetensors or an SB3 zip.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The figure: a .svg or .png file.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write an animation (.gif), one 250 px frame per control step at 100 ms.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Leave out the planners' inflation band around the pillars.
    #[arg(long)]
    pub no_band: bool,
    /// Print one JSON object about the episode instead of the summary line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct RenderReport {
    out: String,
    gif: Option<String>,
    map: String,
    seed: u64,
    strategy: String,
    outcome: String,
    control_steps: u64,
    nr: u64,
    failed_plans: u64,
    reference_paths: usize,
    gif_frames: Option<usize>,
    episode_ms: f64,
    render_ms: f64,
    gif_ms: Option<f64>,
}

pub fn run(a: RenderArgs, _common: &Common) -> Result<()> {
    // Every input is checked before the episode runs.
    let format = ImageFormat::from_path(&a.out).map_err(bad_input)?;
    if let Some(g) = &a.gif {
        check_gif_path(g).map_err(bad_input)?;
    }
    let strategies = replan_strategies::parse_strategy_list(&a.strategy, a.model.is_some())
        .map_err(crate::failure::setting_error)?;
    let [strategy] = strategies.as_slice() else {
        return Err(bad_input(format!(
            "⟨strategy⟩ {}: render draws exactly one strategy, got {}",
            a.strategy,
            strategies.len()
        )));
    };
    let spec = a.env.layer()?.finish();
    let (global, local) = (spec.global, spec.local);
    let resolved = spec.resolve_named().map_err(setting_error)?;
    let factory = replan_run::named_policy(strategy, a.model.as_deref(), &Bars::new(true))
        .map_err(crate::failure::job_error)?;
    let map = &resolved.map;
    let layer = resolved.layer.clone();
    let mut env = resolved.build().map_err(bad_input)?;
    let mut policy = factory();

    let t0 = Instant::now();
    let (run, trace) = trace_episode(&mut env, policy.as_mut(), a.seed, &map.label, strategy)
        .with_context(|| format!("episode of seed {}", a.seed))?;
    let episode_ms = t0.elapsed().as_secs_f64() * 1e3;
    let rec = &run.record;
    let caption = format!(
        "map {}, seed {}, {} ({global} + {local}): {}, {} control steps, NR {}",
        map.label,
        a.seed,
        strategy,
        rec.outcome.as_str(),
        rec.control_steps,
        rec.nr
    );
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: &caption,
    };
    let opts = FigureConfig {
        show_band: !a.no_band,
        ..FigureConfig::default()
    };

    let t1 = Instant::now();
    let bytes = episode_figure(&fig, &opts, format)?;
    write_atomic(&a.out, &bytes).map_err(bad_input)?;
    let render_ms = t1.elapsed().as_secs_f64() * 1e3;
    let mut gif_ms = None;
    if let Some(g) = &a.gif {
        let t2 = Instant::now();
        let bytes = episode_gif(&fig, &opts)?;
        write_atomic(g, &bytes).map_err(bad_input)?;
        gif_ms = Some(t2.elapsed().as_secs_f64() * 1e3);
    }

    let report = RenderReport {
        out: a.out.display().to_string(),
        gif: a.gif.as_ref().map(|g| g.display().to_string()),
        map: map.label.clone(),
        seed: a.seed,
        strategy: strategy.clone(),
        outcome: rec.outcome.as_str().to_owned(),
        control_steps: rec.control_steps,
        nr: rec.nr,
        failed_plans: rec.failed_plans,
        reference_paths: trace.paths.len(),
        gif_frames: a.gif.as_ref().map(|_| trace.robot.len()),
        episode_ms,
        render_ms,
        gif_ms,
    };
    if a.json {
        return print_json(&report);
    }
    let mut line = format!(
        "{caption} ({} failed plans); {} reference paths; {} in {render_ms:.0} ms",
        rec.failed_plans,
        trace.paths.len(),
        report.out
    );
    if let (Some(g), Some(ms)) = (&report.gif, gif_ms) {
        line.push_str(&format!(
            "; {g} ({} frames) in {ms:.0} ms",
            trace.robot.len()
        ));
    }
    print_text(&line)
}
