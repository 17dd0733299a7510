//! `replan plan`: one global plan on a bare map.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use nav_global::{build_global, path_length, smoothed_length};
use serde::Serialize;

use super::{Common, parse_point};
use crate::failure::bad_input;
use crate::output::{print_json, print_text};

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML [default: 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Start X,Y in metres.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub from: nav_world::Vec2,
    /// Goal X,Y in metres.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub to: nav_world::Vec2,
    /// Seed of the planner's random stream (PRM, RRT*, Dijkstra tie-breaks).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Print one JSON object instead of the summary line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct PlanReport {
    success: bool,
    points: usize,
    raw_length_m: f64,
    smoothed_length_m: f64,
    plan_ms: f64,
}

pub fn run(a: PlanArgs, _common: &Common) -> Result<()> {
    let map = super::load_map(a.map.as_deref())?;
    super::check_inside("--from", a.from, &map)?;
    super::check_inside("--to", a.to, &map)?;
    let spec = super::planners(a.global.as_deref(), None, a.preset.as_deref())?;
    let (kind, fidelity) = (spec.global, spec.preset.fidelity());
    let layer = map.layer();
    let mut planner = build_global(kind, &fidelity.global_options(), a.seed);
    planner.reseed(a.seed);
    let t0 = Instant::now();
    let plan = planner.plan(&layer.inflated, a.from, a.to);
    let plan_ms = t0.elapsed().as_secs_f64() * 1e3;
    let ok = plan.success();
    let r = PlanReport {
        success: ok,
        points: plan.path.len(),
        raw_length_m: if ok { path_length(&plan.path) } else { 0.0 },
        smoothed_length_m: if ok { smoothed_length(&plan.path) } else { 0.0 },
        plan_ms,
    };
    if a.json {
        print_json(&r)?;
    } else if ok {
        print_text(&format!(
            "{} on map {}: {} points, raw {:.2} m, smoothed {:.2} m, {:.3} ms",
            kind, map.label, r.points, r.raw_length_m, r.smoothed_length_m, r.plan_ms
        ))?;
    }
    if ok {
        return Ok(());
    }
    // No path: the user's goal is unreachable (exit 2), or a sampling planner missed it (1).
    if !nav_global::reachable(&layer.inflated, a.from, a.to) {
        return Err(bad_input(format!(
            "--to {},{}: unreachable from --from {},{} on map {} (walled off on the static map, inflated by 1.1 m)",
            a.to.x, a.to.y, a.from.x, a.from.y, map.label
        )));
    }
    Err(anyhow::anyhow!(
        "{kind} on map {}: no path found in {:.3} ms although the goal is reachable (try another --seed)",
        map.label,
        r.plan_ms
    ))
}
