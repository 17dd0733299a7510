//! The episode figure as a raster image (PNG; the GIF frames reuse the pieces): the map is
//! written pixel by pixel from its cells once, the episode is drawn over it with plotters'
//! bitmap backend, the footer (caption, legend, scale bar) is added under the map with the
//! built-in bitmap font, and the image crate encodes it. The bytes do not depend on any
//! installed font.

use nav_world::{Cell, StaticLayer, Vec2, blocked};
use plotters::coord::Shift;
use plotters::prelude::*;
use replan_pomdp::EpisodeTrace;

use super::glyphs::draw_text;
use super::legend::{self, Footer, Swatch};
use super::scene::{ObstacleTrack, Rgb, View, obstacle_tracks, palette};
use super::{EpisodeFigure, FigureConfig, FigureError};

/// The raster canvas of one figure or frame.
pub(crate) type Canvas<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

pub(crate) fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        message: e.to_string(),
    }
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
    // Pixel centre -> world -> cell; the margin around the grid is OUTSIDE.
    let res = geom.res();
    for py in 0..h {
        for px in 0..w {
            let p = view.world((px as f64 + 0.5, py as f64 + 0.5));
            let (x, y) = ((p.x - geom.origin.x) / res, (p.y - geom.origin.y) / res);
            let inside = x >= 0.0 && y >= 0.0 && x < geom.width as f64 && y < geom.height as f64;
            let c = Cell::new(x.max(0.0) as usize, y.max(0.0) as usize);
            let colour = if !inside {
                palette::OUTSIDE
            } else if layer.grid.is_obstacle(c) {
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

/// Pixel sizes of the drawn elements at one scale.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Strokes {
    pub(crate) view: View,
    /// Obstacle disk radius.
    pub(crate) obstacle_r: i32,
    /// Thin lines (obstacle tracks, old paths).
    pub(crate) thin: u32,
    /// Thick lines (robot trajectory, current path).
    pub(crate) thick: u32,
    pub(crate) marker_r: i32,
    pub(crate) start_half: i32,
    pub(crate) goal_r: i32,
    pub(crate) robot_r: i32,
}

impl Strokes {
    pub(crate) fn new(view: View, obstacle_radius_m: f64) -> Self {
        let s = view.scale;
        let px = |m: f64, min: i32| ((m * s).round() as i32).max(min);
        // Lines are at least two pixels: plotters' 1 px lines are antialiased and break up
        // into faint dots on small frames.
        Self {
            view,
            obstacle_r: px(obstacle_radius_m, 1),
            thin: px(0.08, 2) as u32,
            thick: px(0.12, 2) as u32,
            marker_r: px(0.22, 2),
            start_half: px(0.35, 2),
            goal_r: px(0.4, 2),
            robot_r: px(0.5, 2),
        }
    }

    pub(crate) fn pt(&self, p: Vec2) -> (i32, i32) {
        self.view.px_i32(p)
    }

    /// A polyline without repeated pixels.
    pub(crate) fn line(
        &self,
        c: &Canvas<'_>,
        pts: impl Iterator<Item = Vec2>,
        colour: Rgb,
        width: u32,
    ) -> Result<(), FigureError> {
        let mut v: Vec<(i32, i32)> = Vec::new();
        for p in pts {
            let q = self.pt(p);
            if v.last() != Some(&q) {
                v.push(q);
            }
        }
        if v.len() < 2 {
            return Ok(());
        }
        c.draw(&PathElement::new(v, rgb(colour).stroke_width(width)))
            .map_err(draw_err)
    }

    pub(crate) fn static_obstacle(&self, c: &Canvas<'_>, p: Vec2) -> Result<(), FigureError> {
        c.draw(&Circle::new(
            self.pt(p),
            self.obstacle_r,
            rgb(palette::STATIC_OBSTACLE).filled(),
        ))
        .map_err(draw_err)
    }

    pub(crate) fn moving_obstacle(&self, c: &Canvas<'_>, p: Vec2) -> Result<(), FigureError> {
        let style = rgb(palette::MOVING_OBSTACLE).stroke_width(self.thin);
        c.draw(&Circle::new(self.pt(p), self.obstacle_r, style))
            .map_err(draw_err)
    }

    /// Filled for a successful replan, a ring for a failed one.
    pub(crate) fn replan_marker(
        &self,
        c: &Canvas<'_>,
        p: Vec2,
        success: bool,
    ) -> Result<(), FigureError> {
        let style = if success {
            rgb(palette::REPLAN).filled()
        } else {
            rgb(palette::REPLAN).stroke_width(1)
        };
        c.draw(&Circle::new(self.pt(p), self.marker_r, style))
            .map_err(draw_err)
    }

    pub(crate) fn start_goal(
        &self,
        c: &Canvas<'_>,
        trace: &EpisodeTrace,
    ) -> Result<(), FigureError> {
        let (sx, sy) = self.pt(trace.start.pos());
        let h = self.start_half;
        c.draw(&Rectangle::new(
            [(sx - h, sy - h), (sx + h, sy + h)],
            rgb(palette::START).filled(),
        ))
        .map_err(draw_err)?;
        c.draw(&Circle::new(
            self.pt(trace.goal),
            self.goal_r,
            rgb(palette::GOAL).filled(),
        ))
        .map_err(draw_err)
    }

    pub(crate) fn robot(&self, c: &Canvas<'_>, p: Vec2) -> Result<(), FigureError> {
        c.draw(&Circle::new(
            self.pt(p),
            self.robot_r,
            rgb(palette::ROBOT).filled(),
        ))
        .map_err(draw_err)
    }
}

/// Draws the whole episode over the map raster in `buf` (RGB8, `size`), in the SVG's order.
fn draw_episode(
    buf: &mut [u8],
    size: (u32, u32),
    st: &Strokes,
    trace: &EpisodeTrace,
    tracks: &[ObstacleTrack],
) -> Result<(), FigureError> {
    let c = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    for track in tracks {
        if track.is_static {
            st.static_obstacle(&c, track.points[0])?;
        } else {
            st.line(
                &c,
                track.points.iter().copied(),
                palette::MOVING_OBSTACLE,
                st.thin,
            )?;
            if let Some(p) = track.points.last() {
                st.moving_obstacle(&c, *p)?;
            }
        }
    }
    let last = trace.paths.len().saturating_sub(1);
    for (k, path) in trace.paths.iter().enumerate() {
        let (colour, w) = if k == last {
            (palette::PATH_CURRENT, st.thick)
        } else {
            (palette::PATH, st.thin)
        };
        st.line(&c, path.iter().copied(), colour, w)?;
    }
    st.line(
        &c,
        trace.robot.iter().map(|p| p.pos()),
        palette::ROBOT,
        st.thick,
    )?;
    for m in &trace.replans {
        st.replan_marker(&c, m.pos, m.success)?;
    }
    st.start_goal(&c, trace)?;
    c.present().map_err(draw_err)
}

/// Draws `footer` into the rows below the map of an RGB8 buffer of `size` (the whole figure).
fn draw_footer(
    buf: &mut [u8],
    size: (u32, u32),
    st: &Strokes,
    footer: &Footer,
) -> Result<(), FigureError> {
    let px = |v: f64| v.round() as i32;
    {
        let c = BitMapBackend::with_buffer(buf, size).into_drawing_area();
        for p in &footer.legend {
            let ((x, y), (sw, sh)) = (p.swatch_xy, p.swatch_wh);
            let (cx, cy, r) = (x + sw / 2.0, y + sh / 2.0, sh / 2.0);
            match p.entry.swatch {
                Swatch::Square(col) => c
                    .draw(&Rectangle::new(
                        [(px(cx - r), px(y)), (px(cx + r), px(y + sh))],
                        rgb(col).filled(),
                    ))
                    .map_err(draw_err)?,
                Swatch::Disk(col) => c
                    .draw(&Circle::new((px(cx), px(cy)), px(r), rgb(col).filled()))
                    .map_err(draw_err)?,
                Swatch::Ring(col) => c
                    .draw(&Circle::new(
                        (px(cx), px(cy)),
                        px(r),
                        rgb(col).stroke_width(st.thin),
                    ))
                    .map_err(draw_err)?,
                Swatch::Line { colour, thick } => c
                    .draw(&PathElement::new(
                        vec![(px(x), px(cy)), (px(x + sw), px(cy))],
                        rgb(colour).stroke_width(if thick { st.thick } else { st.thin }),
                    ))
                    .map_err(draw_err)?,
            }
        }
        let b = &footer.scale;
        let ink = rgb(legend::TEXT).filled();
        let half = b.thickness / 2.0;
        c.draw(&Rectangle::new(
            [(px(b.x0), px(b.y - half)), (px(b.x1), px(b.y + half))],
            ink,
        ))
        .map_err(draw_err)?;
        for x in [b.x0, b.x1 - b.thickness] {
            c.draw(&Rectangle::new(
                [
                    (px(x), px(b.y - b.tick / 2.0)),
                    (px(x + b.thickness), px(b.y + b.tick / 2.0)),
                ],
                ink,
            ))
            .map_err(draw_err)?;
        }
        c.present().map_err(draw_err)?;
    }
    let (w, k) = (size.0 as usize, footer.metrics.k);
    let at = |(x, y): (f64, f64)| (x.round() as usize, y.round() as usize);
    for (line, xy) in &footer.caption {
        draw_text(buf, w, at(*xy), line, k, legend::TEXT);
    }
    for p in &footer.legend {
        draw_text(buf, w, at(p.label_xy), p.entry.label, k, legend::TEXT);
    }
    let b = &footer.scale;
    draw_text(buf, w, at(b.label_xy), &b.label, k, legend::TEXT);
    Ok(())
}

/// Renders the whole episode as a PNG: the map part's larger side is `opts.png_size_px`, and
/// the footer (caption, legend, scale bar) adds rows under it.
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`] (neither happens for a valid trace).
pub fn episode_png(fig: &EpisodeFigure<'_>, opts: &FigureConfig) -> Result<Vec<u8>, FigureError> {
    let (buf, size) = episode_rgb(fig, opts)?;
    encode_png(buf, size)
}

/// The pixels of [`episode_png`]: RGB8, row-major from the top row, and (width, height).
///
/// # Errors
/// [`FigureError::Draw`] (does not happen for a valid trace).
pub fn episode_rgb(
    fig: &EpisodeFigure<'_>,
    opts: &FigureConfig,
) -> Result<(Vec<u8>, (u32, u32)), FigureError> {
    let geom = fig.layer.grid.geom;
    let view = View::fit(&geom, opts.png_size_px);
    let size = (view.width_px.round() as u32, view.height_px.round() as u32);
    let mut buf = background(fig.layer, &view, size, opts.show_band);
    let st = Strokes::new(view, fig.trace.obstacle_radius_m);
    draw_episode(&mut buf, size, &st, fig.trace, &obstacle_tracks(fig.trace))?;
    let footer = legend::footer(
        f64::from(size.0),
        f64::from(size.1),
        view.scale,
        fig.caption,
        opts.show_band,
    );
    let full = (size.0, size.1 + footer.height as u32);
    let bg = palette::BACKGROUND;
    buf.resize(full.0 as usize * full.1 as usize * 3, 0);
    for px in buf[size.0 as usize * size.1 as usize * 3..].chunks_exact_mut(3) {
        px.copy_from_slice(&[bg.0, bg.1, bg.2]);
    }
    draw_footer(&mut buf, full, &st, &footer)?;
    Ok((buf, full))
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
