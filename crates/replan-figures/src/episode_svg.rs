//! The episode figure as SVG, written by hand: plain, deterministic text (fixed two-decimal
//! pixel coordinates, fixed element order), so the same seed gives the same bytes and tests can
//! count elements by class.
//!
//! Classes a reader can rely on: `reference-path` (one polyline per reference path: the reset
//! path, then the path after each replan, so NR + 1), `replan-marker` (one per replan, with
//! `data-step` and `data-success`), `robot-trajectory`, `obstacle-track`, `static-obstacle`,
//! `moving-obstacle`, `pillar`, `inflation-band`, `start`, `goal`; under the map, the footer:
//! `caption` (the caption's lines), `legend-entry` (one per element kind, with `data-kind`) and
//! `scale-bar` (with `data-metres`).

use std::fmt::Write as _;

use nav_world::Vec2;
use replan_pomdp::EpisodeTrace;

use super::legend::{self, Footer, Swatch};
use super::scene::{
    CellRect, View, band_rects, hex, obstacle_tracks, palette, pillar_rects, rect_world,
};
use super::{EpisodeFigure, FigureConfig};

/// Appends `x,y` pairs in pixels, two decimals.
fn points_attr(out: &mut String, view: &View, pts: impl IntoIterator<Item = Vec2>) {
    let mut first = true;
    for p in pts {
        let (x, y) = view.px(p);
        if !first {
            out.push(' ');
        }
        first = false;
        let _ = write!(out, "{x:.2},{y:.2}");
    }
}

/// Escapes text for an XML text node or attribute.
fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Writes the caption, the legend and the scale bar (laid out by [`legend::footer`]).
fn write_footer(o: &mut String, f: &Footer, s: f64) {
    let m = f.metrics;
    let font = |o: &mut String| {
        let _ = write!(
            o,
            "font-family=\"sans-serif\" font-size=\"{:.2}\" fill=\"{}\"",
            10.0 * m.k as f64,
            hex(legend::TEXT)
        );
    };
    // Text is placed by its top-left corner in the layout; SVG places the baseline.
    let text = |o: &mut String, class: &str, (x, y): (f64, f64), t: &str| {
        let _ = write!(
            o,
            "<text class=\"{class}\" x=\"{x:.2}\" y=\"{:.2}\" ",
            y + m.cap()
        );
        font(o);
        let _ = writeln!(o, ">{}</text>", xml_escape(t));
    };
    o.push_str("<g class=\"footer\">\n");
    for (line, xy) in &f.caption {
        text(o, "caption", *xy, line);
    }
    for p in &f.legend {
        let _ = writeln!(
            o,
            "<g class=\"legend-entry\" data-kind=\"{}\">",
            p.entry.kind
        );
        let ((x, y), (sw, sh)) = (p.swatch_xy, p.swatch_wh);
        let (cx, cy, r) = (x + sw / 2.0, y + sh / 2.0, sh / 2.0);
        match p.entry.swatch {
            Swatch::Square(c) => {
                let _ = writeln!(
                    o,
                    "<rect x=\"{:.2}\" y=\"{y:.2}\" width=\"{sh:.2}\" height=\"{sh:.2}\" fill=\"{}\"/>",
                    cx - r,
                    hex(c)
                );
            }
            Swatch::Disk(c) => {
                let _ = writeln!(
                    o,
                    "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{r:.2}\" fill=\"{}\"/>",
                    hex(c)
                );
            }
            Swatch::Ring(c) => {
                let sw_ = 0.08 * s;
                let _ = writeln!(
                    o,
                    "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{:.2}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{sw_:.2}\"/>",
                    r - sw_ / 2.0,
                    hex(c)
                );
            }
            Swatch::Line { colour, thick } => {
                let wid = if thick { 0.12 } else { 0.08 } * s;
                let _ = writeln!(
                    o,
                    "<line x1=\"{x:.2}\" y1=\"{cy:.2}\" x2=\"{:.2}\" y2=\"{cy:.2}\" stroke=\"{}\" stroke-width=\"{wid:.2}\"/>",
                    x + sw,
                    hex(colour)
                );
            }
        }
        text(o, "legend-label", p.label_xy, p.entry.label);
        o.push_str("</g>\n");
    }
    let b = &f.scale;
    let _ = writeln!(
        o,
        "<g class=\"scale-bar\" data-metres=\"{}\" fill=\"{}\">",
        b.metres,
        hex(legend::TEXT)
    );
    let _ = writeln!(
        o,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/>",
        b.x0,
        b.y - b.thickness / 2.0,
        b.x1 - b.x0,
        b.thickness
    );
    for x in [b.x0, b.x1 - b.thickness] {
        let _ = writeln!(
            o,
            "<rect x=\"{x:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/>",
            b.y - b.tick / 2.0,
            b.thickness,
            b.tick
        );
    }
    text(o, "scale-label", b.label_xy, &b.label);
    o.push_str("</g>\n</g>\n");
}

