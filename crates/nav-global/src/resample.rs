//! The sampling planners' post-processing (docs/original-behaviour.md §6.2, 6.3): drop
//! near-duplicate points, then
//! interpolate at 0.1 m.

use nav_world::Vec2;

use crate::smoothing::seg_len;

/// Spacing of the interpolated path and the down-sampling threshold, metres.
pub const RESAMPLE_STEP_M: f64 = 0.1;

/// Keeps the first point, then point k+1 whenever the original points k and k+1 are more
/// than 0.1 m apart (docs/original-behaviour.md §6.2 (a)).
pub fn downsample(path: &[Vec2]) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(path.len());
    if let Some(&p0) = path.first() {
        out.push(p0);
    }
    for w in path.windows(2) {
        if seg_len(w[0], w[1]) > RESAMPLE_STEP_M {
            out.push(w[1]);
        }
    }
    out
}

/// Splits each segment of length l into floor(l / 0.1) equal sub-steps and appends each
/// sub-step's end point; a segment shorter than 0.1 m adds nothing (docs/original-behaviour.md §6.2
/// (b)). The first
/// point is kept.
pub fn interpolate(path: &[Vec2]) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(path.len() * 4);
    if let Some(&p0) = path.first() {
        out.push(p0);
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let m = (seg_len(a, b) / RESAMPLE_STEP_M).floor() as usize;
        for s in 1..m {
            out.push(a + (b - a) * (s as f64 / m as f64));
        }
        if m > 0 {
            out.push(b); // exactly, so the path ends on the goal
        }
    }
    out
}

/// `interpolate(downsample(path))`.
pub fn resample(path: &[Vec2]) -> Vec<Vec2> {
    interpolate(&downsample(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsample_then_interpolate() {
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(0.35, 0.0),
            Vec2::new(0.40, 0.0),
        ];
        let d = downsample(&p);
        assert_eq!(d, vec![Vec2::new(0.0, 0.0), Vec2::new(0.35, 0.0)]);
        let r = interpolate(&d);
        // floor(0.35 / 0.1) = 3 sub-steps of 0.11666 m.
        assert_eq!(r.len(), 4);
        assert!((r[1].x - 0.35 / 3.0).abs() < 1e-12);
        assert_eq!(r[3], Vec2::new(0.35, 0.0));
        // A segment shorter than 0.1 m adds nothing.
        assert_eq!(interpolate(&[Vec2::ZERO, Vec2::new(0.09, 0.0)]).len(), 1);
    }
}
