//! Clearance rules in cells (docs/original-behaviour.md §0.1), derived from metres for any
//! resolution.
//!
//! The original compares float32 SDF values (sqrt(d^2) * res) against radii. Every test is
//! therefore a test on the integer d^2 to the nearest obstacle cell; these functions find the
//! largest d^2 that passes by evaluating the original's float expression for each integer.

use crate::grid::{BlockedGrid, OccupancyGrid, blocked, occ};

fn sdf_f32(d2: u64, res: f32) -> f32 {
    (d2 as f32).sqrt() * res
}

/// Largest d^2 (cells) with `sdf + res < radius` in float32: the original's `check_collision`.
/// At 0.1 m: 80 for the robot's 1.0 m, 143 for the 1.3 m spawn clearance.
pub fn collision_max_d2(res: f32, radius: f64) -> u64 {
    let r = radius as f32;
    last_passing(|d2| sdf_f32(d2, res) + res < r, radius, res)
}

/// Largest d^2 (cells) with `|sdf| <= radius` compared in float64: the inflation band.
/// At 0.1 m and 1.1 m: 120.
pub fn inflation_max_d2(res: f32, radius: f64) -> u64 {
    last_passing(|d2| sdf_f32(d2, res) as f64 <= radius, radius, res)
}

fn last_passing(pass: impl Fn(u64) -> bool, radius: f64, res: f32) -> u64 {
    let bound = ((radius / res as f64) + 2.0).powi(2) as u64 + 2;
    (0..=bound).rev().find(|&d2| pass(d2)).unwrap_or(0)
}

/// Offsets (di, dj) with di^2 + dj^2 <= max_d2.
pub fn disk_offsets(max_d2: u64) -> Vec<(i32, i32)> {
    let r = (max_d2 as f64).sqrt().floor() as i32;
    let mut v = Vec::new();
    for di in -r..=r {
        for dj in -r..=r {
            if (di * di + dj * dj) as u64 <= max_d2 {
                v.push((di, dj));
            }
        }
    }
    v
}

/// Reference inflation by brute force: every free cell within `max_d2` of an obstacle cell
/// becomes band. Slow (it stamps a disk per obstacle cell); the fast path is `DistanceField`.
pub fn inflate_brute(map: &OccupancyGrid, max_d2: u64) -> BlockedGrid {
    let g = map.geom;
    let mut out = BlockedGrid::new_free(g);
    let offs = disk_offsets(max_d2);
    for k in 0..g.len() {
        if map.cells[k] == occ::FREE {
            continue;
        }
        out.cells[k] = blocked::OCCUPIED;
        let c = g.cell_of_idx(k);
        for &(di, dj) in &offs {
            let (i, j) = (c.i as i64 + di as i64, c.j as i64 + dj as i64);
            if i < 0 || j < 0 || i >= g.width as i64 || j >= g.height as i64 {
                continue;
            }
            let kk = j as usize * g.width + i as usize;
            if out.cells[kk] == blocked::FREE && map.cells[kk] == occ::FREE {
                out.cells[kk] = blocked::BAND;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pillars::pillar_map;

    #[test]
    fn thresholds_at_ten_centimetres() {
        assert_eq!(collision_max_d2(0.1, 1.0), 80);
        assert_eq!(collision_max_d2(0.1, 1.3), 143);
        assert_eq!(inflation_max_d2(0.1, 1.1), 120);
    }

    #[test]
    fn band_counts_on_bare_pillar_maps() {
        for (n, band) in [(9, 14_148), (16, 18_752), (25, 19_300)] {
            let m = pillar_map(n).unwrap();
            assert_eq!(inflate_brute(&m, 120).band_count(), band, "{n} pillars");
        }
    }
}
