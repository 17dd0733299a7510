//! The simulated laser scan of the original (spec 5.1-5.4): 200 world-frame rays stepped in
//! float32 over the merged map, first hit per ray; the scan points relative to the robot with the
//! blind-sector QUIRK; and the 20-point down-sampling of the observation.

use crate::grid::Cell;
use crate::math::{Pose, Vec2, to_robot_frame, wrap_angle};
use crate::world::MergedMap;

/// Ray directions and range of the original's simulated lidar.
#[derive(Debug, Clone)]
pub struct Lidar {
    angles: Vec<f32>,
    /// Stretched directions (di, dj): the larger component is (about) +-1 (spec 5.2 step 1).
    dirs: Vec<(f32, f32)>,
    range_m: f32,
}

impl Default for Lidar {
    /// 200 rays at linspace(-pi, pi, 200) (both ends included), range 10 m (spec 5.1).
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
    pub fn scan(&self, map: &MergedMap, pos: Vec2, hits: &mut Vec<Cell>) {
        self.scan_plain(map, pos, hits);
    }

    /// The plain stepping of spec 5.2, one test per sub-step: the reference for `scan`.
    pub fn scan_plain(&self, map: &MergedMap, pos: Vec2, hits: &mut Vec<Cell>) {
        hits.clear();
        let g = map.geom();
        let o = g.world_to_cell(pos);
        let range_d2 = self.range_d2(g.resolution);
        let cells = map.cells();
        let (w, h) = (g.width as i64, g.height as i64);
        let (oi, oj) = (o.i as i64, o.j as i64);
        for &(di, dj) in &self.dirs {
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
                    hits.push(Cell::new(ci as usize, cj as usize));
                    break;
                }
                fj += dj;
                let cj = fj as i64;
                if cj < 0 || cj >= h {
                    break;
                }
                let d2 = (ci - oi).pow(2) + (cj - oj).pow(2);
                if d2 != 0 && cells[(cj * w + ci) as usize] != 0 {
                    hits.push(Cell::new(ci as usize, cj as usize));
                    break;
                }
                if d2 > range_d2 {
                    break;
                }
            }
        }
        hits.sort_unstable();
        hits.dedup();
    }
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
    f.floor().max(0.0) as u64
}

/// Scan points relative to the robot, in world axes (spec 5.3), sorted by relative bearing.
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

/// The observation's 20 scan points (spec 5.4), robot frame, as x0, y0, x1, y1, ... in float32.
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
