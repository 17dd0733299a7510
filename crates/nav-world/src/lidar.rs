//! The simulated laser scan of the original (docs/original-behaviour.md §5.1-5.4): 200 world-frame
//! rays stepped in
//! float32 over the merged map, first hit per ray; the scan points relative to the robot with the
//! blind-sector QUIRK; and the 20-point down-sampling of the observation.

use std::sync::{Arc, OnceLock};

use crate::grid::Cell;
use crate::math::{Pose, Vec2, to_robot_frame, wrap_angle};
use crate::ray_table::{self, RayTable, TableKey};
use crate::world::MergedMap;

/// Ray directions and range of the original's simulated lidar.
#[derive(Debug, Clone)]
pub struct Lidar {
    angles: Vec<f32>,
    /// Stretched directions (di, dj): the larger component is (about) +-1
    /// (docs/original-behaviour.md §5.2 step 1).
    dirs: Vec<(f32, f32)>,
    range_m: f32,
    /// The ray table of the first grid scanned (built or taken from the process-wide cache).
    table: OnceLock<(TableKey, Option<Arc<RayTable>>)>,
}

impl Default for Lidar {
    /// 200 rays at linspace(-pi, pi, 200) (both ends included), range 10 m
    /// (docs/original-behaviour.md §5.1).
    fn default() -> Self {
        Self::new(200, 10.0)
    }
}

impl Lidar {
    /// `n_rays` world-frame rays at NumPy's linspace(-pi, pi, n_rays) cast to float32, range in metres.
    pub fn new(n_rays: usize, range_m: f64) -> Self {
        let angles = linspace(-std::f64::consts::PI, std::f64::consts::PI, n_rays)
            .into_iter()
            .map(|a| a as f32)
            .collect::<Vec<_>>();
        let dirs = angles
            .iter()
            .map(|&a| {
                let (c, s) = (libm::cosf(a), libm::sinf(a));
                // The stretch factor is a double division cast to float32, then float32 products.
                let stretch = (1.0f64 / c.abs().max(s.abs()) as f64) as f32;
                (c * stretch, s * stretch)
            })
            .collect();
        Self {
            angles,
            dirs,
            range_m: range_m as f32,
            table: OnceLock::new(),
        }
    }

    /// Ray angles (float32 radians, world frame).
    pub fn angles(&self) -> &[f32] {
        &self.angles
    }

    /// Stretched ray steps (di, dj) in cells per step.
    pub fn directions(&self) -> &[(f32, f32)] {
        &self.dirs
    }

    /// Largest squared cell offset a ray may reach before the range stop (r <= range / res).
    fn range_d2(&self, res: f32) -> i64 {
        let range_px = self.range_m / res;
        let mut d2 = (range_px as f64 * range_px as f64) as i64 + 2;
        while d2 > 0 && (d2 as f32).sqrt() > range_px {
            d2 -= 1;
        }
        d2
    }

