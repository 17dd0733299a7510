//! The episode as an animated GIF: one frame per recorded state (frame 0 at reset, frame k
//! after control step k), each showing the obstacles' tracks so far, the reference path in
//! force, the robot's trajectory so far and the replanning points so far.
//!
//! What only grows (tracks, trajectory, markers) is drawn once, segment by segment, on a
//! persistent canvas over the map raster; each frame copies it and adds what moves. That keeps
//! the cost linear in the episode length. The figures use a few flat colours, so the GIF
//! encoder finds an exact palette instead of quantising.

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};
use plotters::prelude::*;

use super::episode_png::{Strokes, background, draw_err};
use super::scene::{View, obstacle_tracks, palette, path_at};
use super::{EpisodeFigure, FigureConfig, FigureError};

fn encode_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Encode {
        format: "gif",
        message: e.to_string(),
    }
}

/// Renders the animation at `opts.gif_size_px` with `opts.gif_frame_delay_ms` per frame,
/// looping forever.
///
/// # Errors
/// [`FigureError::Draw`] or [`FigureError::Encode`] (neither happens for a valid trace).
pub fn episode_gif(fig: &EpisodeFigure<'_>, opts: &FigureConfig) -> Result<Vec<u8>, FigureError> {
    let trace = fig.trace;
    let geom = fig.layer.grid.geom;
    let view = View::fit(&geom, opts.gif_size_px);
    let size = (view.width_px.round() as u32, view.height_px.round() as u32);
    let st = Strokes::new(view, trace.obstacle_radius_m);
    let tracks = obstacle_tracks(trace);
    let mut trails = background(fig.layer, &view, size, opts.show_band);
    let mut frame = trails.clone();
    let mut rgba = vec![255u8; frame.len() / 3 * 4];
    let mut out = Vec::new();
    {
        // Speed 10 is image's default; it only matters if a frame ever has > 256 colours.
        let mut enc = GifEncoder::new_with_speed(&mut out, 10);
        enc.set_repeat(Repeat::Infinite).map_err(encode_err)?;
        let delay = Delay::from_numer_denom_ms(opts.gif_frame_delay_ms, 1);
        let mut next_marker = 0;
        for k in 0..trace.robot.len().max(1) {
            {
                let c = BitMapBackend::with_buffer(&mut trails, size).into_drawing_area();
                for track in &tracks {
                    if track.is_static {
                        if k == 0 {
                            st.static_obstacle(&c, track.points[0])?;
                        }
                    } else if k >= 1 && k < track.points.len() {
                        st.line(
                            &c,
                            track.points[k - 1..=k].iter().copied(),
                            palette::MOVING_OBSTACLE,
                            st.thin,
                        )?;
                    }
                }
                if k >= 1 && k < trace.robot.len() {
                    st.line(
                        &c,
                        trace.robot[k - 1..=k].iter().map(|p| p.pos()),
                        palette::ROBOT,
                        st.thick,
                    )?;
                }
                while let Some(m) = trace
                    .replans
                    .get(next_marker)
                    .filter(|m| m.control_step as usize <= k)
                {
                    st.replan_marker(&c, m.pos, m.success)?;
                    next_marker += 1;
                }
                c.present().map_err(draw_err)?;
            }
            frame.copy_from_slice(&trails);
            {
                let c = BitMapBackend::with_buffer(&mut frame, size).into_drawing_area();
                if let Some(path) = trace.paths.get(path_at(trace, k)) {
                    st.line(&c, path.iter().copied(), palette::PATH_CURRENT, st.thin)?;
                }
                for track in tracks.iter().filter(|t| !t.is_static) {
                    if let Some(p) = track.points.get(k) {
                        st.moving_obstacle(&c, *p)?;
                    }
                }
                st.start_goal(&c, trace)?;
                if let Some(p) = trace.robot.get(k) {
                    st.robot(&c, p.pos())?;
                }
                c.present().map_err(draw_err)?;
            }
            for (dst, src) in rgba.chunks_exact_mut(4).zip(frame.chunks_exact(3)) {
                dst[..3].copy_from_slice(src);
            }
            let img = RgbaImage::from_raw(size.0, size.1, rgba.clone())
                .ok_or_else(|| encode_err("buffer size mismatch"))?;
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(encode_err)?;
        }
    }
    Ok(out)
}