/// Renders the episode as an SVG document (see the module doc for its classes).
pub fn episode_svg(fig: &EpisodeFigure<'_>, opts: &FigureConfig) -> String {
    let trace = fig.trace;
    let geom = fig.layer.grid.geom;
    let view = View::new(&geom, opts.svg_px_per_m);
    let s = view.scale;
    let (w, h) = (view.width_px, view.height_px);
    let footer = legend::footer(w, h, s, fig.caption, opts.show_band);
    let caption_h = footer.height;
    let mut o = String::with_capacity(64 * 1024);
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{:.0}\" viewBox=\"0 0 {w:.2} {:.2}\">",
        h + caption_h,
        h + caption_h
    );
    if !fig.caption.is_empty() {
        let _ = writeln!(o, "<title>{}</title>", xml_escape(fig.caption));
    }
    let _ = writeln!(
        o,
        "<rect class=\"background\" x=\"0\" y=\"0\" width=\"{w:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
        h + caption_h,
        hex(palette::BACKGROUND)
    );
    // The margin around the floor, then the floor itself.
    let _ = writeln!(
        o,
        "<rect class=\"outside\" x=\"0\" y=\"0\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"{}\"/>",
        hex(palette::OUTSIDE)
    );
    let (fx0, fy1) = view.px(geom.origin);
    let (fx1, fy0) = view.px(geom.origin + geom.extent_m());
    let _ = writeln!(
        o,
        "<rect class=\"floor\" x=\"{fx0:.2}\" y=\"{fy0:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
        fx1 - fx0,
        fy1 - fy0,
        hex(palette::BACKGROUND)
    );

    svg_map(&mut o, fig, opts, &view);
    svg_obstacles(&mut o, trace, &view);
    svg_paths(&mut o, trace, &view);
    svg_marks(&mut o, trace, &view);
    write_footer(&mut o, &footer, s);
    o.push_str("</svg>\n");
    o
}

/// The inflation band (if shown) and the pillars.
fn svg_map(o: &mut String, fig: &EpisodeFigure<'_>, opts: &FigureConfig, view: &View) {
    let geom = fig.layer.grid.geom;
    let rect = |o: &mut String, class: &str, r: &CellRect| {
        let (lo, hi) = rect_world(&geom, r);
        let (x0, y1) = view.px(lo);
        let (x1, y0) = view.px(hi);
        let _ = writeln!(
            o,
            "<rect class=\"{class}\" x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\"/>",
            x1 - x0,
            y1 - y0
        );
    };
    if opts.show_band {
        let _ = writeln!(
            o,
            "<g fill=\"{}\" shape-rendering=\"crispEdges\">",
            hex(palette::BAND)
        );
        for r in &band_rects(fig.layer) {
            rect(o, "inflation-band", r);
        }
        o.push_str("</g>\n");
    }
    let _ = writeln!(
        o,
        "<g fill=\"{}\" shape-rendering=\"crispEdges\">",
        hex(palette::PILLAR)
    );
    for r in &pillar_rects(fig.layer) {
        rect(o, "pillar", r);
    }
    o.push_str("</g>\n");
}

