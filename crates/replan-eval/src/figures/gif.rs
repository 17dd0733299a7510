//! The episode as an animated GIF: one frame per recorded state (frame 0 at reset, frame k
//! after control step k), each showing the obstacles' tracks so far, the reference path in
//! force, the robot's trajectory so far and the replanning points so far.
//!
//! The map raster is computed once and copied into every frame. The figures use a few flat
//! colours, so the GIF encoder finds an exact palette instead of quantising.

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

use super::episode_png::{Overlay, background, draw_overlay};
use super::scene::{View, obstacle_tracks};
use super::{EpisodeFigure, FigureError, FigureOptions};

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
pub fn episode_gif(fig: &EpisodeFigure<'_>, opts: &FigureOptions) -> Result<Vec<u8>, FigureError> {
    let geom = fig.layer.grid.geom;
    let view = View::fit(&geom, opts.gif_size_px);
    let size = (view.width_px.round() as u32, view.height_px.round() as u32);
    let map = background(fig.layer, &view, size, opts.show_band);
    let tracks = obstacle_tracks(fig.trace);
    let mut out = Vec::new();
    {
        // Speed 10 is image's default; it only matters if a frame ever has > 256 colours.
        let mut enc = GifEncoder::new_with_speed(&mut out, 10);
        enc.set_repeat(Repeat::Infinite).map_err(encode_err)?;
        let delay = Delay::from_numer_denom_ms(opts.gif_frame_delay_ms, 1);
        let mut rgb = map.clone();
        for k in 0..fig.trace.robot.len().max(1) {
            rgb.copy_from_slice(&map);
            draw_overlay(
                &mut rgb,
                size,
                &view,
                &Overlay {
                    trace: fig.trace,
                    tracks: &tracks,
                    upto: Some(k),
                },
            )?;
            let mut rgba = Vec::with_capacity(rgb.len() / 3 * 4);
            for px in rgb.chunks_exact(3) {
                rgba.extend_from_slice(&[px[0], px[1], px[2], 255]);
            }
            let img = RgbaImage::from_raw(size.0, size.1, rgba)
                .ok_or_else(|| encode_err("buffer size mismatch"))?;
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(encode_err)?;
        }
    }
    Ok(out)
}
