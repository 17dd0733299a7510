//! `replan report`: one self-contained HTML page of one or several results folders: the table of
//! every (map, planner pair) block, the forest plot of paired differences against a baseline
//! ([`forest_svg`]), SR / CR / SGT against replans per episode (the Pareto view), and the worst
//! episodes with the `replan view` command that replays each (and a link when the page was
//! written beside the report). The numbers come from replan-eval; this module only lays them
//! out. docs/viewer.md shows the page.

use std::fmt::Write as _;

use serde::Serialize;

use crate::forest::{ForestPanel, forest_svg};
use crate::html_view::{html_escape, script_json};

const REPORT_CSS: &str = include_str!("../assets/report.css");

/// A value with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Est {
    pub point: f64,
    pub lo: f64,
    pub hi: f64,
}

/// One strategy's row of a block (rates in percent).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportRow {
    pub strategy: String,
    pub episodes: u64,
    /// Training seeds pooled in the row (0 for a rule).
    pub training_seeds: usize,
    pub sr: Est,
    pub cr: Est,
    pub sgt: Est,
    pub spl: Est,
    /// Replans per episode.
    pub nr: Est,
    /// Per training seed: (label, SR, CR, SGT, NR per episode).
    pub seeds: Vec<(String, f64, f64, f64, f64)>,
}

/// One bad episode to look at.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstEpisode {
    pub strategy: String,
    pub seed: u64,
    /// "collision", "timeout" or "regret".
    pub kind: String,
    /// e.g. "SGT 0.00 against the baseline's 0.83".
    pub detail: String,
    /// The command that replays it next to the baseline.
    pub command: String,
    /// A view page written beside the report, relative to it.
    pub link: Option<String>,
}

/// One (map, planner pair) block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportBlock {
    pub map: String,
    pub global: String,
    pub local: String,
    pub baseline: String,
    pub rows: Vec<ReportRow>,
    pub worst: Vec<WorstEpisode>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportData {
    /// The folders read, as given.
    pub sources: Vec<String>,
    pub blocks: Vec<ReportBlock>,
    /// SR and CR differences against each block's baseline.
    pub forest: Vec<ForestPanel>,
    /// Lines for the reader (unfinished sweep jobs ...).
    pub notes: Vec<String>,
}

fn est(e: &Est, d: usize) -> String {
    format!(
        "{:.d$} <span class=\"ci\">[{:.d$}, {:.d$}]</span>",
        e.point, e.lo, e.hi
    )
}

