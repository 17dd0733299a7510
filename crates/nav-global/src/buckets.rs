//! A uniform grid of buckets over points, for exact nearest-neighbour queries.
//!
//! Every query returns exactly what a brute-force scan returns: points ordered by
//! (squared distance, index), the nearest being the first minimum in index order. Rings of
//! buckets are added around the query until no unvisited point can come earlier.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use nav_world::Vec2;

/// Relative margin on the "no unvisited point is closer" bound, so float rounding of squared
/// distances can never reorder a visited and an unvisited point.
const SAFE_MARGIN: f64 = 1e-9;

#[inline]
pub(crate) fn dist2(a: Vec2, b: Vec2) -> f64 {
    let d = a - b;
    d.x * d.x + d.y * d.y
}

/// Points bucketed on a uniform grid; points outside the extent go to the border buckets.
#[derive(Clone)]
pub(crate) struct PointIndex {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
    pts: Vec<Vec2>,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
}

impl PointIndex {
    pub(crate) fn new(origin: Vec2, extent: Vec2, cell: f64) -> Self {
        let nx = ((extent.x / cell).ceil() as usize).max(1);
        let ny = ((extent.y / cell).ceil() as usize).max(1);
        Self {
            origin,
            cell,
            nx,
            ny,
            buckets: vec![Vec::new(); nx * ny],
            pts: Vec::new(),
            heap: BinaryHeap::new(),
        }
    }

    /// Same layout as `new`? Then the index can be reused after `clear`.
    pub(crate) fn fits(&self, origin: Vec2, extent: Vec2, cell: f64) -> bool {
        let nx = ((extent.x / cell).ceil() as usize).max(1);
        let ny = ((extent.y / cell).ceil() as usize).max(1);
        self.origin == origin && self.cell == cell && self.nx == nx && self.ny == ny
    }

