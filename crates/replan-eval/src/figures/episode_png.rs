//! The episode figure as a raster image (PNG, and the frames of the GIF): the map is written
//! pixel by pixel from its cells once, the episode is drawn over it with plotters' bitmap
//! backend, and the image crate encodes it. No text, so the bytes do not depend on fonts.

use nav_world::{Cell, StaticLayer, Vec2, blocked};
use plotters::prelude::*;
use replan_pomdp::EpisodeTrace;

use super::scene::{ObstacleTrack, Rgb, View, obstacle_tracks, palette, path_at};
use super::{EpisodeFigure, FigureError, FigureOptions};

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// An RGB8 raster of the map alone (band, pillars) at `view`.
pub(crate) fn background(
    layer: &StaticLayer,
    view: &View,
    size: (u32, u32),
    show_band: bool,
) -> Vec<u8> {
    let (w, h) = (size.0 as usize, size.1 as usize);
    let geom = layer.grid.geom;
    let mut buf = vec![0u8; w * h * 3];
    // Pixel centre -> world -> cell, the same clipping as the simulator's lookups.
    let res = geom.res();
    for py in 0..h {
        for px in 0..w {
            let x = (px as f64 + 0.5) / view.scale;
            let y = (view.height_px - (py as f64 + 0.5)) / view.scale;
            let i = ((x / res) as usize).min(geom.width - 1);
            let j = ((y / res) as usize).min(geom.height - 1);
            let c = Cell::new(i, j);
            let colour = if layer.grid.is_obstacle(c) {
                palette::PILLAR
            } else if show_band && layer.inflated.cells[geom.idx(c)] == blocked::BAND {
                palette::BAND
            } else {
                palette::BACKGROUND
            };
            let k = (py * w + px) * 3;
            buf[k..k + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
        }
    }
    buf
}

/// What to draw of the episode: everything (`upto = None`) or the state after control step k.
pub(crate) struct Overlay<'a> {
    pub(crate) trace: &'a EpisodeTrace,
    pub(crate) tracks: &'a [ObstacleTrack],
    pub(crate) upto: Option<usize>,
}

/// Pixel polyline without repeated points: plotters leaves gaps where a 1 px polyline
/// repeats a pixel (dense 0.1 m paths at 10 px/m do).
fn pixel_line(pts: impl Iterator<Item = (i32, i32)>) -> Vec<(i32, i32)> {
    let mut v: Vec<(i32, i32)> = Vec::new();
    for p in pts {
        if v.last() != Some(&p) {
            v.push(p);
        }
    }
    v
}

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
}

/// Draws the episode over the map raster in `buf` (RGB8, `size`).
pub(crate) fn draw_overlay(
    buf: &mut [u8],
    size: (u32, u32),
    view: &View,
    ov: &Overlay<'_>,
) -> Result<(), FigureError> {
    let trace = ov.trace;
    let s = view.scale;
    // Line widths in pixels, at least two: plotters' 1 px lines are antialiased and break up
    // into faint dots on small frames.
    let lw = |m: f64| ((m * s).round() as u32).max(2);
    let pt = |p: Vec2| view.px_i32(p);
    let last_step = ov.upto.unwrap_or(usize::MAX);
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    let radius = (trace.obstacle_radius_m * s).round() as i32;

    for track in ov.tracks {
        let n = track.points.len().min(last_step.saturating_add(1));
        if n == 0 {
            continue;
        }
        if track.is_static {
            root.draw(&Circle::new(
                pt(track.points[0]),
                radius,
                rgb(palette::STATIC_OBSTACLE).filled(),
            ))
            .map_err(draw_err)?;
            continue;
        }
        let c = rgb(palette::MOVING_OBSTACLE);
        let line = pixel_line(track.points[..n].iter().map(|p| pt(*p)));
        root.draw(&PathElement::new(line, c.stroke_width(lw(0.08))))
            .map_err(draw_err)?;
        root.draw(&Circle::new(
            pt(track.points[n - 1]),
            radius,
            c.stroke_width(lw(0.08)),
        ))
        .map_err(draw_err)?;
    }

    // Reference paths: all of them in the full figure, the one in force in an animation frame.
    let current = match ov.upto {
        None => trace.paths.len().saturating_sub(1),
        Some(k) => path_at(trace, k),
    };
    for (k, path) in trace.paths.iter().enumerate() {
        if ov.upto.is_some() && k != current {
            continue;
        }
        let (c, wid) = if k == current {
            (palette::PATH_CURRENT, 0.12)
        } else {
            (palette::PATH, 0.08)
        };
        let line = pixel_line(path.iter().map(|p| pt(*p)));
        root.draw(&PathElement::new(line, rgb(c).stroke_width(lw(wid))))
            .map_err(draw_err)?;
    }

    let n = trace.robot.len().min(last_step.saturating_add(1));
    let line = pixel_line(trace.robot[..n].iter().map(|p| pt(p.pos())));
    root.draw(&PathElement::new(
        line,
        rgb(palette::ROBOT).stroke_width(lw(0.12)),
    ))
    .map_err(draw_err)?;

    let marker = ((0.22 * s).round() as i32).max(2);
    for m in trace
        .replans
        .iter()
        .filter(|m| (m.control_step as usize) <= last_step)
    {
        let style = if m.success {
            rgb(palette::REPLAN).filled()
        } else {
            rgb(palette::REPLAN).stroke_width(1)
        };
        root.draw(&Circle::new(pt(m.pos), marker, style))
            .map_err(draw_err)?;
    }

    let (sx, sy) = pt(trace.start.pos());
    let half = ((0.35 * s).round() as i32).max(2);
    root.draw(&Rectangle::new(
        [(sx - half, sy - half), (sx + half, sy + half)],
        rgb(palette::START).filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Circle::new(
        pt(trace.goal),
        ((0.4 * s).round() as i32).max(2),
        rgb(palette::GOAL).filled(),
    ))
    .map_err(draw_err)?;
    if let Some(k) = ov.upto {
        // The robot itself in an animation frame.
        if let Some(p) = trace.robot.get(k.min(trace.robot.len().saturating_sub(1))) {
            root.draw(&Circle::new(
                pt(p.pos()),
                ((0.5 * s).round() as i32).max(2),
                rgb(palette::ROBOT).filled(),
            ))
            .map_err(draw_err)?;
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// Renders the whole episode as a PNG whose larger side is `opts.png_size_px`.
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`] (neither happens for a valid trace).
pub fn episode_png(fig: &EpisodeFigure<'_>, opts: &FigureOptions) -> Result<Vec<u8>, FigureError> {
    let geom = fig.layer.grid.geom;
    let view = View::fit(&geom, opts.png_size_px);
    let size = (view.width_px.round() as u32, view.height_px.round() as u32);
    let mut buf = background(fig.layer, &view, size, opts.show_band);
    let tracks = obstacle_tracks(fig.trace);
    draw_overlay(
        &mut buf,
        size,
        &view,
        &Overlay {
            trace: fig.trace,
            tracks: &tracks,
            upto: None,
        },
    )?;
    encode_png(buf, size)
}

/// PNG bytes of an RGB8 buffer.
pub(crate) fn encode_png(buf: Vec<u8>, size: (u32, u32)) -> Result<Vec<u8>, FigureError> {
    let img =
        image::RgbImage::from_raw(size.0, size.1, buf).ok_or_else(|| FigureError::Encode {
            format: "png",
            message: "buffer size mismatch".into(),
        })?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| FigureError::Encode {
            format: "png",
            message: e.to_string(),
        })?;
    Ok(out.into_inner())
}
