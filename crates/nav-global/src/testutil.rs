//! Test fixtures: small ASCII maps.

use nav_world::{BlockedGrid, Cell, GridGeometry, Vec2, blocked};

/// Parses an ASCII map: `.` free, `o` band, `#` occupied; the first line is the top row
/// (largest j). Resolution 0.1 m, origin (0, 0).
pub(crate) fn ascii_map(s: &str) -> BlockedGrid {
    let rows: Vec<&str> = s.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let h = rows.len();
    let w = rows[0].len();
    let g = GridGeometry {
        width: w,
        height: h,
        resolution: 0.1,
        origin: Vec2::ZERO,
    };
    let mut m = BlockedGrid::new_free(g);
    for (r, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), w, "ragged ASCII map");
        for (i, ch) in row.chars().enumerate() {
            let v = match ch {
                '.' => blocked::FREE,
                'o' => blocked::BAND,
                '#' => blocked::OCCUPIED,
                _ => panic!("bad map char {ch:?}"),
            };
            m.cells[g.idx(Cell::new(i, h - 1 - r))] = v;
        }
    }
    m
}

/// A random blocked grid: each cell blocked with probability `p` (in 1/1000).
pub(crate) fn random_map(w: usize, h: usize, per_mille: u64, seed: u64) -> BlockedGrid {
    let g = GridGeometry {
        width: w,
        height: h,
        resolution: 0.1,
        origin: Vec2::ZERO,
    };
    let mut m = BlockedGrid::new_free(g);
    let mut r = nav_world::rng::stream_rng(seed, 777);
    for c in &mut m.cells {
        if nav_world::rng::below(&mut r, 1000) < per_mille {
            *c = blocked::BAND;
        }
    }
    m
}