    /// Casts every ray from the clipped cell of `pos` over `map` and writes the unique hit cells,
    /// sorted i-major then j-minor, into `hits` (cleared first).
    ///
    /// Same result as `scan_plain`, faster: each ray reads its exact tested-cell sequence from a
    /// table built once per lidar and grid size (`ray_table`: the float32 stepping simulated
    /// for every origin, repeated cells dropped, one bit per cell for an i or a j unit move)
    /// and only tests those cells; the border stop is applied by the count of cells. Without a table (very long ranges) the rays skip ahead over
    /// proven-free stretches instead (`scan_skip_ahead`).
    pub fn scan(&self, map: &MergedMap, pos: Vec2, hits: &mut Vec<Cell>) {
        let g = map.geom();
        let key = TableKey {
            n_rays: self.dirs.len(),
            width: g.width,
            height: g.height,
            range_d2: self.range_d2(g.resolution),
        };
        let own = self
            .table
            .get_or_init(|| (key, ray_table::table_for(&self.dirs, key)));
        let shared;
        let table = match own {
            (k, Some(t)) if *k == key => t,
            (k, None) if *k == key => return self.scan_skip_ahead(map, pos, hits),
            _ => match ray_table::table_for(&self.dirs, key) {
                Some(t) => {
                    shared = t;
                    &shared
                }
                None => return self.scan_skip_ahead(map, pos, hits),
            },
        };
        hits.clear();
        let o = g.world_to_cell(pos);
        let cells = map.cells();
        let (w, h) = (g.width as i64, g.height as i64);
        let (oi, oj) = (o.i as i64, o.j as i64);
        let base = oj * w + oi;
        // Every cell within d^2 < clear of the observer is free, and a ray's first m tested
        // cells lie within m unit moves of it: each ray skips its first isqrt(clear - 1).
        let clear = observer_clearance(map, o);
        let skip = clear.saturating_sub(1).isqrt() as usize;
        for (k, &(di, dj)) in self.dirs.iter().enumerate() {
            let total = max_inc(oi, di, w).min(max_inc(oj, dj, h)).saturating_sub(2);
            if total == 0 {
                continue;
            }
            let ray = table.ray(k, o.i, o.j);
            // Each axis is monotone along a ray, so the last step's cell bounds every tested
            // cell; a ray that would leave the grid (never on the 2-cell margin of max_inc, but
            // not excluded by proof) is stepped plainly.
            let last = total.min(ray.stop) as usize;
            let (ei, ej) = (oi + ray.rel_i[last] as i64, oj + ray.rel_j[last] as i64);
            if ei < 0 || ej < 0 || ei >= w || ej >= h {
                hits.extend(plain_ray(cells, (w, h), (oi, oj), (di, dj), key.range_d2));
                continue;
            }
            // One tested cell per unit move of either axis (see `ray_table`).
            let end = (ray.rel_i[last].unsigned_abs() + ray.rel_j[last].unsigned_abs()) as usize;
            // Branch-free step: sj, plus (si - sj) on an i move.
            let (sj, dij) = (ray.sign_j * w, ray.sign_i - ray.sign_j * w);
            // The first `skip` cells are within skip unit moves of the observer: free.
            let skip = skip.min(end);
            let a = ones_below(ray.bits, skip) as i64;
            let mut idx = base + a * ray.sign_i + (skip as i64 - a) * ray.sign_j * w;
            'cells: for word in skip / 64..end.div_ceil(64) {
                let pattern = ray.bits[word];
                let from = (64 * word).max(skip);
                let mut b = pattern >> (from - 64 * word);
                for _ in from..(64 * word + 64).min(end) {
                    idx += sj + (b & 1) as i64 * dij;
                    b >>= 1;
                    if cells[idx as usize] != 0 {
                        hits.push(Cell::new(idx as usize % g.width, idx as usize / g.width));
                        break 'cells;
                    }
                }
            }
        }
        sort_cells(hits);
    }

    /// The first wave's `scan`: exact skip-ahead over free stretches, used without a table.
    ///
    /// Where the distance to the nearest occupied cell of
    pub(crate) fn scan_skip_ahead(&self, map: &MergedMap, pos: Vec2, hits: &mut Vec<Cell>) {
        const MAX_DISKS: usize = 64;
        const MAX_RAYS: usize = 256;
        let n_rays = self.dirs.len();
        let centres = map.centres();
        if n_rays > MAX_RAYS || centres.len() > MAX_DISKS || n_rays < 2 {
            return self.scan_plain(map, pos, hits);
        }
        hits.clear();
        let g = map.geom();
        let o = g.world_to_cell(pos);
        let range_d2 = self.range_d2(g.resolution);
        let cells = map.cells();
        let static_d2 = &map.layer().dist.d2;
        let (w, h) = (g.width as i64, g.height as i64);
        let (oi, oj) = (o.i as i64, o.j as i64);

        // Disk geometry: painted cells lie within rho = sqrt(r^2 - 1) of the centre cell.
        let r = map.radius_px() as i64;
        let rho = ((r * r - 1).max(0) as f64).sqrt();
        // A tested cell is within sqrt(2) of the ray's float point, plus accumulated rounding.
        let thr = rho + 1.5 + 1e-3;
        let reach = (range_d2 as f64).sqrt() + 3.0;
        let mut masks = [0u64; MAX_RAYS];
        let step = 2.0 * std::f64::consts::PI / (n_rays - 1) as f64;
        for (b, oc) in centres.iter().enumerate() {
            let bit = 1u64 << b;
            let v = ((oc.i as i64 - oi) as f64, (oc.j as i64 - oj) as f64);
            let dist = v.0.hypot(v.1);
            if dist - thr > reach {
                continue;
            }
            if dist <= thr + 1e-6 {
                masks[..n_rays].iter_mut().for_each(|m| *m |= bit);
                continue;
            }
            let phi = libm::atan2(v.1, v.0);
            let alpha = libm::asin(thr / dist) + 2e-3;
            let klo = ((phi - alpha + std::f64::consts::PI) / step).ceil() as i64;
            let khi = ((phi + alpha + std::f64::consts::PI) / step).floor() as i64;
            for k in klo..=khi {
                let idx = k.rem_euclid(n_rays as i64 - 1) as usize;
                masks[idx] |= bit;
                if idx == 0 {
                    masks[n_rays - 1] |= bit; // -pi and pi are the same direction
                }
            }
        }
        // Half an ulp of the largest coordinate bounds the rounding per addition.
        let half_ulp = {
            let m = (w.max(h) as f32).max(1.0);
            (f32::from_bits(m.to_bits() + 1) - m) as f64
        };
        let disk_r2 = r * r;

        for (k, &(di, dj)) in self.dirs.iter().enumerate() {
            let total = max_inc(oi, di, w).min(max_inc(oj, dj, h)).saturating_sub(2);
            let mask = masks[k];
            let (adi, adj) = (di.abs() as f64, dj.abs() as f64);
            let inv_norm = 1.0 / (adi * adi + adj * adj).sqrt();
            let (mut fi, mut fj) = (oi as f32, oj as f32);
            let (mut ci, mut cj) = (oi, oj);
            let mut n: u64 = 0;
            'ray: while n < total {
                // Clearance (d^2 lower bound) of the current cell to every occupied cell of M
                // this ray can reach.
                let mut clear = static_d2[(cj * w + ci) as usize] as u64;
                let mut bits = mask;
                while bits != 0 && clear > 16 {
                    let oc = centres[bits.trailing_zeros() as usize];
                    bits &= bits - 1;
                    let e2 = (ci - oc.i as i64).pow(2) + (cj - oc.j as i64).pow(2);
                    let lb = if e2 < disk_r2 {
                        0
                    } else {
                        let t = (e2 as f64).sqrt() - rho;
                        if t <= 0.0 {
                            0
                        } else {
                            (t * t - 1e-6).max(0.0) as u64
                        }
                    };
                    clear = clear.min(lb);
                }
                // Every cell tested in the next m steps lies within this box of the current cell.
                let bound = |m: u64| {
                    let slack = m as f64 * half_ulp + 1e-9;
                    let a = (m as f64 * adi + slack) as u64 + 1;
                    let b = (m as f64 * adj + slack) as u64 + 1;
                    a * a + b * b
                };
                let mut m = 0;
                if clear > 16 {
                    m = ((((clear as f64).sqrt() - 2.0) * inv_norm).max(0.0) as u64).min(total - n);
                    while m > 0 && bound(m) >= clear {
                        m -= 1;
                    }
                }
                if m >= 20 {
                    fi = crate::f32_steps::advance(fi, di, m as u32);
                    fj = crate::f32_steps::advance(fj, dj, m as u32);
                    n += m;
                    ci = fi as i64;
                    cj = fj as i64;
                    // Offsets from the observer only grow along a ray, so once past the range
                    // the plain stepping would have stopped within the skipped (free) steps.
                    if ci < 0
                        || cj < 0
                        || ci >= w
                        || cj >= h
                        || (ci - oi).pow(2) + (cj - oj).pow(2) > range_d2
                    {
                        break 'ray;
                    }
                    continue;
                }
                // Plain steps. Invariant: (ci, cj) is known not to be a hit (the observer, a
                // tested cell, or a cell inside a proven-free skip), so a sub-step that stays in
                // the same cell needs no test.
                for _ in 0..16u32.min((total - n) as u32) {
                    n += 1;
                    fi += di;
                    let ni = fi as i64;
                    if ni != ci {
                        ci = ni;
                        if ci as u64 >= w as u64 {
                            break 'ray;
                        }
                        if cells[(cj * w + ci) as usize] != 0 && (ci != oi || cj != oj) {
                            hits.push(Cell::new(ci as usize, cj as usize));
                            break 'ray;
                        }
                    }
                    fj += dj;
                    let nj = fj as i64;
                    if nj != cj {
                        cj = nj;
                        if cj as u64 >= h as u64 {
                            break 'ray;
                        }
                        if cells[(cj * w + ci) as usize] != 0 && (ci != oi || cj != oj) {
                            hits.push(Cell::new(ci as usize, cj as usize));
                            break 'ray;
                        }
                    }
                    if (ci - oi).pow(2) + (cj - oj).pow(2) > range_d2 {
                        break 'ray;
                    }
                }
            }
        }
        hits.sort_unstable();
        hits.dedup();
    }

    /// The plain stepping of docs/original-behaviour.md §5.2, one test per sub-step: the reference
    /// for `scan`.
    pub fn scan_plain(&self, map: &MergedMap, pos: Vec2, hits: &mut Vec<Cell>) {
        hits.clear();
        let g = map.geom();
        let o = g.world_to_cell(pos);
        let range_d2 = self.range_d2(g.resolution);
        let cells = map.cells();
        let (w, h) = (g.width as i64, g.height as i64);
        let (oi, oj) = (o.i as i64, o.j as i64);
        for &(di, dj) in &self.dirs {
            hits.extend(plain_ray(cells, (w, h), (oi, oj), (di, dj), range_d2));
        }
        hits.sort_unstable();
        hits.dedup();
    }
}

