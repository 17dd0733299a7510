//! Curves of an imitation run (from its `iterations.csv`, one row per DAgger iteration) against
//! the iteration, as one 2 x 2 figure in PNG and SVG, drawn with plotters like the training
//! curves. The panels, each titled with what its lines are:
//!
//! - **accuracy**: the student's agreement with the teacher's labels on the held-out episodes'
//!   decisions (`val_acc`, blue) and on the fitted rows (`train_acc`, grey);
//! - **agreement**: the share of the decisions the student drove where its action was the
//!   teacher's (`agreement`; none at iteration 0, which the teacher drives alone);
//! - **driven SR / CR**: success and collision rate (%) of the episodes the iteration's
//!   mixture of teacher and student drove (`drive_sr` green, `drive_cr` red);
//! - **train loss**: the last epoch's weighted loss on the fitted rows (`train_loss`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FigureError;
use super::font::{FAMILY, chart_font};
use replan_eval::{Error, Result, write_atomic};

/// File stem of the imitation figures (`imitation_curves.png`, `imitation_curves.svg`).
pub const IMITATION_CURVES_STEM: &str = "imitation_curves";

/// One row of `iterations.csv` as the figure reads it; `None` is an empty cell.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IterationPoint {
    /// The DAgger iteration (0: the teacher's own episodes).
    pub iteration: u32,
    /// SR of the driven episodes, %.
    pub drive_sr: f64,
    /// CR of the driven episodes, %.
    pub drive_cr: f64,
    /// Share of the student-driven decisions where the student agreed with the teacher.
    pub agreement: Option<f64>,
    /// The last epoch's loss on the fitted rows.
    pub train_loss: f64,
    /// Accuracy on the fitted rows.
    pub train_acc: f64,
    /// Accuracy on the held-out episodes' rows.
    pub val_acc: Option<f64>,
}

/// The columns the figure needs, all of them required.
const COLUMNS: [&str; 7] = [
    "iteration",
    "drive_sr",
    "drive_cr",
    "agreement",
    "train_loss",
    "train_acc",
    "val_acc",
];

fn malformed(path: &Path, problem: String) -> Error {
    Error::Malformed {
        path: path.to_path_buf(),
        problem,
    }
}

/// Reads an imitation run's `iterations.csv` (columns by header name, in any order).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::Csv`] for broken CSV, and
/// [`Error::Malformed`] for a missing column, no data rows, or a cell that is not a number
/// (with its line and column).
pub fn read_iterations_csv(path: &Path) -> Result<Vec<IterationPoint>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    let csv_err = |source| Error::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(bytes.as_slice());
    let headers = rd.headers().map_err(csv_err)?.clone();
    let mut cols = [0usize; COLUMNS.len()];
    for (c, key) in cols.iter_mut().zip(COLUMNS) {
        *c = headers
            .iter()
            .position(|h| h.trim() == key)
            .ok_or_else(|| {
                malformed(
                    path,
                    format!(
                        "missing column {key} (expected the iterations.csv of `replan imitate`)"
                    ),
                )
            })?;
    }
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line());
        let cell = |k: usize| -> Result<Option<f64>> {
            let s = rec.get(cols[k]).unwrap_or("").trim();
            if s.is_empty() {
                return Ok(None);
            }
            let v: f64 = s.parse().map_err(|_| {
                malformed(
                    path,
                    format!(
                        "line {line}, column {}: expected a number, got {s:?}",
                        COLUMNS[k]
                    ),
                )
            })?;
            Ok(v.is_finite().then_some(v))
        };
        let need = |k: usize| -> Result<f64> {
            cell(k)?.ok_or_else(|| {
                malformed(
                    path,
                    format!("line {line}, column {}: expected a number", COLUMNS[k]),
                )
            })
        };
        let iteration = need(0)?;
        if iteration < 0.0 || iteration.fract() != 0.0 || iteration > f64::from(u32::MAX) {
            return Err(malformed(
                path,
                format!("line {line}, column iteration: expected a whole number"),
            ));
        }
        rows.push(IterationPoint {
            iteration: iteration as u32,
            drive_sr: need(1)?,
            drive_cr: need(2)?,
            agreement: cell(3)?,
            train_loss: need(4)?,
            train_acc: need(5)?,
            val_acc: cell(6)?,
        });
    }
    if rows.is_empty() {
        return Err(malformed(
            path,
            "no data rows (no iteration has finished yet)".into(),
        ));
    }
    Ok(rows)
}

