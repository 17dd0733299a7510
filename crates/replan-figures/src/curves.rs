//! Training curves of a DQN run (from `progress.csv`) against transitions: success rate,
//! episode reward mean (the code's SGT at the goal), loss and epsilon, as one 2 x 2 figure in
//! PNG and SVG, drawn with plotters.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FigureError;
use super::font::{FAMILY, chart_font};
use super::progress::ProgressRow;
use replan_eval::write_atomic;

/// File stem of the training-curve figures (`training_curves.png`, `training_curves.svg`).
pub const CURVES_STEM: &str = "training_curves";

/// Size of the curve figures in pixels.
pub const CURVES_SIZE_PX: (u32, u32) = (1200, 900);

/// One panel of the training-curve figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curve {
    SuccessRate,
    /// `rollout/ep_rew_mean`: SGT at the goal, 0 for failures.
    EpisodeReward,
    Loss,
    Epsilon,
}

impl Curve {
    /// The panels in figure order (left to right, top to bottom).
    pub const ALL: [Curve; 4] = [
        Curve::SuccessRate,
        Curve::EpisodeReward,
        Curve::Loss,
        Curve::Epsilon,
    ];

    /// Panel title.
    pub fn title(self) -> &'static str {
        match self {
            // Both are means over the last `stats_window` finished episodes, as SB3 logs them.
            Curve::SuccessRate => "success rate (rolling window of episodes)",
            Curve::EpisodeReward => "episode reward mean (SGT, rolling window)",
            Curve::Loss => "loss",
            Curve::Epsilon => "epsilon",
        }
    }

    /// The value of this curve in one row.
    pub fn value(self, r: &ProgressRow) -> Option<f64> {
        match self {
            Curve::SuccessRate => r.success_rate,
            Curve::EpisodeReward => r.ep_rew_mean,
            Curve::Loss => r.loss,
            Curve::Epsilon => r.exploration_rate,
        }
    }

    /// The curve's points (transitions, value), empty cells skipped.
    pub fn points(self, rows: &[ProgressRow]) -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| self.value(r).map(|v| (r.total_timesteps as f64, v)))
            .collect()
    }

    fn colour(self) -> RGBColor {
        match self {
            Curve::SuccessRate => RGBColor(30, 90, 200),
            Curve::EpisodeReward => RGBColor(0, 130, 60),
            Curve::Loss => RGBColor(210, 30, 40),
            Curve::Epsilon => RGBColor(120, 60, 170),
        }
    }
}

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
}

/// Draws the four panels on `root`; with `text` false no text is drawn at all (no font).
fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[ProgressRow],
    text: bool,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let x_max = rows
        .iter()
        .map(|r| r.total_timesteps)
        .max()
        .unwrap_or(0)
        .max(1) as f64;
    for (area, curve) in root.split_evenly((2, 2)).iter().zip(Curve::ALL) {
        let pts = curve.points(rows);
        let y_max = match curve {
            // Loss has no natural scale; the others live in [0, 1].
            Curve::Loss => pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-9) * 1.05,
            _ => 1.05,
        };
        let y_min = pts.iter().map(|p| p.1).fold(0.0, f64::min);
        let mut b = ChartBuilder::on(area);
        b.margin(14).margin_right(28);
        if text {
            b.caption(curve.title(), (FAMILY, 22))
                .x_label_area_size(40)
                .y_label_area_size(60);
        }
        let mut chart = b
            .build_cartesian_2d(0.0..x_max, y_min..y_max)
            .map_err(draw_err)?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("transitions")
                .label_style((FAMILY, 14))
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|x| format!("{x:.0}"));
        }
        mesh.light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        if pts.is_empty() {
            continue;
        }
        if pts.len() == 1 {
            // A line needs two points; show a lone value as a dot.
            let dot = Circle::new(pts[0], 4, curve.colour().filled());
            chart.draw_series(std::iter::once(dot)).map_err(draw_err)?;
        }
        chart
            .draw_series(LineSeries::new(pts, curve.colour().stroke_width(2)))
            .map_err(draw_err)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// The figure as SVG; `text` draws titles and axis labels (needs [`super::chart_font`]).