/// One ray of the plain stepping (docs/original-behaviour.md §5.2): its first hit, if any.
fn plain_ray(
    cells: &[u8],
    (w, h): (i64, i64),
    (oi, oj): (i64, i64),
    (di, dj): (f32, f32),
    range_d2: i64,
) -> Option<Cell> {
    let steps = max_inc(oi, di, w).min(max_inc(oj, dj, h));
    let (mut fi, mut fj) = (oi as f32, oj as f32);
    // Steps n = 1 ..= max_inc - 2: rays end one or two cells before the border.
    for _ in 0..steps.saturating_sub(2) {
        fi += di;
        let (ci, cj) = (fi as i64, fj as i64);
        if ci < 0 || cj < 0 || ci >= w || cj >= h {
            break;
        }
        let d2 = (ci - oi).pow(2) + (cj - oj).pow(2);
        if d2 != 0 && cells[(cj * w + ci) as usize] != 0 {
            return Some(Cell::new(ci as usize, cj as usize));
        }
        fj += dj;
        let cj = fj as i64;
        if cj < 0 || cj >= h {
            break;
        }
        let d2 = (ci - oi).pow(2) + (cj - oj).pow(2);
        if d2 != 0 && cells[(cj * w + ci) as usize] != 0 {
            return Some(Cell::new(ci as usize, cj as usize));
        }
        if d2 > range_d2 {
            break;
        }
    }
    None
}

