//! Figures: one episode like the paper's Fig. 3 (SVG, PNG, animated GIF) and the training
//! curves of a DQN run (PNG and SVG).
//!
//! Episodes are drawn from a [`replan_pomdp::EpisodeTrace`] (record one with
//! [`trace_episode`]): the map's pillars and the planners' inflation band, the obstacles (static
//! ones as filled disks, moving ones with their tracks), every reference path (the reset path,
//! then one per replan: NR + 1), the robot's trajectory, a marker at each replanning point
//! (NR), the start and the goal. Under the map, SVG and PNG carry the same footer: the caption,
//! a legend of every element kind and a scale bar in metres. The SVG is written by hand so it
//! is small, deterministic text whose elements carry classes ([`episode_svg`] lists them); the
//! rasters use plotters' bitmap backend, a built-in bitmap font and the image crate's encoders,
//! so their bytes never depend on the fonts of the machine. GIF frames show the map only.
//!
//! Training curves ([`write_training_curves`]) come from `progress.csv` ([`read_progress_csv`]);
//! their titles and axis labels use a system font found at run time ([`chart_font`]), and the
//! curves are drawn without text when there is none. An imitation run's curves
//! ([`write_imitation_curves`]: held-out accuracy, agreement, driven SR / CR and train loss
//! against the DAgger iteration) come from its `iterations.csv` ([`read_iterations_csv`]) and
//! are drawn the same way.
//!
//! The HTML pages ([`view_html`], [`report_html`]) are self-contained: the episodes' data as
//! JSON, the script and the style inline (docs/viewer.md, docs/trace.md).

mod curves;
mod episode_png;
mod episode_svg;
mod font;
mod forest;
mod gif;
mod glyphs;
mod html_report;
mod html_view;
mod imitation_curves;
mod legend;
mod pareto;
mod progress;
mod scene;

use std::path::{Path, PathBuf};

use nav_world::StaticLayer;
use replan_pomdp::{EnvError, EpisodeTrace, ReplanEnv, ReplanPolicy};

pub use self::curves::{
    CURVES_SIZE_PX, CURVES_STEM, Curve, training_curves_png, training_curves_svg,
    write_training_curves,
};
pub use self::episode_png::{episode_png, episode_rgb};
pub use self::episode_svg::episode_svg;
pub use self::font::{FONT_CANDIDATES, chart_font};
pub use self::forest::{ForestPanel, ForestRow, forest_svg};
pub use self::gif::episode_gif;
pub use self::html_report::{Est, ReportBlock, ReportData, ReportRow, WorstEpisode, report_html};
pub use self::html_view::{
    VIEW_FORMAT, ViewData, ViewDecision, ViewEpisode, ViewEpisodeData, embedded_json,
    trace_view_episode, view_html,
};
pub use self::imitation_curves::{
    IMITATION_CURVES_STEM, IterationPoint, imitation_curves_png, imitation_curves_svg,
    read_iterations_csv, write_imitation_curves,
};
pub use self::pareto::{
    PARETO_SIZE_PX, PARETO_STEM, ParetoSeries, pareto_front, pareto_png, pareto_svg, write_pareto,
};
pub use self::progress::{KEY_TIMESTEPS, ProgressRow, parse_progress_csv, read_progress_csv};

use replan_eval::{EpisodeRun, run_episode};

/// Errors of the figures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    /// The output file's extension names no supported format.
    #[error("replan-eval: {}: unknown figure format (expected a file ending in {expected})", path.display())]
    UnknownFormat {
        /// The output path.
        path: PathBuf,
        /// The accepted extensions, e.g. ".svg or .png".
        expected: &'static str,
    },
    /// plotters failed to draw.
    #[error("replan-eval: drawing failed: {message}")]
    Draw {
        /// plotters' message.
        message: String,
    },
    /// The image encoder failed.
    #[error("replan-eval: cannot encode {format}: {message}")]
    Encode {
        /// "png" or "gif".
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
    /// Reading `progress.csv` or writing a figure failed.
    #[error(transparent)]
    Eval(#[from] replan_eval::Error),
}

/// Format of a still episode figure, told by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

impl ImageFormat {
    /// `.svg` or `.png` (case-insensitive).
    ///
    /// # Errors
    /// [`FigureError::UnknownFormat`] for any other extension or none.
    pub fn from_path(path: &Path) -> Result<Self, FigureError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            _ => Err(FigureError::UnknownFormat {
                path: path.to_path_buf(),
                expected: ".svg or .png",
            }),
        }
    }
}

/// Checks that `path` ends in `.gif` (case-insensitive).
///
/// # Errors
/// [`FigureError::UnknownFormat`] otherwise.
pub fn check_gif_path(path: &Path) -> Result<(), FigureError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("gif") => Ok(()),
        _ => Err(FigureError::UnknownFormat {
            path: path.to_path_buf(),
            expected: ".gif",
        }),
    }
}

/// An episode to draw: its trace, the static map it ran on, and a caption (SVG and PNG, wrapped
/// to the figure's width; empty for none).
#[derive(Debug, Clone, Copy)]
pub struct EpisodeFigure<'a> {
    pub trace: &'a EpisodeTrace,
    pub layer: &'a StaticLayer,
    pub caption: &'a str,
}

/// How episode figures are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureConfig {
    /// Draw the planners' inflation band around the pillars (default: true).
    pub show_band: bool,
    /// SVG scale in pixels per metre (default: 20, a 500 px wide figure of the 25 m floor).
    pub svg_px_per_m: f64,
    /// Larger side of the PNG's map part in pixels (default: 800); the footer adds rows.
    pub png_size_px: u32,
    /// Larger side of the GIF frames in pixels (default: 250).
    pub gif_size_px: u32,
    /// Display time of one GIF frame in milliseconds (default: 100, one control step).
    pub gif_frame_delay_ms: u32,
}

impl Default for FigureConfig {
    fn default() -> Self {
        Self {
            show_band: true,
            svg_px_per_m: 20.0,
            png_size_px: 800,
            gif_size_px: 250,
            gif_frame_delay_ms: 100,
        }
    }
}

/// Renders a still figure in `format`: SVG text or PNG bytes.
///
/// # Errors
/// As [`episode_png`] (the SVG cannot fail).
pub fn episode_figure(
    fig: &EpisodeFigure<'_>,
    opts: &FigureConfig,
    format: ImageFormat,
) -> Result<Vec<u8>, FigureError> {
    match format {
        ImageFormat::Svg => Ok(episode_svg(fig, opts).into_bytes()),
        ImageFormat::Png => episode_png(fig, opts),
    }
}

/// Runs one episode of `seed` with tracing on ([`run_episode`] otherwise) and returns its
/// record and trace. Tracing stays on in `env` afterwards.
///
/// # Errors
/// When the environment finds no feasible scenario for the seed.
pub fn trace_episode(
    env: &mut ReplanEnv,
    policy: &mut dyn ReplanPolicy,
    seed: u64,
    map_label: &str,
    strategy: &str,
) -> Result<(EpisodeRun, EpisodeTrace), EnvError> {
    env.enable_trace(true);
    let run = run_episode(env, policy, seed, map_label, strategy)?;
    let trace = env.trace().cloned().unwrap_or_default();
    Ok((run, trace))
}
