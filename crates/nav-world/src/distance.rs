//! Exact squared Euclidean distance transform (Felzenszwalb and Huttenlocher 2012).
//!
//! The original's SDF is sqrt(d^2) * res in float32 with d^2 the integer squared distance in
//! cells between cell centres (docs/original-behaviour.md §1.5), so an exact integer EDT reproduces
//! every value and every
//! clearance test (docs/original-behaviour.md §0.1) becomes an integer comparison on d^2.

use crate::grid::{Cell, GridGeometry, OccupancyGrid};

/// "No source anywhere": the squared distance of every cell of a grid without sources.
pub const NO_SOURCE: u32 = u32::MAX;

/// Squared distance in cells from every cell centre to the nearest source cell centre.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    pub geom: GridGeometry,
    /// d^2 at `geom.idx(cell)`; 0 on sources, `NO_SOURCE` when the grid has no source.
    pub d2: Vec<u32>,
}

impl DistanceField {
    /// Distance field of the obstacle cells (occupied or unknown) of `grid`.
    pub fn from_grid(grid: &OccupancyGrid) -> Self {
        Self::from_sources(grid.geom, |k| grid.cells[k] != crate::grid::occ::FREE)
    }

    /// Distance field of the cells whose storage index satisfies `is_source`.
    pub fn from_sources(geom: GridGeometry, is_source: impl Fn(usize) -> bool) -> Self {
        let (w, h) = (geom.width, geom.height);
        const INF: u64 = u64::MAX;
        // Pass 1, along i (contiguous): 1-D distance to the nearest source in the same row.
        let mut g = vec![INF; geom.len()];
        for j in 0..h {
            let row = &mut g[j * w..(j + 1) * w];
            let mut last: Option<usize> = None;
            for i in 0..w {
                if is_source(j * w + i) {
                    last = Some(i);
                }
                if let Some(l) = last {
                    row[i] = (i - l) as u64;
                }
            }
            let mut next: Option<usize> = None;
            for i in (0..w).rev() {
                if row[i] == 0 {
                    next = Some(i);
                }
                if let Some(n) = next {
                    row[i] = row[i].min((n - i) as u64);
                }
            }
            for x in row.iter_mut() {
                if *x != INF {
                    *x *= *x;
                }
            }
        }
        // Pass 2, along j: lower envelope of parabolas over the squared row distances.
        let mut d2 = vec![NO_SOURCE; geom.len()];
        let mut f = vec![INF; h];
        let mut out = vec![INF; h];
        let mut v = vec![0usize; h];
        let mut z = vec![0f64; h + 1];
        for i in 0..w {
            for j in 0..h {
                f[j] = g[j * w + i];
            }
            lower_envelope(&f, &mut out, &mut v, &mut z);
            for j in 0..h {
                d2[j * w + i] = if out[j] == INF {
                    NO_SOURCE
                } else {
                    out[j].min(NO_SOURCE as u64 - 1) as u32
                };
            }
        }
        Self { geom, d2 }
    }

    /// Squared distance in cells to the nearest source (`NO_SOURCE` when there is none).
    #[inline]
    pub fn d2(&self, c: Cell) -> u32 {
        self.d2[self.geom.idx(c)]
    }

    /// Signed distance in metres as the original's float32 SDF: sqrt(d^2) * res, -0.0 on a
    /// source cell (docs/original-behaviour.md §1.5), +infinity when the grid has no source.
    pub fn sdf_m(&self, c: Cell) -> f32 {
        let d2 = self.d2(c);
        if d2 == NO_SOURCE {
            f32::INFINITY
        } else if d2 == 0 {
            -0.0
        } else {
            (d2 as f32).sqrt() * self.geom.resolution
        }
    }
}

/// 1-D squared distance transform of `f` (u64::MAX = no source at that index) into `out`.
fn lower_envelope(f: &[u64], out: &mut [u64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k: isize = -1;
    for q in 0..n {
        if f[q] == u64::MAX {
            continue;
        }
        let fq = (f[q] + (q * q) as u64) as f64;
        let mut s = f64::NEG_INFINITY;
        while k >= 0 {
            let p = v[k as usize];
            let fp = (f[p] + (p * p) as u64) as f64;
            // Magnitudes stay far below 2^53 and distinct intersections differ by far more than
            // an ulp, so the float intersection orders exactly as the rational one would.
            s = (fq - fp) / (2.0 * (q - p) as f64);
            if s <= z[k as usize] {
                k -= 1;
            } else {
                break;
            }
        }
        if k < 0 {
            s = f64::NEG_INFINITY;
        }
        k += 1;
        v[k as usize] = q;
        z[k as usize] = s;
        z[k as usize + 1] = f64::INFINITY;
    }
    if k < 0 {
        out.fill(u64::MAX);
        return;
    }
    let mut k = 0usize;
    for q in 0..n {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q.abs_diff(p) as u64;
        out[q] = dq * dq + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::occ;
    use proptest::prelude::*;

    fn brute(grid: &OccupancyGrid) -> Vec<u32> {
        let g = grid.geom;
        let src: Vec<Cell> = (0..g.len())
            .filter(|&k| grid.cells[k] != occ::FREE)
            .map(|k| g.cell_of_idx(k))
            .collect();
        (0..g.len())
            .map(|k| {
                let c = g.cell_of_idx(k);
                src.iter()
                    .map(|s| {
                        let (di, dj) = (c.i.abs_diff(s.i) as u32, c.j.abs_diff(s.j) as u32);
                        di * di + dj * dj
                    })
                    .min()
                    .unwrap_or(NO_SOURCE)
            })
            .collect()
    }

    fn geom(w: usize, h: usize) -> GridGeometry {
        GridGeometry {
            width: w,
            height: h,
            resolution: 0.1,
            origin: crate::Vec2::ZERO,
        }
    }

    proptest! {
        #[test]
        fn matches_brute_force(w in 1usize..24, h in 1usize..24, density in 0.0f64..0.3, seed in any::<u64>()) {
            let mut r = crate::rng::rng_from_u64(seed);
            let mut grid = OccupancyGrid::new_free(geom(w, h));
            for k in 0..grid.cells.len() {
                let u = crate::rng::uniform01(&mut r);
                if u < density {
                    grid.cells[k] = if u < density / 4.0 { occ::UNKNOWN } else { occ::OCCUPIED };
                }
            }
            let df = DistanceField::from_grid(&grid);
            prop_assert_eq!(df.d2, brute(&grid));
        }
    }

    #[test]
    fn empty_grid_is_infinite_and_sdf_signs() {
        let mut grid = OccupancyGrid::new_free(geom(5, 4));
        let df = DistanceField::from_grid(&grid);
        assert!(df.d2.iter().all(|&d| d == NO_SOURCE));
        assert_eq!(df.sdf_m(Cell::new(2, 2)), f32::INFINITY);
        grid.set(Cell::new(0, 0), occ::OCCUPIED);
        let df = DistanceField::from_grid(&grid);
        assert_eq!(df.d2(Cell::new(4, 3)), 25);
        assert_eq!(df.sdf_m(Cell::new(4, 3)), 5.0 * 0.1f32);
        assert_eq!(df.sdf_m(Cell::new(1, 1)), 2.0f32.sqrt() * 0.1);
        let s = df.sdf_m(Cell::new(0, 0));
        assert!(s == 0.0 && s.is_sign_negative());
    }
}