/// Obstacles: static ones as filled disks; moving ones as their track plus the disk at the end
/// of the episode (hollow) and at reset (faint).
fn svg_obstacles(o: &mut String, trace: &EpisodeTrace, view: &View) {
    let s = view.scale;
    let radius = trace.obstacle_radius_m * s;
    for (k, track) in obstacle_tracks(trace).iter().enumerate() {
        let (x0, y0) = view.px(track.points[0]);
        if track.is_static {
            let _ = writeln!(
                o,
                "<circle class=\"static-obstacle\" data-index=\"{k}\" cx=\"{x0:.2}\" cy=\"{y0:.2}\" r=\"{radius:.2}\" fill=\"{}\"/>",
                hex(palette::STATIC_OBSTACLE)
            );
            continue;
        }
        let c = hex(palette::MOVING_OBSTACLE);
        let _ = write!(
            o,
            "<polyline class=\"obstacle-track\" data-index=\"{k}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"{:.2}\" points=\"",
            0.08 * s
        );
        points_attr(o, view, track.points.iter().copied());
        o.push_str("\"/>\n");
        let (x1, y1) = view.px(*track.points.last().unwrap_or(&track.points[0]));
        let _ = writeln!(
            o,
            "<circle class=\"moving-obstacle\" data-index=\"{k}\" cx=\"{x0:.2}\" cy=\"{y0:.2}\" r=\"{radius:.2}\" fill=\"{c}\" fill-opacity=\"0.15\" stroke=\"none\"/>"
        );
        let _ = writeln!(
            o,
            "<circle class=\"moving-obstacle\" data-index=\"{k}\" cx=\"{x1:.2}\" cy=\"{y1:.2}\" r=\"{radius:.2}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"{:.2}\"/>",
            0.08 * s
        );
    }
}

/// Every reference path (the one in force at the end darker and wider) and the robot's
/// trajectory.
fn svg_paths(o: &mut String, trace: &EpisodeTrace, view: &View) {
    let s = view.scale;
    let last = trace.paths.len().saturating_sub(1);
    for (k, path) in trace.paths.iter().enumerate() {
        let (c, wid, op) = if k == last {
            (palette::PATH_CURRENT, 0.12, 1.0)
        } else {
            (palette::PATH, 0.08, 0.6)
        };
        let _ = write!(
            o,
            "<polyline class=\"reference-path\" data-index=\"{k}\" fill=\"none\" stroke=\"{}\" stroke-opacity=\"{op:.2}\" stroke-width=\"{:.2}\" points=\"",
            hex(c),
            wid * s
        );
        points_attr(o, view, path.iter().copied());
        o.push_str("\"/>\n");
    }

    let _ = write!(
        o,
        "<polyline class=\"robot-trajectory\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\" points=\"",
        hex(palette::ROBOT),
        0.12 * s
    );
    points_attr(o, view, trace.robot.iter().map(|p| p.pos()));
    o.push_str("\"/>\n");
}

/// Replan markers (filled when the plan succeeded), the start and the goal.
fn svg_marks(o: &mut String, trace: &EpisodeTrace, view: &View) {
    let s = view.scale;
    for m in &trace.replans {
        let (x, y) = view.px(m.pos);
        let fill = if m.success {
            hex(palette::REPLAN)
        } else {
            "none".to_owned()
        };
        let _ = writeln!(
            o,
            "<circle class=\"replan-marker\" data-step=\"{}\" data-success=\"{}\" cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{:.2}\" fill=\"{fill}\" stroke=\"{}\" stroke-width=\"{:.2}\"/>",
            m.control_step,
            m.success,
            0.22 * s,
            hex(palette::REPLAN),
            0.06 * s
        );
    }

    let (sx, sy) = view.px(trace.start.pos());
    let half = 0.35 * s;
    let _ = writeln!(
        o,
        "<rect class=\"start\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>",
        sx - half,
        sy - half,
        2.0 * half,
        2.0 * half,
        hex(palette::START)
    );
    let (gx, gy) = view.px(trace.goal);
    let _ = writeln!(
        o,
        "<circle class=\"goal\" cx=\"{gx:.2}\" cy=\"{gy:.2}\" r=\"{:.2}\" fill=\"{}\" stroke=\"white\" stroke-width=\"{:.2}\"/>",
        0.4 * s,
        hex(palette::GOAL),
        0.06 * s
    );
}
