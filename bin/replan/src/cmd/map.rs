//! `replan map stats|export`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use nav_world::{map_stats, save_ros_map};

use super::Common;
use crate::failure::bad_input;
use crate::output::{print_json, print_text};

#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(subcommand)]
    pub command: MapCommand,
}

#[derive(Debug, Subcommand)]
pub enum MapCommand {
    /// Size, resolution, origin and cell counts (occupied, free, unknown, inflated band).
    Stats {
        /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML [default: 16].
        #[arg(long)]
        map: Option<String>,
        /// One JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Write the map as ROS map_server YAML + PGM (free 254, occupied 0, unknown 205).
    Export {
        /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML [default: 16].
        #[arg(long)]
        map: Option<String>,
        /// Output folder (gets map.yaml and map.pgm).
        #[arg(long)]
        out: PathBuf,
        /// Overwrite existing files.
        #[arg(long)]
        force: bool,
    },
}

pub fn run(args: MapArgs, _common: &Common) -> Result<()> {
    match args.command {
        MapCommand::Stats { map, json } => {
            let m = super::load_map(map.as_deref())?;
            let stats = map_stats(&m.layer());
            if json {
                print_json(&stats)
            } else {
                print_text(&format!(
                    "map {}: {} x {} cells at {} m, origin ({}, {})\noccupied {}  free {}  unknown {}  inflated (band) {}",
                    m.label,
                    stats.width,
                    stats.height,
                    stats.resolution,
                    stats.origin[0],
                    stats.origin[1],
                    stats.occupied_cells,
                    stats.free_cells,
                    stats.unknown_cells,
                    stats.inflated_cells
                ))
            }
        }
        MapCommand::Export { map, out, force } => {
            let m = super::load_map(map.as_deref())?;
            let targets = [out.join("map.yaml"), out.join("map.pgm")];
            if let Some(t) = targets.iter().find(|t| t.exists()).filter(|_| !force) {
                return Err(bad_input(format!(
                    "--out {}: {} exists (pass --force to overwrite)",
                    out.display(),
                    t.display()
                )));
            }
            std::fs::create_dir_all(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            save_ros_map(&m.grid, &out, "map")?;
            print_text(&format!(
                "wrote {} and {}",
                targets[0].display(),
                targets[1].display()
            ))
        }
    }
}
