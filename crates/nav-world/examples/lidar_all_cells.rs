//! Acceptance check of the table-driven lidar: `Lidar::scan == Lidar::scan_plain` from EVERY
//! observer cell of several maps (pillar floors with obstacle disks, sparse random clutter, a
//! non-square grid). Too slow for the dev-profile test suite (about 10 s in release), so it is
//! an example: `cargo run --release -p nav-world --example lidar_all_cells`. Exits 1 on any
//! difference.

use std::process::ExitCode;
use std::sync::Arc;

use nav_world::rng::{below, rng_from_u64, uniform};
use nav_world::{
    Cell, GridGeometry, Lidar, MergedMap, OccupancyGrid, StaticLayer, Vec2, occ, pillar_map,
};

fn with_obstacles(grid: OccupancyGrid, seed: u64, n: usize) -> MergedMap {
    let g = grid.geom;
    let mut m = MergedMap::new(Arc::new(StaticLayer::new(grid)));
    let mut r = rng_from_u64(seed);
    let ext = g.extent_m();
    let obs: Vec<Vec2> = (0..n)
        .map(|_| {
            Vec2::new(
                uniform(&mut r, -1.0, ext.x + 1.0),
                uniform(&mut r, -1.0, ext.y + 1.0),
            )
        })
        .collect();
    m.set_obstacles(&obs);
    m
}

fn clutter(geom: GridGeometry, seed: u64, per_mille: u64) -> OccupancyGrid {
    let mut g = OccupancyGrid::new_free(geom);
    let mut r = rng_from_u64(seed);
    for c in g.cells.iter_mut() {
        if below(&mut r, 1000) < per_mille {
            *c = occ::OCCUPIED;
        }
    }
    g
}

fn main() -> ExitCode {
    let floor = GridGeometry::floor_25m();
    let odd = GridGeometry {
        width: 180,
        height: 300,
        ..floor
    };
    let maps: Vec<(String, MergedMap)> = vec![
        (
            "16 pillars + 10 disks".into(),
            with_obstacles(pillar_map(16).unwrap(), 1, 10),
        ),
        (
            "9 pillars + 6 disks".into(),
            with_obstacles(pillar_map(9).unwrap(), 2, 6),
        ),
        (
            "32 pillars + 10 disks".into(),
            with_obstacles(pillar_map(32).unwrap(), 3, 10),
        ),
        (
            "1% clutter".into(),
            with_obstacles(clutter(floor, 4, 10), 4, 0),
        ),
        (
            "0.3% clutter, 180 x 300".into(),
            with_obstacles(clutter(odd, 5, 3), 5, 4),
        ),
    ];
    let lidar = Lidar::default();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut bad = 0usize;
    for (name, m) in &maps {
        let g = m.geom();
        let mut total_hits = 0usize;
        for k in 0..g.len() {
            let p = g.cell_center(Cell::new(k % g.width, k / g.width));
            lidar.scan(m, p, &mut a);
            lidar.scan_plain(m, p, &mut b);
            total_hits += b.len();
            if a != b {
                bad += 1;
                if bad <= 5 {
                    eprintln!("{name}: difference at cell {k} ({p:?}): {a:?} vs {b:?}");
                }
            }
        }
        println!(
            "{name}: {} observer cells, {total_hits} hits in all",
            g.len()
        );
    }
    if bad > 0 {
        eprintln!("lidar_all_cells: {bad} observer cells differ");
        return ExitCode::from(1);
    }
    println!("lidar_all_cells: scan == scan_plain from every observer cell");
    ExitCode::SUCCESS
}
