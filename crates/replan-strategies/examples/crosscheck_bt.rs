//! Imports every Nav2 behaviour tree in a folder (scripts/crosscheck.sh passes the shipped
//! ones): prints each replanning branch as XML and the ignored nodes, and checks that the
//! distance tree is the `nav2-distance` strategy. Exit 1 on any failure.
//!
//! Usage: cargo run -p replan-pomdp --example crosscheck_bt -- DIR

use std::path::PathBuf;
use std::process::ExitCode;

use replan_strategies::StrategySpec;
use replan_strategies::bt::{import_file, to_xml};

fn main() -> ExitCode {
    let Some(dir) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: crosscheck_bt DIR");
        return ExitCode::FAILURE;
    };
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "xml"))
            .collect(),
        Err(e) => {
            eprintln!("crosscheck_bt: {}: {e}", dir.display());
            return ExitCode::FAILURE;
        }
    };
    files.sort();
    if files.is_empty() {
        eprintln!("crosscheck_bt: no .xml trees in {}", dir.display());
        return ExitCode::FAILURE;
    }
    let mut failed = false;
    for f in &files {
        match import_file(f) {
            Ok(t) => {
                println!("-- {} (BT.CPP v{})", f.display(), t.format);
                print!("{}", to_xml(&t.tree));
                println!("   ignored: {}", t.ignored.join(", "));
                let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if name == "navigate_w_replanning_distance.xml" {
                    let want = "nav2-distance:distance=1.0"
                        .parse::<StrategySpec>()
                        .ok()
                        .and_then(|s| s.tree());
                    if Some(&t.tree) != want.as_ref() {
                        eprintln!("crosscheck_bt: {name} is not nav2-distance:distance=1.0");
                        failed = true;
                    }
                }
            }
            Err(e) => {
                eprintln!("crosscheck_bt: {e}");
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        println!("crosscheck_bt: {} trees imported", files.len());
        ExitCode::SUCCESS
    }
}
