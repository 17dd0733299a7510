//! Cross-checks the built-in pillar maps against the original's PGMs, cell by cell, and loads
//! every other `map.yaml` of the original, printing its statistics.
//!
//! Usage: `cargo run --release -p nav-world --example crosscheck_maps -- SHARED_DIR`, where
//! SHARED_DIR holds `when2replan/maps` (or is the `maps` folder's parent). Exits 1 on any
//! difference, load failure or missing data; 2 on bad usage.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use nav_world::{
    Cell, PILLAR_COUNTS, StaticLayer, load_ros_map, map_stats, original_map_dir, pillar_map,
};

fn yaml_files(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            yaml_files(&p, out)?;
        } else if p.file_name().is_some_and(|n| n == "map.yaml") {
            out.push(p);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let Some(arg) = std::env::args().nth(1) else {
        eprintln!("usage: crosscheck_maps SHARED_DIR");
        return ExitCode::from(2);
    };
    let arg = PathBuf::from(arg);
    let maps = [arg.join("when2replan/maps"), arg.join("maps")]
        .into_iter()
        .find(|p| p.is_dir());
    let Some(maps) = maps else {
        eprintln!(
            "crosscheck_maps: no when2replan/maps or maps folder under {}",
            arg.display()
        );
        return ExitCode::from(1);
    };
    let mut failed = false;
    let mut pillar_yamls = Vec::new();
    for n in PILLAR_COUNTS {
        let yaml = maps
            .join(original_map_dir(n).expect("built-in count"))
            .join("map.yaml");
        pillar_yamls.push(yaml.clone());
        let ours = pillar_map(n).expect("built-in count");
        match load_ros_map(&yaml) {
            Err(e) => {
                eprintln!("FAIL {n:>2} pillars: {e}");
                failed = true;
            }
            Ok(m) if m.grid.geom != ours.geom => {
                eprintln!(
                    "FAIL {n:>2} pillars: geometry {:?} != built-in {:?}",
                    m.grid.geom, ours.geom
                );
                failed = true;
            }
            Ok(m) => {
                let g = ours.geom;
                let diff: Vec<Cell> = (0..g.len())
                    .filter(|&k| m.grid.cells[k] != ours.cells[k])
                    .map(|k| g.cell_of_idx(k))
                    .collect();
                if diff.is_empty() {
                    println!(
                        "ok   {n:>2} pillars: {} cells equal ({})",
                        g.len(),
                        yaml.display()
                    );
                } else {
                    eprintln!(
                        "FAIL {n:>2} pillars: {} cells differ, first {:?}",
                        diff.len(),
                        &diff[..diff.len().min(5)]
                    );
                    failed = true;
                }
            }
        }
    }
    let mut all = Vec::new();
    if let Err(e) = yaml_files(&maps, &mut all) {
        eprintln!("FAIL cannot list {}: {e}", maps.display());
        return ExitCode::from(1);
    }
    for yaml in all.iter().filter(|y| !pillar_yamls.contains(y)) {
        match load_ros_map(yaml) {
            Ok(m) => {
                let s = map_stats(&StaticLayer::new(m.grid));
                println!(
                    "load {}: {} x {} at {} m, origin ({}, {}), occupied {}, free {}, unknown {}, band {}",
                    yaml.strip_prefix(&maps).unwrap_or(yaml).display(),
                    s.width,
                    s.height,
                    s.resolution,
                    s.origin[0],
                    s.origin[1],
                    s.occupied_cells,
                    s.free_cells,
                    s.unknown_cells,
                    s.inflated_cells
                );
            }
            Err(e) => {
                eprintln!("FAIL {e}");
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        println!(
            "crosscheck_maps: {} pillar maps equal, {} other maps loaded",
            PILLAR_COUNTS.len(),
            all.len() - 5
        );
        ExitCode::SUCCESS
    }
}