/// Sorts cells i-major then j-minor and drops repeats, as `sort_unstable` + `dedup` on `Cell`
/// do. A scan's few hundred cells are sorted as packed `u32` keys on the stack: integer keys
/// sort several times faster than the two-field comparison.
fn sort_cells(hits: &mut Vec<Cell>) {
    const MAX: usize = 512;
    let n = hits.len();
    if n > MAX || hits.iter().any(|c| c.i > 0xFFFF || c.j > 0xFFFF) {
        hits.sort_unstable();
        hits.dedup();
        return;
    }
    let mut keys = [0u32; MAX];
    for (k, c) in keys.iter_mut().zip(hits.iter()) {
        *k = ((c.i << 16) | c.j) as u32;
    }
    let keys = &mut keys[..n];
    keys.sort_unstable();
    hits.clear();
    let mut prev = None;
    for &k in keys.iter() {
        if prev != Some(k) {
            hits.push(Cell::new((k >> 16) as usize, (k & 0xFFFF) as usize));
            prev = Some(k);
        }
    }
}

/// Number of set bits among the first `n` bits of `bits` (LSB first).
#[inline]
fn ones_below(bits: &[u64], n: usize) -> u32 {
    let full: u32 = bits[..n / 64].iter().map(|w| w.count_ones()).sum();
    match n % 64 {
        0 => full,
        rest => full + (bits[n / 64] & ((1u64 << rest) - 1)).count_ones(),
    }
}

