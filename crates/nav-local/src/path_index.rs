//! Exact nearest-point queries on a reference path, and the original's sub-goal walk.
//!
//! Both local planners ask "which path point is nearest to q?" many times per control step
//! (DWA: once per feasible candidate; MPC: once per predicted state). A brute-force scan of a
//! 350-point path is too slow for the budget, so the points are grouped in blocks of 8 and
//! super-blocks of 64 with bounding circles, and a group is skipped when its circle is farther
//! than the best distance so far (plus a rounding margin). Squared distances decide, a square
//! root is taken only on improvement, and near-ties are settled on the square roots, so the
//! answer is exactly the brute-force first minimum of `norm(p_i - q)` (tested below).

use nav_world::Vec2;
use nav_world::math::norm;

/// Which index the sub-goal walk returns once the accumulated length exceeds the look-ahead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SubGoalRule {
    /// DWA: the index after the segment that crossed the look-ahead (k + 1).
    Next,
    /// MPC: the index at the start of that segment (k).
    Start,
}

/// Points per block; blocks per super-block.
const BLOCK: usize = 8;
const SUPER: usize = 8;

/// A bounding circle of a run of path points.
#[derive(Debug, Clone, Copy, Default)]
struct Circle {
    c: Vec2,
    r: f64,
}

impl Circle {
    fn around(pts: &[Vec2]) -> Self {
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in pts {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let c = (lo + hi) * 0.5;
        let r = pts.iter().map(|p| norm(*p - c)).fold(0.0, f64::max);
        // Inflate for rounding: the circle must contain every point for the skip to be exact.
        Self {
            c,
            r: r * (1.0 + 1e-12) + 1e-9,
        }
    }

    /// True when every point inside is certainly farther from q than `best` (+ margin).
    #[inline]
    fn beyond(&self, q: Vec2, best: f64) -> bool {
        let (dx, dy) = (self.c.x - q.x, self.c.y - q.y);
        let reach = best + self.r;
        let reach = reach + 1e-9 + 1e-12 * reach;
        dx * dx + dy * dy > reach * reach
    }
}

/// A copy of the current reference path with segment lengths and bounding circles.
/// Rebuilt only when the path's contents change (once per replan), so steps do not allocate.
#[derive(Debug, Clone, Default)]
pub(crate) struct PathIndex {
    pts: Vec<Vec2>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// `seg[k] = norm(pts[k + 1] - pts[k])`.
    seg: Vec<f64>,
    blocks: Vec<Circle>,
    supers: Vec<Circle>,
}

/// The running best of a nearest-point scan.
struct Best {
    i: usize,
    d2: f64,
    d: f64,
}

impl Best {
    #[inline]
    fn offer(&mut self, i: usize, d2: f64) {
        // Clearly smaller squares have strictly smaller roots (a relative gap of 1e-15 is more
        // than two ulps after the square root); near-ties compare the roots themselves.
        if d2 < self.d2 * (1.0 - 1e-15) {
            *self = Best {
                i,
                d2,
                d: libm::sqrt(d2),
            };
        } else if d2 <= self.d2 * (1.0 + 1e-15) {
            let d = libm::sqrt(d2);
            if d < self.d || (d == self.d && i < self.i) {
                *self = Best { i, d2, d };
            }
        }
    }
}

impl PathIndex {
    /// Makes the index describe `path` (no work when the contents are unchanged).
    pub(crate) fn update(&mut self, path: &[Vec2]) {
        if self.pts.as_slice() == path {
            return;
        }
        self.pts.clear();
        self.pts.extend_from_slice(path);
        self.xs.clear();
        self.xs.extend(path.iter().map(|p| p.x));
        self.ys.clear();
        self.ys.extend(path.iter().map(|p| p.y));
        self.seg.clear();
        self.seg.extend(path.windows(2).map(|w| norm(w[1] - w[0])));
        self.blocks.clear();
        self.blocks.extend(path.chunks(BLOCK).map(Circle::around));
        self.supers.clear();
        self.supers
            .extend(path.chunks(BLOCK * SUPER).map(Circle::around));
    }

    pub(crate) fn points(&self) -> &[Vec2] {
        &self.pts
    }

    /// First index of the minimum of `norm(p_i - q)` over the whole path, and that distance.
    /// `hint` is any index (usually the answer of a nearby query); it only speeds things up.
    /// The path must not be empty.
    pub(crate) fn nearest(&self, q: Vec2, hint: usize) -> (usize, f64) {
        let n = self.pts.len();
        debug_assert!(n > 0);
        let hint = hint.min(n - 1);
        let d2 = self.d2(hint, q);
        let mut best = Best {
            i: hint,
            d2,
            d: libm::sqrt(d2),
        };
        for (s, sc) in self.supers.iter().enumerate() {
            if sc.beyond(q, best.d) {
                continue;
            }
            let b_end = ((s + 1) * SUPER).min(self.blocks.len());
            for b in s * SUPER..b_end {
                if self.blocks[b].beyond(q, best.d) {
                    continue;
                }
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    best.offer(i, self.d2(i, q));
                }
            }
        }
        if best.d.is_nan() {
            // Only with NaN coordinates: report the first point, as an argmin over NaN would.
            return (0, norm(self.pts[0] - q));
        }
        (best.i, best.d)
    }

