//! The forest plot of paired differences: one row per (map, planner pair, strategy against the
//! baseline), the mean difference with its 95 % interval as a bar, and one dot per training seed
//! where the strategy has several. Hand-written SVG, deterministic text, used inline by the
//! report page and on its own (`replan report --forest-svg`).

use std::fmt::Write as _;

use crate::html_view::html_escape;

/// One row of the forest plot; values in percentage points.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestRow {
    /// Left label, e.g. "16 dijkstra+dwa".
    pub block: String,
    /// The comparison, e.g. "dqn − time-based".
    pub label: String,
    /// Mean paired difference.
    pub mean: f64,
    /// 95 % interval.
    pub lo: f64,
    pub hi: f64,
    /// Paired episodes (or training seeds x episodes).
    pub pairs: usize,
    /// Per training seed: its own mean paired difference (empty for a rule).
    pub seeds: Vec<f64>,
}

/// One panel of the plot: a metric and its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestPanel {
    /// e.g. "SR difference \[pp\]".
    pub title: String,
    /// True when larger is better (SR), false when smaller is (CR): only the caption says so.
    pub higher_is_better: bool,
    pub rows: Vec<ForestRow>,
}

const ROW_H: f64 = 26.0;
const LABEL_W: f64 = 300.0;
const PANEL_W: f64 = 330.0;
const TOP: f64 = 46.0;
const BOTTOM: f64 = 62.0;

fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let p = 10f64.powf(raw.max(1e-9).log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= raw {
            return m * p;
        }
    }
    10.0 * p
}

/// The forest plot of `panels` (they share the rows' labels, taken from the first panel).
pub fn forest_svg(panels: &[ForestPanel]) -> String {
    let n = panels.first().map_or(0, |p| p.rows.len());
    let width = LABEL_W + PANEL_W * panels.len() as f64 + 20.0;
    let height = TOP + ROW_H * n.max(1) as f64 + BOTTOM;
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"forest\" viewBox=\"0 0 {width} {height}\" \
         width=\"{width}\" height=\"{height}\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"14\">\n\
         <rect width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>\n"
    );
    if let Some(first) = panels.first() {
        for (k, r) in first.rows.iter().enumerate() {
            let y = TOP + ROW_H * (k as f64 + 0.5);
            if k % 2 == 0 {
                let _ = writeln!(
                    s,
                    "<rect x=\"0\" y=\"{:.1}\" width=\"{width}\" height=\"{ROW_H}\" fill=\"#f3f3f0\"/>",
                    y - ROW_H / 2.0
                );
            }
            let _ = writeln!(
                s,
                "<text x=\"8\" y=\"{:.1}\"><tspan font-weight=\"bold\">{}</tspan> {}</text>",
                y + 5.0,
                html_escape(&r.block),
                html_escape(&r.label)
            );
        }
    }
    for (p, panel) in panels.iter().enumerate() {
        let x0 = LABEL_W + PANEL_W * p as f64 + 10.0;
        let x1 = x0 + PANEL_W - 30.0;
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for r in &panel.rows {
            lo = lo
                .min(r.lo)
                .min(r.seeds.iter().copied().fold(r.mean, f64::min));
            hi = hi
                .max(r.hi)
                .max(r.seeds.iter().copied().fold(r.mean, f64::max));
        }
        let pad = ((hi - lo) * 0.08).max(0.5);
        let (lo, hi) = (lo - pad, hi + pad);
        let sx = |v: f64| x0 + (v - lo) / (hi - lo) * (x1 - x0);
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"20\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n\
             <text x=\"{:.1}\" y=\"38\" text-anchor=\"middle\" font-size=\"12\" fill=\"#555\">{}</text>",
            (x0 + x1) / 2.0,
            html_escape(&panel.title),
            (x0 + x1) / 2.0,
            if panel.higher_is_better {
                "right of 0: better than the baseline"
            } else {
                "left of 0: better than the baseline"
            }
        );
        let bottom = TOP + ROW_H * n.max(1) as f64;
        let step = nice_step(hi - lo);
        let mut t = (lo / step).ceil() * step;
        while t <= hi + 1e-9 {
            let x = sx(t);
            let _ = writeln!(
                s,
                "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{TOP}\" y2=\"{bottom:.1}\" stroke=\"#ddd\"/>\
                 <text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"12\">{}</text>",
                bottom + 16.0,
                fmt_tick(t)
            );
            t += step;
        }
        let z = sx(0.0);
        let _ = writeln!(
            s,
            "<line x1=\"{z:.1}\" x2=\"{z:.1}\" y1=\"{TOP}\" y2=\"{bottom:.1}\" stroke=\"#333\" stroke-width=\"1.5\"/>\n\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"12\">percentage points</text>",
            (x0 + x1) / 2.0,
            bottom + 34.0
        );
        for (k, r) in panel.rows.iter().enumerate() {
            let y = TOP + ROW_H * (k as f64 + 0.5);
            let excludes_zero = r.lo > 0.0 || r.hi < 0.0;
            let colour = if excludes_zero { "#1e5ac8" } else { "#666666" };
            let _ = writeln!(
                s,
                "<line class=\"ci\" x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"{colour}\" stroke-width=\"3\"/>",
                sx(r.lo),
                sx(r.hi)
            );
            for d in &r.seeds {
                let _ = writeln!(
                    s,
                    "<circle class=\"seed\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"#e68c1e\" fill-opacity=\"0.85\"/>",
                    sx(*d),
                    y - 7.0
                );
            }
            let _ = writeln!(
                s,
                "<rect class=\"mean\" x=\"{:.1}\" y=\"{:.1}\" width=\"9\" height=\"9\" fill=\"{colour}\"><title>{:+.1} [{:+.1}, {:+.1}] pp, {} pairs</title></rect>",
                sx(r.mean) - 4.5,
                y - 4.5,
                r.mean,
                r.lo,
                r.hi,
                r.pairs
            );
        }
    }
    let _ = writeln!(
        s,
        "<text x=\"8\" y=\"{:.1}\" font-size=\"12\" fill=\"#555\">bar: 95 % interval of the mean paired difference; square: mean; dots: training seeds; blue: interval excludes 0</text>",
        height - 6.0
    );
    s.push_str("</svg>\n");
    s
}

fn fmt_tick(t: f64) -> String {
    let r = (t * 100.0).round() / 100.0;
    if r == 0.0 {
        "0".to_owned()
    } else if r.fract() == 0.0 {
        format!("{r:+.0}")
    } else {
        format!("{r:+}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_bar_and_one_dot_per_seed() {
        let panel = ForestPanel {
            title: "SR".into(),
            higher_is_better: true,
            rows: vec![ForestRow {
                block: "16".into(),
                label: "dqn − time-based".into(),
                mean: -1.9,
                lo: -4.0,
                hi: 0.3,
                pairs: 5000,
                seeds: vec![-3.0, 1.0, -12.6],
            }],
        };
        let svg = forest_svg(&[panel]);
        assert_eq!(svg.matches("class=\"ci\"").count(), 1);
        assert_eq!(svg.matches("class=\"seed\"").count(), 3);
        assert!(svg.contains("dqn − time-based"));
    }
}