    pub(crate) fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.pts.clear();
    }

    pub(crate) fn len(&self) -> usize {
        self.pts.len()
    }

    pub(crate) fn point(&self, k: usize) -> Vec2 {
        self.pts[k]
    }

    #[inline]
    fn bucket_xy(&self, p: Vec2) -> (usize, usize) {
        let fx = (p.x - self.origin.x) / self.cell;
        let fy = (p.y - self.origin.y) / self.cell;
        let clip = |f: f64, n: usize| {
            if f.is_nan() || f < 0.0 {
                0
            } else {
                (f as usize).min(n - 1)
            }
        };
        (clip(fx, self.nx), clip(fy, self.ny))
    }

    pub(crate) fn insert(&mut self, p: Vec2) -> usize {
        let k = self.pts.len();
        let (bx, by) = self.bucket_xy(p);
        self.buckets[by * self.nx + bx].push(k as u32);
        self.pts.push(p);
        k
    }

    /// True if a point equal to `p` (both coordinates exactly) is indexed.
    pub(crate) fn contains_exact(&self, p: Vec2) -> bool {
        let (bx, by) = self.bucket_xy(p);
        self.buckets[by * self.nx + bx]
            .iter()
            .any(|&k| self.pts[k as usize] == p)
    }

    /// Squared radius within which every point has been visited once rings 0..=r around
    /// bucket (cx, cy) are in; `None` when the rings cover the whole grid.
    fn safe2(&self, q: Vec2, cx: usize, cy: usize, r: usize) -> Option<f64> {
        let mut safe = f64::INFINITY;
        if cx > r {
            safe = safe.min(q.x - (self.origin.x + (cx - r) as f64 * self.cell));
        }
        if cx + r + 1 < self.nx {
            safe = safe.min(self.origin.x + (cx + r + 1) as f64 * self.cell - q.x);
        }
        if cy > r {
            safe = safe.min(q.y - (self.origin.y + (cy - r) as f64 * self.cell));
        }
        if cy + r + 1 < self.ny {
            safe = safe.min(self.origin.y + (cy + r + 1) as f64 * self.cell - q.y);
        }
        safe.is_finite()
            .then(|| (safe.max(0.0) * safe.max(0.0)) * (1.0 - SAFE_MARGIN))
    }

    /// Calls `f` for every bucket at Chebyshev ring distance `r` from (cx, cy).
    fn for_ring(&self, cx: usize, cy: usize, r: usize, mut f: impl FnMut(&[u32])) {
        let (cx, cy, r) = (cx as i64, cy as i64, r as i64);
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let mut visit = |bx: i64, by: i64| {
            if (0..nx).contains(&bx) && (0..ny).contains(&by) {
                f(&self.buckets[(by * nx + bx) as usize]);
            }
        };
        if r == 0 {
            visit(cx, cy);
            return;
        }
        for bx in (cx - r).max(0)..=(cx + r).min(nx - 1) {
            visit(bx, cy - r);
            visit(bx, cy + r);
        }
        for by in (cy - r + 1).max(0)..=(cy + r - 1).min(ny - 1) {
            visit(cx - r, by);
            visit(cx + r, by);
        }
    }

    /// The nearest point: smallest squared distance, first index among equals. `None` if empty.
    pub(crate) fn nearest(&self, q: Vec2) -> Option<usize> {
        if self.pts.is_empty() {
            return None;
        }
        let (cx, cy) = self.bucket_xy(q);
        let mut best: Option<(f64, u32)> = None;
        let mut r = 0;
        loop {
            self.for_ring(cx, cy, r, |b| {
                for &k in b {
                    let d2 = dist2(self.pts[k as usize], q);
                    let better = match best {
                        None => true,
                        Some((bd, bk)) => d2 < bd || (d2 == bd && k < bk),
                    };
                    if better {
                        best = Some((d2, k));
                    }
                }
            });
            match (self.safe2(q, cx, cy, r), best) {
                (None, _) => break,
                (Some(s2), Some((bd, _))) if bd < s2 => break,
                _ => r += 1,
            }
        }
        best.map(|(_, k)| k as usize)
    }

    /// Indices of the points with distance strictly below `radius`, ascending.
    pub(crate) fn within(&self, q: Vec2, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        if radius.is_nan() || radius <= 0.0 {
            return;
        }
        let (x0, y0) = self.bucket_xy(q - Vec2::splat(radius));
        let (x1, y1) = self.bucket_xy(q + Vec2::splat(radius));
        for by in y0..=y1 {
            for bx in x0..=x1 {
                for &k in &self.buckets[by * self.nx + bx] {
                    if libm::sqrt(dist2(self.pts[k as usize], q)) < radius {
                        out.push(k as usize);
                    }
                }
            }
        }
        out.sort_unstable();
    }

    /// Streams every point in (squared distance, index) order to `visit` until it returns
    /// `false`. Result-identical to sorting all points, but only touches nearby buckets.
    pub(crate) fn sorted_from(&mut self, q: Vec2, mut visit: impl FnMut(usize) -> bool) {
        let mut heap = std::mem::take(&mut self.heap);
        heap.clear();
        let (cx, cy) = self.bucket_xy(q);
        let mut r = 0;
        let mut safe = self.add_ring(&mut heap, q, cx, cy, r);
        'outer: loop {
            while let Some(&Reverse((d2b, k))) = heap.peek() {
                if let Some(s2) = safe
                    && f64::from_bits(d2b) >= s2
                {
                    break;
                }
                heap.pop();
                if !visit(k as usize) {
                    break 'outer;
                }
            }
            if safe.is_none() {
                break; // everything was added and streamed
            }
            r += 1;
            safe = self.add_ring(&mut heap, q, cx, cy, r);
        }
        self.heap = heap;
    }

    fn add_ring(
        &self,
        heap: &mut BinaryHeap<Reverse<(u64, u32)>>,
        q: Vec2,
        cx: usize,
        cy: usize,
        r: usize,
    ) -> Option<f64> {
        self.for_ring(cx, cy, r, |b| {
            for &k in b {
                // Non-negative f64 bits order as the values.
                heap.push(Reverse((dist2(self.pts[k as usize], q).to_bits(), k)));
            }
        });
        self.safe2(q, cx, cy, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::rng::{stream_rng, uniform};

    #[test]
    fn queries_match_brute_force() {
        let mut rng = stream_rng(3, 900);
        for trial in 0..20 {
            let mut idx =
                PointIndex::new(Vec2::ZERO, Vec2::new(25.0, 25.0), 0.5 + trial as f64 * 0.1);
            let n = 50 + trial * 40;
            for k in 0..n {
                // Some points off the map, some duplicated to exercise ties.
                let p = if k % 7 == 3 && k > 0 {
                    idx.point(k / 2)
                } else {
                    Vec2::new(uniform(&mut rng, -2.0, 27.0), uniform(&mut rng, -2.0, 27.0))
                };
                idx.insert(p);
            }
            let pts: Vec<Vec2> = (0..n).map(|k| idx.point(k)).collect();
            for _ in 0..20 {
                let q = Vec2::new(uniform(&mut rng, -3.0, 28.0), uniform(&mut rng, -3.0, 28.0));
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| {
                    dist2(pts[a], q)
                        .total_cmp(&dist2(pts[b], q))
                        .then(a.cmp(&b))
                });
                assert_eq!(idx.nearest(q), Some(order[0]));
                let mut got = Vec::new();
                idx.sorted_from(q, |k| {
                    got.push(k);
                    true
                });
                assert_eq!(got, order, "trial {trial}");
                let mut first = Vec::new();
                idx.sorted_from(q, |k| {
                    first.push(k);
                    first.len() < 5
                });
                assert_eq!(first, order[..5]);
                let rad = uniform(&mut rng, 0.0, 4.0);
                let mut w = Vec::new();
                idx.within(q, rad, &mut w);
                let brute: Vec<usize> = (0..n)
                    .filter(|&k| libm::sqrt(dist2(pts[k], q)) < rad)
                    .collect();
                assert_eq!(w, brute);
                assert!(idx.contains_exact(pts[n / 3]));
                assert!(!idx.contains_exact(q));
            }
        }
    }
}
