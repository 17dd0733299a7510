//! Plans across a small ASCII floor with each global planner.
//!
//! `cargo run -p nav-global --example plan_on_ascii_map`

use nav_global::{GlobalConfig, GlobalPlannerKind, build_global, path_length};
use nav_world::{BlockedGrid, Cell, GridGeometry, Vec2, blocked};

/// `.` free, `o` band, `#` occupied; the first line is the top row. 0.5 m cells.
const MAP: &str = "
....................
....................
....oooooooooooo....
....o##########o....
....oooooooooooo....
....................
....................
..........o.........
.........o#o........
..........o.........
....................
....................";

fn parse(s: &str) -> BlockedGrid {
    let rows: Vec<&str> = s.lines().filter(|l| !l.is_empty()).collect();
    let (w, h) = (rows[0].len(), rows.len());
    let g = GridGeometry {
        width: w,
        height: h,
        resolution: 0.5,
        origin: Vec2::ZERO,
    };
    let mut m = BlockedGrid::new_free(g);
    for (r, row) in rows.iter().enumerate() {
        for (i, ch) in row.bytes().enumerate() {
            m.cells[g.idx(Cell::new(i, h - 1 - r))] = match ch {
                b'o' => blocked::BAND,
                b'#' => blocked::OCCUPIED,
                _ => blocked::FREE,
            };
        }
    }
    m
}

fn main() {
    let map = parse(MAP);
    let (start, goal) = (Vec2::new(9.2, 0.7), Vec2::new(8.7, 5.7));
    for kind in GlobalPlannerKind::ALL {
        for (label, opts) in [
            ("original", GlobalConfig::original()),
            ("fixed", GlobalConfig::fixed()),
        ] {
            let mut planner = build_global(kind, &opts, 42);
            let plan = planner.plan(&map, start, goal);
            assert!(plan.success(), "{kind} ({label}) found no path");
            let last = *plan.path.last().expect("a successful plan has points");
            assert!(
                last.distance(goal) < 0.75,
                "{kind} ({label}) ends at {last}"
            );
            println!(
                "{kind:>9} {label:>8}: {:4} points, {:5.2} m",
                plan.path.len(),
                path_length(&plan.path)
            );
        }
    }
}
