//! SR against replans per minute for a parameter grid (`replan tune`), one colour per map, with
//! each map's Pareto front drawn as a line, in PNG and SVG.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FigureError;
use super::font::{FAMILY, chart_font};
use replan_eval::write_atomic;

/// File stem of the figures (`pareto.png`, `pareto.svg`).
pub const PARETO_STEM: &str = "pareto";

/// Size of the figures in pixels.
pub const PARETO_SIZE_PX: (u32, u32) = (1000, 700);

/// One map's points: (replans per minute, SR in percent).
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoSeries {
    pub map: String,
    pub points: Vec<(f64, f64)>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(30, 90, 200),
    RGBColor(210, 30, 40),
    RGBColor(0, 130, 60),
    RGBColor(120, 60, 170),
    RGBColor(230, 140, 0),
    RGBColor(90, 90, 90),
];

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[ParetoSeries],
    text: bool,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let all = series.iter().flat_map(|s| s.points.iter());
    let x_max = all.clone().map(|p| p.0).fold(0.0, f64::max).max(1.0) * 1.05;
    let y_min = all.map(|p| p.1).fold(100.0, f64::min).min(95.0);
    let y_min = (y_min - 5.0).max(0.0).floor();
    let mut b = ChartBuilder::on(root);
    b.margin(20).margin_right(30);
    if text {
        b.caption("success rate against replans per minute", (FAMILY, 24))
            .x_label_area_size(45)
            .y_label_area_size(60);
    }
    let mut chart = b
        .build_cartesian_2d(0.0..x_max, y_min..100.5)
        .map_err(draw_err)?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("replans per minute (simulated time)")
            .y_desc("SR %")
            .label_style((FAMILY, 15));
    }
    mesh.light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for (k, s) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let front: Vec<(f64, f64)> = pareto_front(&s.points)
            .into_iter()
            .map(|i| s.points[i])
            .collect();
        let dots = chart
            .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, c.filled())))
            .map_err(draw_err)?;
        if text {
            dots.label(format!("{} pillars", s.map))
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
        }
        chart
            .draw_series(LineSeries::new(front, c.stroke_width(2)))
            .map_err(draw_err)?;
    }
    if text && !series.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((FAMILY, 16))
            .draw()
            .map_err(draw_err)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// The figure as SVG; `text` draws the title, axis labels and legend (needs a font).
///
/// # Errors
/// [`FigureError::Draw`].
pub fn pareto_svg(series: &[ParetoSeries], text: bool) -> Result<String, FigureError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, PARETO_SIZE_PX).into_drawing_area();
        draw(&root, series, text)?;
    }
    Ok(s)
}

/// The figure as PNG.
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`].
pub fn pareto_png(series: &[ParetoSeries], text: bool) -> Result<Vec<u8>, FigureError> {
    let (w, h) = PARETO_SIZE_PX;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, PARETO_SIZE_PX).into_drawing_area();
        draw(&root, series, text)?;
    }
    super::episode_png::encode_png(buf, PARETO_SIZE_PX)
}

/// Writes `pareto.png` and `pareto.svg` into `dir`; returns the two paths.
///
/// # Errors
/// As [`pareto_png`], and I/O errors.
pub fn write_pareto(series: &[ParetoSeries], dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(|source| replan_eval::Error::Io {
        action: "create folder",
        path: dir.to_path_buf(),
        source,
    })?;
    let text = chart_font().is_some();
    let png = dir.join(format!("{PARETO_STEM}.png"));
    let svg = dir.join(format!("{PARETO_STEM}.svg"));
    write_atomic(&png, &pareto_png(series, text)?)?;
    write_atomic(&svg, pareto_svg(series, text)?.as_bytes())?;
    Ok(vec![png, svg])
}

/// Indices of the points no other point beats on both axes: fewer (or equal) replans per
/// minute `x` and a higher (or equal) SR `y`, one strictly. Sorted by `x`.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| {
            let (x, y) = points[i];
            !points
                .iter()
                .any(|&(ox, oy)| ox <= x && oy >= y && (ox < x || oy > y))
        })
        .collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(a.cmp(&b)));
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_the_undominated() {
        let pts = [
            (10.0, 80.0),
            (5.0, 80.0),
            (20.0, 90.0),
            (15.0, 85.0),
            (30.0, 88.0),
            (5.0, 70.0),
        ];
        assert_eq!(pareto_front(&pts), vec![1, 3, 2]);
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn draws_without_text_deterministically() {
        let s = vec![
            ParetoSeries {
                map: "9".into(),
                points: vec![(5.0, 90.0), (20.0, 95.0), (30.0, 93.0)],
            },
            ParetoSeries {
                map: "16".into(),
                points: vec![(6.0, 80.0)],
            },
        ];
        let a = pareto_svg(&s, false).unwrap();
        assert_eq!(a, pareto_svg(&s, false).unwrap());
        assert!(a.starts_with("<svg"));
        let png = pareto_png(&s, false).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
