//! The original's path smoothing and path lengths (docs/original-behaviour.md §11.2, 6.3).
//!
//! Smoothing is a moving average over the index window [i - 5, i + 5), clipped at the ends: up
//! to 10 points, asymmetric (5 before, the point itself and 4 after). The optimal length OL of
//! an episode is the length of the smoothed Dijkstra path.

use nav_world::Vec2;

/// Half-window of the moving average: indices [i - 5, i + 5).
pub const SMOOTHING_HALF_WINDOW: usize = 5;

/// Moving average of `path` over indices [i - 5, i + 5), clipped to the path
/// (docs/original-behaviour.md §11.2).
pub fn smooth(path: &[Vec2]) -> Vec<Vec2> {
    let n = path.len();
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(SMOOTHING_HALF_WINDOW);
            let hi = (i + SMOOTHING_HALF_WINDOW).min(n);
            let sum = path[lo..hi].iter().fold(Vec2::ZERO, |a, &p| a + p);
            sum / (hi - lo) as f64
        })
        .collect()
}

/// Sum of segment lengths, metres (0 for fewer than two points).
pub fn path_length(path: &[Vec2]) -> f64 {
    path.windows(2).map(|w| seg_len(w[0], w[1])).sum()
}

/// Length of the smoothed path, metres: the original's optimal length OL
/// (docs/original-behaviour.md §11.2).
pub fn smoothed_length(path: &[Vec2]) -> f64 {
    path_length(&smooth(path))
}

/// Euclidean distance with libm (portable results).
pub(crate) fn seg_len(a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    libm::sqrt(d.x * d.x + d.y * d.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_is_five_before_and_four_after() {
        let p: Vec<Vec2> = (0..20).map(|k| Vec2::new(k as f64, 0.0)).collect();
        let s = smooth(&p);
        // i = 10: mean of 5..=14 = 9.5 (asymmetric window).
        assert_eq!(s[10].x, 9.5);
        // i = 0: mean of 0..=4 = 2; i = 19: mean of 14..=19 = 16.5.
        assert_eq!(s[0].x, 2.0);
        assert_eq!(s[19].x, 16.5);
        assert_eq!(path_length(&p), 19.0);
        assert_eq!(smoothed_length(&p), 14.5);
        assert!(smooth(&[]).is_empty());
        assert_eq!(path_length(&p[..1]), 0.0);
    }
}
