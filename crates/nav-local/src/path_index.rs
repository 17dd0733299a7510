//! Exact nearest-point queries on a reference path, and the original's sub-goal walk.
//!
//! Both local planners ask "which path point is nearest to q?" many times per control step
//! (DWA: once per feasible candidate; MPC: once per predicted state). A brute-force scan of a
//! 350-point path is too slow for the budget, so the scan skips points that provably cannot
//! beat the best distance so far: by the triangle inequality, a point whose arc length along
//! the path differs from point i's by less than `d_i - best` is farther than `best`. The
//! result is identical to the brute-force first minimum of `norm(p_i - q)` (tested below).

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

/// A copy of the current reference path with its segment and cumulative arc lengths.
/// Rebuilt only when the path's contents change (once per replan), so steps do not allocate.
#[derive(Debug, Clone, Default)]
pub(crate) struct PathIndex {
    pts: Vec<Vec2>,
    /// `seg[k] = norm(pts[k + 1] - pts[k])`.
    seg: Vec<f64>,
    /// `arc[k]` = sum of `seg[..k]`.
    arc: Vec<f64>,
    /// Absolute slack of the skip test, covering rounding in `arc` and the distances.
    margin: f64,
}

impl PathIndex {
    /// Makes the index describe `path` (no work when the contents are unchanged).
    pub(crate) fn update(&mut self, path: &[Vec2]) {
        if self.pts.as_slice() == path {
            return;
        }
        self.pts.clear();
        self.pts.extend_from_slice(path);
        self.seg.clear();
        self.arc.clear();
        let mut acc = 0.0;
        for (k, p) in path.iter().enumerate() {
            self.arc.push(acc);
            if let Some(q) = path.get(k + 1) {
                let s = norm(*q - *p);
                self.seg.push(s);
                acc += s;
            }
        }
        // Rounding of a cumulative sum of n terms is below n * eps * total; keep a wide margin.
        let total = if acc.is_finite() { acc } else { 0.0 };
        self.margin = 1e-9 + 1e-15 * (path.len() as f64 + 4.0) * total;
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
        // `thr` is the distance of some path point: nothing farther than it can be the minimum.
        let mut thr = norm(self.pts[hint] - q);
        let mut best = (usize::MAX, f64::INFINITY);
        let mut i = 0;
        while i < n {
            let d = norm(self.pts[i] - q);
            if d < best.1 {
                best = (i, d);
            }
            if d < thr {
                thr = d;
            }
            let gap = d - thr - self.margin - 1e-12 * d;
            i = if gap > 0.0 {
                self.first_beyond(i, gap)
            } else {
                i + 1
            };
        }
        if best.0 == usize::MAX {
            // Only with NaN coordinates: report the first point, as an argmin over NaN would.
            return (0, norm(self.pts[0] - q));
        }
        best
    }

    /// First k > i with `arc[k] >= arc[i] + gap` (or n): every point before it is within
    /// `gap` of point i along the path, hence farther from the query than the threshold.
    fn first_beyond(&self, i: usize, gap: f64) -> usize {
        let target = self.arc[i] + gap;
        let n = self.arc.len();
        // Most skips near the minimum are short; check a few neighbours before bisecting.
        let mut k = i + 1;
        let stop = (i + 5).min(n);
        while k < stop {
            if self.arc[k] >= target {
                return k;
            }
            k += 1;
        }
        if k >= n {
            return n;
        }
        k + self.arc[k..].partition_point(|&a| a < target)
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
    }
}
