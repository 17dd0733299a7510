//! The sampling planners' straight-edge test (docs/original-behaviour.md §6.2, 6.3): 10 `linspace`
//! points, both ends
//! included; the edge is invalid if any point's (clipped) cell is band or occupied.

use nav_world::{BlockedGrid, Vec2};

/// Points tested along an edge, both ends included.
pub const SEGMENT_CHECK_POINTS: usize = 10;

/// The k-th of `SEGMENT_CHECK_POINTS` evenly spaced points from `a` to `b`, computed as NumPy's
/// `linspace` does (start + k * step, the last point exactly `b`).
#[inline]
pub(crate) fn linspace_point(a: Vec2, b: Vec2, k: usize) -> Vec2 {
    let last = SEGMENT_CHECK_POINTS - 1;
    if k == last {
        return b;
    }
    let step = (b - a) / last as f64;
    a + step * k as f64
}

/// True if all 10 check points of the edge a -> b are on free cells.
#[inline]
pub fn segment_free(map: &BlockedGrid, a: Vec2, b: Vec2) -> bool {
    (0..SEGMENT_CHECK_POINTS).all(|k| !map.is_blocked_world(linspace_point(a, b, k)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::{Cell, GridGeometry, blocked};

    #[test]
    fn only_the_ten_points_are_checked() {
        let g = GridGeometry {
            width: 20,
            height: 1,
            resolution: 0.1,
            origin: Vec2::ZERO,
        };
        let mut m = BlockedGrid::new_free(g);
        // From x = 0.05 to 1.85 the points fall every 0.2 m: cells 0, 2, 4, ... 18.
        let (a, b) = (Vec2::new(0.05, 0.05), Vec2::new(1.85, 0.05));
        m.cells[g.idx(Cell::new(3, 0))] = blocked::BAND;
        assert!(
            segment_free(&m, a, b),
            "cell 3 lies between two check points"
        );
        m.cells[g.idx(Cell::new(4, 0))] = blocked::BAND;
        assert!(!segment_free(&m, a, b));
        assert_eq!(linspace_point(a, b, 9), b);
    }
}