/// The self-contained report page.
pub fn report_html(data: &ReportData) -> String {
    let mut s = String::new();
    let title = format!("replan report: {}", data.sources.join(", "));
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{REPORT_CSS}</style>\n</head>\n<body>\n<h1>replan report</h1>\n\
         <p class=\"sub\">From {}. SR: success rate, CR: collision rate (percent of episodes, 95 % \
         Wilson intervals), SGT: the code's success weighted by time (0 to 1), SPL: success \
         weighted by path length, NR: replans per episode (bootstrap intervals). Paired \
         differences are over the episode seeds both strategies ran (docs/metrics.md).</p>\n",
        html_escape(&title),
        data.sources
            .iter()
            .map(|x| format!("<code>{}</code>", html_escape(x)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for n in &data.notes {
        let _ = writeln!(s, "<p class=\"note\">{}</p>", html_escape(n));
    }
    s.push_str("<nav><a href=\"#tables\">Tables</a> · <a href=\"#forest\">Paired differences</a> · <a href=\"#pareto\">Replans against results</a> · <a href=\"#worst\">Worst episodes</a></nav>\n");
    s.push_str("<h2 id=\"tables\">Tables</h2>\n");
    for b in &data.blocks {
        let _ = writeln!(
            s,
            "<h3>Map {}, {} + {} <span class=\"sub\">(baseline of the differences: {})</span></h3>\n<table class=\"results\">\n\
             <thead><tr><th>strategy</th><th>episodes</th><th>SR [%] ↑</th><th>CR [%] ↓</th><th>SGT ↑</th><th>SPL ↑</th><th>NR / episode</th></tr></thead><tbody>",
            html_escape(&b.map),
            html_escape(&b.global),
            html_escape(&b.local),
            html_escape(&b.baseline)
        );
        for r in &b.rows {
            let seeds = if r.training_seeds > 0 {
                format!(
                    " <span class=\"sub\">({} training seeds pooled)</span>",
                    r.training_seeds
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "<tr><td>{}{seeds}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                html_escape(&r.strategy),
                r.episodes,
                est(&r.sr, 1),
                est(&r.cr, 1),
                est(&r.sgt, 3),
                est(&r.spl, 3),
                est(&r.nr, 1)
            );
        }
        s.push_str("</tbody></table>\n");
    }
    s.push_str(
        "<h2 id=\"forest\">Paired differences against the baseline</h2>\n<div class=\"fig\">",
    );
    if data.forest.iter().all(|p| p.rows.is_empty()) {
        s.push_str("<p>No block has two strategies on common seeds.</p>");
    } else {
        s.push_str(&forest_svg(&data.forest));
    }
    s.push_str("</div>\n<h2 id=\"pareto\">Results against replans per episode</h2>\n<p class=\"sub\">One point per strategy with its 95 % interval (vertical) and the interval of NR (horizontal); small dots: training seeds. Up and left is better for SR and SGT, down and left for CR.</p>\n<div class=\"pareto\">");
    for (name, pick, unit) in [("SR [%]", 0usize, 1.0), ("CR [%]", 1, 1.0), ("SGT", 2, 1.0)] {
        s.push_str(&pareto_svg(&data.blocks, name, pick, unit));
    }
    s.push_str("</div>\n<h2 id=\"worst\">Worst episodes</h2>\n<p class=\"sub\">Per strategy: collisions and time-outs, and the largest regret (the baseline's SGT minus the strategy's on the same seed). Each command replays the episode beside the baseline in <code>replan view</code>; a link opens the page when it was written with the report.</p>\n");
    for b in &data.blocks {
        if b.worst.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "<h3>Map {}, {} + {}</h3>\n<table class=\"worst\"><thead><tr><th>strategy</th><th>seed</th><th>what</th><th>detail</th><th>open</th></tr></thead><tbody>",
            html_escape(&b.map),
            html_escape(&b.global),
            html_escape(&b.local)
        );
        for w in &b.worst {
            let open = match &w.link {
                Some(l) => format!(
                    "<a href=\"{}\">view</a> <code class=\"cmd\">{}</code>",
                    html_escape(l),
                    html_escape(&w.command)
                ),
                None => format!("<code class=\"cmd\">{}</code>", html_escape(&w.command)),
            };
            let _ = writeln!(
                s,
                "<tr><td>{}</td><td>{}</td><td class=\"kind-{}\">{}</td><td>{}</td><td>{open}</td></tr>",
                html_escape(&w.strategy),
                w.seed,
                html_escape(&w.kind),
                html_escape(&w.kind),
                html_escape(&w.detail)
            );
        }
        s.push_str("</tbody></table>\n");
    }
    let _ = write!(
        s,
        "<script type=\"application/json\" id=\"replan-report\">{}</script>\n</body>\n</html>\n",
        script_json(&data.blocks)
    );
    s
}

/// One scatter of a metric (0 SR, 1 CR, 2 SGT) against NR per episode, every block's rows.
fn pareto_svg(blocks: &[ReportBlock], name: &str, pick: usize, _unit: f64) -> String {
    const W: f64 = 420.0;
    const H: f64 = 320.0;
    const L: f64 = 58.0;
    const B: f64 = 44.0;
    const T: f64 = 26.0;
    const R: f64 = 14.0;
    let get = |r: &ReportRow| match pick {
        0 => r.sr,
        1 => r.cr,
        _ => r.sgt,
    };
    let seed_val = |s: &(String, f64, f64, f64, f64)| match pick {
        0 => s.1,
        1 => s.2,
        _ => s.3,
    };
    let rows: Vec<(usize, &ReportRow)> = blocks
        .iter()
        .enumerate()
        .flat_map(|(i, b)| b.rows.iter().map(move |r| (i, r)))
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, r) in &rows {
        let e = get(r);
        x0 = x0.min(r.nr.lo);
        x1 = x1.max(r.nr.hi);
        y0 = y0.min(e.lo);
        y1 = y1.max(e.hi);
        for sd in &r.seeds {
            x0 = x0.min(sd.4);
            x1 = x1.max(sd.4);
            y0 = y0.min(seed_val(sd));
            y1 = y1.max(seed_val(sd));
        }
    }
    if rows.is_empty() {
        return String::new();
    }
    let px = ((x1 - x0) * 0.08).max(0.5);
    let py = ((y1 - y0) * 0.08).max(if pick == 2 { 0.01 } else { 0.5 });
    let (x0, x1, y0, y1) = (x0 - px, x1 + px, y0 - py, y1 + py);
    let sx = |v: f64| L + (v - x0) / (x1 - x0) * (W - L - R);
    let sy = |v: f64| H - B - (v - y0) / (y1 - y0) * (H - B - T);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"pareto-plot\" viewBox=\"0 0 {W} {H}\" width=\"{W}\" height=\"{H}\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"13\">\
         <rect width=\"{W}\" height=\"{H}\" fill=\"#fff\"/><text x=\"{L}\" y=\"17\" font-weight=\"bold\">{} against NR per episode</text>",
        html_escape(name)
    );
    for (axis, lo, hi) in [(0, x0, x1), (1, y0, y1)] {
        let span = hi - lo;
        let p = 10f64.powf((span / 5.0).log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|m| m * p)
            .find(|st| *st >= span / 5.0)
            .unwrap_or(10.0 * p);
        let mut t = (lo / step).ceil() * step;
        while t <= hi {
            // -0.0 would print as "-0".
            let t0 = if t.abs() < step * 1e-6 { 0.0 } else { t };
            let label = if step < 0.1 {
                format!("{t0:.2}")
            } else if step < 1.0 {
                format!("{t0:.1}")
            } else {
                format!("{t0:.0}")
            };
            if axis == 0 {
                let x = sx(t);
                let _ = write!(
                    s,
                    "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{T}\" y2=\"{:.1}\" stroke=\"#e4e4e4\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{label}</text>",
                    H - B,
                    H - B + 16.0
                );
            } else {
                let y = sy(t);
                let _ = write!(
                    s,
                    "<line x1=\"{L}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#e4e4e4\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{label}</text>",
                    W - R,
                    L - 6.0,
                    y + 4.0
                );
            }
            t += step;
        }
    }
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">replans per episode (NR)</text>",
        (L + W - R) / 2.0,
        H - 8.0
    );
    const COLOURS: [&str; 8] = [
        "#1e5ac8", "#d21e28", "#00802b", "#e68c1e", "#6a3d9a", "#8c564b", "#c000a0", "#555555",
    ];
    for (k, (bi, r)) in rows.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let e = get(r);
        for sd in &r.seeds {
            let _ = write!(
                s,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.5\" fill=\"{c}\" fill-opacity=\"0.5\"/>",
                sx(sd.4),
                sy(seed_val(sd))
            );
        }
        let (cx, cy) = (sx(r.nr.point), sy(e.point));
        let _ = write!(
            s,
            "<line x1=\"{cx:.1}\" x2=\"{cx:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"2\"/>\
             <line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{cy:.1}\" y2=\"{cy:.1}\" stroke=\"{c}\" stroke-width=\"2\"/>\
             <circle class=\"point\" cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"5\" fill=\"{c}\"><title>{} ({})</title></circle>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" fill=\"{c}\">{}</text>",
            sy(e.lo),
            sy(e.hi),
            sx(r.nr.lo),
            sx(r.nr.hi),
            html_escape(&r.strategy),
            html_escape(&blocks[*bi].map),
            cx + 7.0,
            cy - 6.0,
            html_escape(&if blocks.len() > 1 {
                format!("{} ({})", r.strategy, blocks[*bi].map)
            } else {
                r.strategy.clone()
            })
        );
    }
    s.push_str("</svg>\n");
    s
}