/// A lower bound of d^2 (cells) from cell `o` to the nearest occupied cell of `map`: the
/// static field's exact d^2 and, per disk, (e - rho)^2 rounded down, with e the distance to the
/// disk's centre cell and rho = sqrt(r^2 - 1) the farthest a painted cell lies from it.
fn observer_clearance(map: &MergedMap, o: Cell) -> u64 {
    let mut clear = map.layer().dist.d2[map.geom().idx(o)] as u64;
    let r = map.radius_px() as i64;
    let rho = ((r * r - 1).max(0) as f64).sqrt();
    for oc in map.centres() {
        let e2 = (o.i as i64 - oc.i as i64).pow(2) + (o.j as i64 - oc.j as i64).pow(2);
        let t = (e2 as f64).sqrt() - rho;
        let lb = if e2 < r * r || t <= 0.0 {
            0
        } else {
            (t * t - 1e-6).max(0.0) as u64
        };
        clear = clear.min(lb);
    }
    clear
}

/// NumPy's linspace with the endpoint: k * step + start, the last value exactly `stop`.
fn linspace(start: f64, stop: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![start];
    }
    let step = (stop - start) / (n - 1) as f64;
    let mut v: Vec<f64> = (0..n).map(|k| k as f64 * step + start).collect();
    if let Some(last) = v.last_mut() {
        *last = stop;
    }
    v
}

/// Unit steps until the border along one axis: floor((n-1-o)/d) for d > 0, floor(o/-d) for
/// d < 0 (float32), unbounded for d == 0.
fn max_inc(o: i64, d: f32, n: i64) -> u64 {
    let f = if d > 0.0 {
        (n - 1 - o) as f32 / d
    } else if d < 0.0 {
        o as f32 / -d
    } else {
        return u64::MAX;
    };
    f.max(0.0) as u64 // truncation is floor here: f >= 0
}

/// Scan points relative to the robot, in world axes (docs/original-behaviour.md §5.3), sorted by
/// relative bearing.
///
/// For each hit cell (i, j), in the given order: dx = (i - fi) * res, dy = (j - fj) * res with
/// (fi, fj) the robot's float cell coordinates clipped to [0, n - 1] (the cell corner, not its
/// centre: a -0.05 m bias kept from the original); beta = atan2(dy, dx) - yaw. With
/// `blind_sector` (QUIRK, default on) points with the unwrapped beta outside [-pi, pi] are
/// dropped; without it beta is wrapped and every point kept. Stable sort by beta.
pub fn scan_points(
    geom: crate::grid::GridGeometry,
    hits: &[Cell],
    pose: Pose,
    blind_sector: bool,
    out: &mut Vec<Vec2>,
) {
    use std::f64::consts::PI;
    out.clear();
    let res = geom.res();
    let fi = ((pose.x - geom.origin.x) / res).clamp(0.0, (geom.width - 1) as f64);
    let fj = ((pose.y - geom.origin.y) / res).clamp(0.0, (geom.height - 1) as f64);
    let rel = |c: &Cell| Vec2::new((c.i as f64 - fi) * res, (c.j as f64 - fj) * res);
    // Sort (beta, index) pairs in `out` itself, then replace them by the points: no allocation
    // (the stable sort's scratch stays on the stack for scan-sized inputs).
    for (k, c) in hits.iter().enumerate() {
        let d = rel(c);
        let mut beta = libm::atan2(d.y, d.x) - pose.yaw;
        if blind_sector {
            if !(-PI..=PI).contains(&beta) {
                continue;
            }
        } else {
            beta = wrap_angle(beta);
        }
        out.push(Vec2::new(beta, k as f64));
    }
    out.sort_by(|a, b| a.x.total_cmp(&b.x));
    for p in out.iter_mut() {
        *p = rel(&hits[p.y as usize]);
    }
}