///
/// # Errors
/// [`FigureError::Draw`] (only if plotters fails, e.g. text without a font).
pub fn training_curves_svg(rows: &[ProgressRow], text: bool) -> Result<String, FigureError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, CURVES_SIZE_PX).into_drawing_area();
        draw_panels(&root, rows, text)?;
    }
    Ok(s)
}

/// The figure as PNG; `text` as for [`training_curves_svg`].
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`].
pub fn training_curves_png(rows: &[ProgressRow], text: bool) -> Result<Vec<u8>, FigureError> {
    let (w, h) = CURVES_SIZE_PX;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, CURVES_SIZE_PX).into_drawing_area();
        draw_panels(&root, rows, text)?;
    }
    super::episode_png::encode_png(buf, CURVES_SIZE_PX)
}

/// Writes `training_curves.png` and `training_curves.svg` into `dir` (created if missing),
/// with text when a system font is found; returns the two paths.
///
/// # Errors
/// [`FigureError::Eval`] when `dir` or a file cannot be written, else as above.
pub fn write_training_curves(
    rows: &[ProgressRow],
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(|source| replan_eval::Error::Io {
        action: "create folder",
        path: dir.to_path_buf(),
        source,
    })?;
    let text = chart_font().is_some();
    let png = dir.join(format!("{CURVES_STEM}.png"));
    let svg = dir.join(format!("{CURVES_STEM}.svg"));
    write_atomic(&png, &training_curves_png(rows, text)?)?;
    write_atomic(&svg, training_curves_svg(rows, text)?.as_bytes())?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<ProgressRow> {
        (1..=5)
            .map(|k| ProgressRow {
                total_timesteps: k * 1000,
                success_rate: (k > 1).then_some(0.2 * k as f64),
                ep_rew_mean: Some(0.1 * k as f64),
                loss: (k > 2).then_some(0.05 / k as f64),
                exploration_rate: Some(1.0 - 0.19 * k as f64),
                ..ProgressRow::default()
            })
            .collect()
    }

    #[test]
    fn points_skip_empty_cells() {
        let r = rows();
        assert_eq!(Curve::SuccessRate.points(&r).len(), 4);
        assert_eq!(Curve::Loss.points(&r).len(), 3);
        assert_eq!(Curve::Epsilon.points(&r)[0], (1000.0, 1.0 - 0.19));
    }

    #[test]
    fn text_free_svg_has_four_curves_and_no_text() {
        let svg = training_curves_svg(&rows(), false).expect("draws without a font");
        assert_eq!(
            svg.matches("<polyline").count(),
            4,
            "one polyline per curve"
        );
        assert!(!svg.contains("<text"), "no text without a font");
        // Deterministic.
        assert_eq!(svg, training_curves_svg(&rows(), false).expect("draws"));
    }

    #[test]
    fn svg_with_text_when_a_font_exists() {
        if chart_font().is_none() {
            // Without a readable system font the CLI takes the text-free path tested above.
            let readable = super::super::font::FONT_CANDIDATES
                .iter()
                .any(|p| std::fs::read(p).is_ok());
            assert!(
                !readable,
                "a candidate font is readable but was not registered"
            );
            return;
        }
        let svg = training_curves_svg(&rows(), true).expect("draws");
        for c in Curve::ALL {
            assert!(svg.contains(c.title()), "missing title {}", c.title());
        }
        assert!(svg.contains("transitions"));
    }

    #[test]
    fn png_is_a_png_of_the_declared_size() {
        let png = training_curves_png(&rows(), false).expect("draws");
        let img =
            image::load_from_memory_with_format(&png, image::ImageFormat::Png).expect("decodes");
        assert_eq!((img.width(), img.height()), CURVES_SIZE_PX);
    }

    #[test]
    fn write_creates_both_files() {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("plots");
        let files = write_training_curves(&rows(), &out).expect("writes");
        assert_eq!(files.len(), 2);
        for f in files {
            assert!(
                std::fs::metadata(&f).expect("exists").len() > 100,
                "{}",
                f.display()
            );
        }
    }
}