/// One line of a panel.
struct Line {
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// One panel: its title (what its lines are), its y range and its lines.
struct Panel {
    title: &'static str,
    y: (f64, f64),
    lines: Vec<Line>,
}

const BLUE: RGBColor = RGBColor(30, 90, 200);
const GREY: RGBColor = RGBColor(140, 140, 140);
const GREEN: RGBColor = RGBColor(0, 130, 60);
const RED: RGBColor = RGBColor(210, 30, 40);
const PURPLE: RGBColor = RGBColor(120, 60, 170);

fn points(rows: &[IterationPoint], f: impl Fn(&IterationPoint) -> Option<f64>) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| f(r).map(|v| (f64::from(r.iteration), v)))
        .collect()
}

/// The four panels in figure order (left to right, top to bottom).
fn panels(rows: &[IterationPoint]) -> [Panel; 4] {
    let loss = points(rows, |r| Some(r.train_loss));
    let loss_max = loss.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-9) * 1.05;
    [
        Panel {
            title: "accuracy vs the teacher: held-out (blue), fitted rows (grey)",
            y: (0.0, 1.05),
            lines: vec![
                Line {
                    colour: BLUE,
                    points: points(rows, |r| r.val_acc),
                },
                Line {
                    colour: GREY,
                    points: points(rows, |r| Some(r.train_acc)),
                },
            ],
        },
        Panel {
            title: "agreement with the teacher where the student drove",
            y: (0.0, 1.05),
            lines: vec![Line {
                colour: PURPLE,
                points: points(rows, |r| r.agreement),
            }],
        },
        Panel {
            title: "driven episodes: SR % (green), CR % (red)",
            y: (0.0, 105.0),
            lines: vec![
                Line {
                    colour: GREEN,
                    points: points(rows, |r| Some(r.drive_sr)),
                },
                Line {
                    colour: RED,
                    points: points(rows, |r| Some(r.drive_cr)),
                },
            ],
        },
        Panel {
            title: "train loss (last epoch, fitted rows)",
            y: (loss.iter().map(|p| p.1).fold(0.0, f64::min), loss_max),
            lines: vec![Line {
                colour: RED,
                points: loss,
            }],
        },
    ]
}

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
}

/// Draws the four panels on `root`; with `text` false no text is drawn at all (no font).
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[IterationPoint],
    text: bool,
) -> std::result::Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let x_max = rows.iter().map(|r| r.iteration).max().unwrap_or(0).max(1) as f64;
    for (area, panel) in root.split_evenly((2, 2)).iter().zip(panels(rows)) {
        let mut b = ChartBuilder::on(area);
        b.margin(14).margin_right(28);
        if text {
            b.caption(panel.title, (FAMILY, 18))
                .x_label_area_size(40)
                .y_label_area_size(60);
        }
        let mut chart = b
            .build_cartesian_2d(0.0..x_max, panel.y.0..panel.y.1)
            .map_err(draw_err)?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("DAgger iteration")
                .label_style((FAMILY, 14))
                .x_labels((x_max as usize + 1).min(11))
                .y_labels(6)
                .x_label_formatter(&|x| format!("{x:.0}"));
        }
        mesh.light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        for line in panel.lines {
            if line.points.is_empty() {
                continue;
            }
            // Every iteration a dot, so a lone value shows too.
            let dots = line
                .points
                .iter()
                .map(|&p| Circle::new(p, 3, line.colour.filled()));
            chart.draw_series(dots).map_err(draw_err)?;
            if line.points.len() > 1 {
                chart
                    .draw_series(LineSeries::new(line.points, line.colour.stroke_width(2)))
                    .map_err(draw_err)?;
            }
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// The figure as SVG; `text` draws titles and axis labels (needs [`super::chart_font`]).
///
/// # Errors
/// [`FigureError::Draw`] (only if plotters fails, e.g. text without a font).
pub fn imitation_curves_svg(
    rows: &[IterationPoint],
    text: bool,
) -> std::result::Result<String, FigureError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, super::CURVES_SIZE_PX).into_drawing_area();
        draw(&root, rows, text)?;
    }
    Ok(s)
}