    /// Squared distance, computed exactly as `norm(p_i - q)` squares it.
    #[inline]
    fn d2(&self, i: usize, q: Vec2) -> f64 {
        let (dx, dy) = (self.xs[i] - q.x, self.ys[i] - q.y);
        dx * dx + dy * dy
    }

    /// The original's `_search_sub_goal`: walk forward from `n0` accumulating segment lengths;
    /// at the first segment k -> k+1 that makes the sum exceed `ahead`, return k + 1 (`Next`)
    /// or k (`Start`); the last index when the path ends first.
    pub(crate) fn sub_goal(&self, n0: usize, ahead: f64, rule: SubGoalRule) -> usize {
        let n = self.pts.len();
        let mut acc = 0.0;
        for k in n0..n.saturating_sub(1) {
            acc += self.seg[k];
            if acc > ahead {
                return match rule {
                    SubGoalRule::Next => k + 1,
                    SubGoalRule::Start => k,
                };
            }
        }
        n.saturating_sub(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(path: &[Vec2], q: Vec2) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (i, p) in path.iter().enumerate() {
            let d = norm(*p - q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }

    fn line(from: Vec2, to: Vec2, step: f64) -> Vec<Vec2> {
        let n = (norm(to - from) / step).round() as usize;
        (0..=n)
            .map(|k| from + (to - from) * (k as f64 / n as f64))
            .collect()
    }

    #[test]
    fn nearest_matches_brute_force_on_a_straight_path() {
        let path = line(Vec2::new(1.0, 1.0), Vec2::new(24.0, 20.0), 0.1);
        let mut ix = PathIndex::default();
        ix.update(&path);
        for k in 0..200 {
            let q = Vec2::new(0.37 * k as f64 % 26.0, 0.91 * k as f64 % 23.0);
            for hint in [0, 57, path.len() - 1] {
                assert_eq!(ix.nearest(q, hint), brute(&path, q), "q {q} hint {hint}");
            }
        }
    }

    #[test]
    fn ties_resolve_to_the_first_index() {
        // A path that comes back on itself: points 0 and 4 coincide.
        let path = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ];
        let mut ix = PathIndex::default();
        ix.update(&path);
        assert_eq!(ix.nearest(Vec2::new(-0.5, 0.0), 4), (0, 0.5));
        assert_eq!(ix.nearest(Vec2::new(1.0, 0.3), 3).0, 1);
    }

    #[test]
    fn sub_goal_walk_follows_both_rules() {
        // 21 points 0.5 m apart: every partial sum is exact.
        let path: Vec<Vec2> = (0..21).map(|k| Vec2::new(k as f64 * 0.5, 0.0)).collect();
        let mut ix = PathIndex::default();
        ix.update(&path);
        // From index 2, 2.0 m is exactly 4 segments: not exceeded until the 5th (k = 6).
        assert_eq!(ix.sub_goal(2, 2.0, SubGoalRule::Next), 7);
        assert_eq!(ix.sub_goal(2, 2.0, SubGoalRule::Start), 6);
        assert_eq!(ix.sub_goal(2, 100.0, SubGoalRule::Next), 20);
        assert_eq!(ix.sub_goal(20, 0.0, SubGoalRule::Start), 20);
        // A look-ahead shorter than the first segment: MPC's rule returns n0 itself.
        assert_eq!(ix.sub_goal(3, 0.1, SubGoalRule::Start), 3);
        assert_eq!(ix.sub_goal(3, 0.1, SubGoalRule::Next), 4);
    }

    proptest! {
        #[test]
        fn nearest_is_exact_on_random_polylines(
            steps in prop::collection::vec((-1.5f64..1.5, -1.5f64..1.5), 1..120),
            start in (0.0f64..25.0, 0.0f64..25.0),
            q in (-5.0f64..30.0, -5.0f64..30.0),
            hint in 0usize..200,
        ) {
            let mut p = Vec2::new(start.0, start.1);
            let mut path = vec![p];
            for (dx, dy) in steps {
                p += Vec2::new(dx, dy);
                path.push(p);
            }
            let mut ix = PathIndex::default();
            ix.update(&path);
            let q = Vec2::new(q.0, q.1);
            prop_assert_eq!(ix.nearest(q, hint), brute(&path, q));
        }

        #[test]
        fn nearest_is_exact_with_many_ties_on_a_lattice(
            steps in prop::collection::vec((-1i32..=1, -1i32..=1), 1..150),
            q in (-20i32..20, -20i32..20),
            hint in 0usize..200,
        ) {
            // Lattice points 0.1 m apart (inexact in binary) and lattice queries: many
            // distances tie or differ by one rounding.
            let (mut i, mut j) = (0, 0);
            let mut path = vec![Vec2::new(5.0, 5.0)];
            for (di, dj) in steps {
                i += di;
                j += dj;
                path.push(Vec2::new(5.0 + 0.1 * i as f64, 5.0 + 0.1 * j as f64));
            }
            let mut ix = PathIndex::default();
            ix.update(&path);
            let q = Vec2::new(5.0 + 0.1 * q.0 as f64, 5.0 + 0.1 * q.1 as f64);
            prop_assert_eq!(ix.nearest(q, hint), brute(&path, q));
        }
    }
}