/// Number of scan points in the observation.
pub const SCAN_POINTS: usize = 20;

/// The observation's 20 scan points (docs/original-behaviour.md §5.4), robot frame, as x0, y0, x1,
/// y1, ... in float32.
///
/// N = 0: all zeros ("nothing seen"). N < 20: (20 - N) copies of point 0 in front of the
/// points. N >= 20: stride floor(N / 20) from index 0 (QUIRK: only the first 20 * stride points
/// are covered). Each point is rotated by -yaw into the robot frame.
pub fn downsample_scan(points: &[Vec2], yaw: f64) -> [f32; 2 * SCAN_POINTS] {
    let mut out = [0f32; 2 * SCAN_POINTS];
    let n = points.len();
    if n == 0 {
        return out;
    }
    for k in 0..SCAN_POINTS {
        let src = if n < SCAN_POINTS {
            k.saturating_sub(SCAN_POINTS - n)
        } else {
            k * (n / SCAN_POINTS)
        };
        let p = to_robot_frame(points[src], yaw);
        out[2 * k] = p.x as f32;
        out[2 * k + 1] = p.y as f32;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::costmap::StaticLayer;
    use crate::pillars::pillar_map;
    use std::sync::Arc;

    fn sixteen() -> MergedMap {
        MergedMap::new(Arc::new(StaticLayer::new(pillar_map(16).unwrap())))
    }

    #[test]
    fn rays_and_stretch() {
        let l = Lidar::default();
        assert_eq!(l.angles().len(), 200);
        assert_eq!(l.angles()[0], -std::f32::consts::PI);
        assert_eq!(l.angles()[199], std::f32::consts::PI);
        let almost = l
            .directions()
            .iter()
            .filter(|(a, b)| a.abs().max(b.abs()) == 0.99999994)
            .count();
        let one = l
            .directions()
            .iter()
            .filter(|(a, b)| a.abs().max(b.abs()) == 1.0)
            .count();
        assert_eq!((almost, one), (38, 162));
    }

    #[test]
    fn reference_hit_counts_on_sixteen_pillars() {
        let m = sixteen();
        let l = Lidar::default();
        let mut hits = Vec::new();
        for (p, n) in [((1.0, 24.0), 39), ((12.4, 12.4), 144), ((6.2, 6.2), 111)] {
            l.scan(&m, Vec2::new(p.0, p.1), &mut hits);
            assert_eq!(hits.len(), n, "{p:?}");
            assert!(hits.windows(2).all(|w| w[0] < w[1]));
            assert!(hits.iter().all(|&c| m.is_occupied(c)));
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn skip_ahead_equals_plain_stepping(seed in proptest::prelude::any::<u64>(), n in 0usize..12, map in 0usize..3) {
            let counts = [9, 16, 32];
            let mut m = MergedMap::new(Arc::new(StaticLayer::new(pillar_map(counts[map]).unwrap())));
            let mut r = crate::rng::rng_from_u64(seed);
            let mut u = |lo: f64, hi: f64| crate::rng::uniform(&mut r, lo, hi);
            let obs: Vec<Vec2> = (0..n).map(|_| Vec2::new(u(-1.0, 26.0), u(-1.0, 26.0))).collect();
            m.set_obstacles(&obs);
            let l = Lidar::default();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for _ in 0..8 {
                // Include the border strips, where the stretched rays shift
                // (docs/original-behaviour.md §5.2 step 1).
                let p = if u(0.0, 1.0) < 0.3 { Vec2::new(u(-0.5, 0.3), u(-0.5, 25.5)) } else { Vec2::new(u(-0.5, 25.5), u(-0.5, 25.5)) };
                l.scan(&m, p, &mut a);
                l.scan_plain(&m, p, &mut b);
                proptest::prop_assert_eq!(&a, &b, "at {:?}", p);
                l.scan_skip_ahead(&m, p, &mut a);
                proptest::prop_assert_eq!(&a, &b, "skip-ahead at {:?}", p);
            }
        }
    }

    fn sixteen_with_disks(seed: u64, n: usize) -> MergedMap {
        let mut m = sixteen();
        let mut r = crate::rng::rng_from_u64(seed);
        let obs: Vec<Vec2> = (0..n)
            .map(|_| {
                let mut u = |lo: f64, hi: f64| crate::rng::uniform(&mut r, lo, hi);
                Vec2::new(u(-1.0, 26.0), u(-1.0, 26.0))
            })
            .collect();
        m.set_obstacles(&obs);
        m
    }

    #[test]
    fn table_scan_equals_plain_on_every_border_cell_and_sampled_interior() {
        // The border strips are where max_inc cuts rays and where the 0.99999994 components
        // shift cells (origin 0); the full-grid check is the `lidar_all_cells` example.
        let m = sixteen_with_disks(11, 10);
        let g = m.geom();
        let l = Lidar::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let strip = |x: usize| !(4..246).contains(&x);
        let mut n = 0;
        for k in 0..g.len() {
            let c = g.cell_of_idx(k);
            if !(strip(c.i) || strip(c.j) || k % 97 == 0) {
                continue;
            }
            let p = g.cell_center(c);
            l.scan(&m, p, &mut a);
            l.scan_plain(&m, p, &mut b);
            assert_eq!(a, b, "at {c:?}");
            n += 1;
        }
        assert!(n > 4000, "{n}");
    }

    #[test]
    fn relative_ray_sequences_depend_on_the_origin() {
        // A table keyed by direction alone would be wrong: the float32 stepping from origin o
        // does not visit o + (cells from origin 0). At least the 38 stretched 0.99999994 rays
        // differ between origins 0 and 1, and the fine float32 grid near 0 adds more classes.
        let l = Lidar::default();
        let key = TableKey {
            n_rays: 200,
            width: 250,
            height: 250,
            range_d2: l.range_d2(0.1),
        };
        let t = ray_table::RayTable::build(&l.dirs, key).unwrap();
        let (ci, cj) = t.class_counts();
        assert!(ci > 200 + 19 && cj > 200 + 19, "{ci} {cj}");
        let k = l.dirs.iter().position(|d| d.0 == 0.99999994).unwrap();
        let seq = |o: usize| t.ray(k, o, 125).rel_i.to_vec();
        // From 0 the first step stays in cell 0; from 1, 1 + 0.99999994 rounds to 2.
        assert_eq!((seq(0)[1], seq(1)[1]), (0, 1));
        assert_ne!(seq(0), seq(1));
    }

    #[test]
    fn observer_skip_stops_right_before_the_nearest_obstacle() {
        // One occupied cell d cells from the observer along each axis and diagonal: the
        // clearance is exactly d^2 (d^2 = 2 d^2 on diagonals), and a skip of one cell too
        // many would jump over the hit.
        let l = Lidar::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let o = (120i64, 130i64);
        for d in 1..14i64 {
            for (si, sj) in [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, -1), (1, -1)] {
                let mut g = crate::OccupancyGrid::new_free(crate::GridGeometry::floor_25m());
                let c = Cell::new((o.0 + si * d) as usize, (o.1 + sj * d) as usize);
                g.set(c, crate::occ::OCCUPIED);
                let m = MergedMap::new(Arc::new(StaticLayer::new(g)));
                let p = m.geom().cell_center(Cell::new(o.0 as usize, o.1 as usize));
                l.scan(&m, p, &mut a);
                l.scan_plain(&m, p, &mut b);
                assert_eq!(a, b, "d {d} ({si}, {sj})");
                assert_eq!(a, vec![c], "d {d} ({si}, {sj})");
            }
        }
        // The same with a disk: its nearest painted cell is 13 cells from the centre.
        for d in 14..30 {
            let mut m = MergedMap::new(Arc::new(StaticLayer::new(crate::OccupancyGrid::new_free(
                crate::GridGeometry::floor_25m(),
            ))));
            let g = m.geom();
            m.set_obstacles(&[g.cell_center(Cell::new(120 + d, 130))]);
            let p = g.cell_center(Cell::new(120, 130));
            l.scan(&m, p, &mut a);
            l.scan_plain(&m, p, &mut b);
            assert_eq!(a, b, "disk at {d}");
            assert!(a.contains(&Cell::new(120 + d - 13, 130)), "disk at {d}");
        }
    }

    #[test]
    fn one_lidar_on_two_grid_sizes() {
        let l = Lidar::default();
        let odd = crate::GridGeometry {
            width: 180,
            height: 300,
            ..crate::GridGeometry::floor_25m()
        };
        let mut g = crate::OccupancyGrid::new_free(odd);
        for k in (0..g.cells.len()).step_by(53) {
            g.cells[k] = crate::occ::OCCUPIED;
        }
        let maps = [
            sixteen_with_disks(3, 4),
            MergedMap::new(Arc::new(StaticLayer::new(g))),
        ];
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for round in 0..2 {
            for m in &maps {
                for p in [
                    Vec2::new(0.0, 0.0),
                    Vec2::new(5.3, 17.9),
                    Vec2::new(17.95, 29.95),
                ] {
                    l.scan(m, p, &mut a);
                    l.scan_plain(m, p, &mut b);
                    assert_eq!(a, b, "round {round} {:?} {p:?}", m.geom());
                    assert!(!a.is_empty());
                }
            }
        }
    }

    #[test]
    fn skip_ahead_on_an_empty_floor_and_inside_obstacles() {
        let mut m = MergedMap::new(Arc::new(StaticLayer::new(crate::OccupancyGrid::new_free(
            crate::GridGeometry::floor_25m(),
        ))));
        let l = Lidar::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for p in [
            Vec2::new(12.0, 12.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(24.99, 0.05),
        ] {
            l.scan(&m, p, &mut a);
            assert!(a.is_empty());
        }
        m.set_obstacles(&[
            Vec2::new(12.0, 12.0),
            Vec2::new(30.0, 12.0),
            Vec2::new(3.0, 3.0),
        ]);
        for p in [
            Vec2::new(12.0, 12.0),
            Vec2::new(20.0, 12.0),
            Vec2::new(24.9, 12.0),
            Vec2::new(3.5, 2.0),
        ] {
            l.scan(&m, p, &mut a);
            l.scan_plain(&m, p, &mut b);
            assert_eq!(a, b, "{p:?}");
            assert!(!a.is_empty());
            l.scan_skip_ahead(&m, p, &mut a);
            assert_eq!(a, b, "skip-ahead {p:?}");
        }
    }

    #[test]
    fn blind_sector_reference() {
        let m = sixteen();
        let mut hits = Vec::new();
        let pos = Vec2::new(12.4, 12.4);
        Lidar::default().scan(&m, pos, &mut hits);
        let mut pts = Vec::new();
        let pose = Pose::new(pos.x, pos.y, 2.25);
        scan_points(m.geom(), &hits, pose, true, &mut pts);
        assert_eq!(pts.len(), 92);
        scan_points(m.geom(), &hits, pose, false, &mut pts);
        assert_eq!(pts.len(), 144);
        // Sorted by relative bearing.
        let b: Vec<f64> = pts
            .iter()
            .map(|d| wrap_angle(libm::atan2(d.y, d.x) - 2.25))
            .collect();
        assert!(b.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn downsampling_rules() {
        assert_eq!(downsample_scan(&[], 0.3), [0.0; 40]);
        let pts: Vec<Vec2> = (0..5).map(|k| Vec2::new(k as f64 + 1.0, 0.0)).collect();
        let d = downsample_scan(&pts, 0.0);
        assert!((0..16).all(|k| d[2 * k] == 1.0));
        assert_eq!(&d[32..40], &[2.0, 0.0, 3.0, 0.0, 4.0, 0.0, 5.0, 0.0]);
        let pts: Vec<Vec2> = (0..59).map(|k| Vec2::new(k as f64, 0.0)).collect();
        let d = downsample_scan(&pts, 0.0);
        assert_eq!(d[2], 2.0);
        assert_eq!(d[38], 38.0); // stride 2, the last 19 points are never used
        let d = downsample_scan(&[Vec2::new(1.0, 0.0)], std::f64::consts::FRAC_PI_2);
        assert!((d[0] - 0.0).abs() < 1e-7 && (d[1] + 1.0).abs() < 1e-7);
    }
}