/// The figure as PNG; `text` as for [`imitation_curves_svg`].
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`].
pub fn imitation_curves_png(
    rows: &[IterationPoint],
    text: bool,
) -> std::result::Result<Vec<u8>, FigureError> {
    let (w, h) = super::CURVES_SIZE_PX;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, super::CURVES_SIZE_PX).into_drawing_area();
        draw(&root, rows, text)?;
    }
    super::episode_png::encode_png(buf, super::CURVES_SIZE_PX)
}

/// Writes `imitation_curves.png` and `imitation_curves.svg` into `dir` (created if missing),
/// with text when a system font is found; returns the two paths.
///
/// # Errors
/// [`FigureError::Eval`] when `dir` or a file cannot be written, else as above.
pub fn write_imitation_curves(
    rows: &[IterationPoint],
    dir: &Path,
) -> std::result::Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        action: "create folder",
        path: dir.to_path_buf(),
        source,
    })?;
    let text = chart_font().is_some();
    let png = dir.join(format!("{IMITATION_CURVES_STEM}.png"));
    let svg = dir.join(format!("{IMITATION_CURVES_STEM}.svg"));
    write_atomic(&png, &imitation_curves_png(rows, text)?)?;
    write_atomic(&svg, imitation_curves_svg(rows, text)?.as_bytes())?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "iteration,beta,episodes,skipped,decisions,rows,teacher_replan_share,drive_sr,drive_cr,agreement,train_loss,train_acc,val_acc,val_weighted_acc,wall_s
0,1.000000,3,0,40,40,0.250000,66.667,0.000,,0.600000,0.700000,0.500000,,0.100
1,0.500000,3,0,42,82,0.300000,100.000,0.000,0.800000,0.500000,0.750000,,,0.100
2,0.250000,3,0,38,120,0.280000,33.333,33.333,0.900000,0.400000,0.800000,0.900000,,0.100
";

    fn rows() -> Vec<IterationPoint> {
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("iterations.csv");
        std::fs::write(&p, CSV).expect("writes");
        read_iterations_csv(&p).expect("reads")
    }

    #[test]
    fn reads_every_row_with_empty_cells_as_none() {
        let r = rows();
        assert_eq!(r.len(), 3);
        assert_eq!(r[0].agreement, None);
        assert_eq!(r[1].val_acc, None);
        assert_eq!((r[2].iteration, r[2].drive_cr), (2, 33.333));
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("bad.csv");
        std::fs::write(&p, "iteration,drive_sr\n0,1\n").expect("writes");
        let e = read_iterations_csv(&p).unwrap_err().to_string();
        assert!(
            e.contains("bad.csv") && e.contains("missing column drive_cr"),
            "{e}"
        );
        std::fs::write(&p, CSV.replace("66.667", "x")).expect("writes");
        let e = read_iterations_csv(&p).unwrap_err().to_string();
        assert!(e.contains("line 2, column drive_sr"), "{e}");
    }

    #[test]
    fn text_free_svg_draws_every_line_and_no_text() {
        let svg = imitation_curves_svg(&rows(), false).expect("draws without a font");
        // held-out (2 points), fitted, agreement (2 points), SR, CR, loss.
        assert_eq!(svg.matches("<polyline").count(), 6, "one polyline per line");
        assert!(!svg.contains("<text"), "no text without a font");
        assert_eq!(svg, imitation_curves_svg(&rows(), false).expect("draws"));
    }

    #[test]
    fn titles_say_what_each_curve_is_when_a_font_exists() {
        if chart_font().is_none() {
            return;
        }
        let svg = imitation_curves_svg(&rows(), true).expect("draws");
        for p in panels(&rows()) {
            assert!(svg.contains(p.title), "missing title {}", p.title);
        }
        assert!(svg.contains("DAgger iteration"));
    }

    #[test]
    fn write_creates_a_png_and_an_svg() {
        let dir = tempfile::tempdir().expect("tempdir");
        let files = write_imitation_curves(&rows(), dir.path()).expect("writes");
        assert_eq!(files.len(), 2);
        let png = std::fs::read(&files[0]).expect("png");
        let img =
            image::load_from_memory_with_format(&png, image::ImageFormat::Png).expect("decodes");
        assert_eq!((img.width(), img.height()), super::super::CURVES_SIZE_PX);
        assert!(std::fs::metadata(&files[1]).expect("svg").len() > 100);
    }
}
