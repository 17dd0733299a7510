//! `replan drive`: a planner pair on a bare map, never replanning.

use anyhow::Result;
use clap::Args;
use nav_global::build_global;
use nav_local::{LocalContext, build_local};
use nav_world::{Pose, RobotState, Twist};
use serde::Serialize;

use super::{Common, parse_point};
use crate::output::{print_json, print_text};

#[derive(Debug, Args)]
pub struct DriveArgs {
    /// A built-in pillar map (4, 9, 16, 25, 32) or a ROS map YAML [default: 16].
    #[arg(long)]
    pub map: Option<String>,
    /// Global planner: dijkstra, prm or rrt-star [default: dijkstra].
    #[arg(long = "global")]
    pub global: Option<String>,
    /// Local planner: dwa or mpc [default: dwa].
    #[arg(long = "local")]
    pub local: Option<String>,
    /// Start X,Y in metres (inside the map).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub from: nav_world::Vec2,
    /// Goal X,Y in metres (inside the map).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub to: nav_world::Vec2,
    /// Initial yaw in radians (default: facing the goal).
    #[arg(long, allow_hyphen_values = true)]
    pub yaw: Option<f64>,
    /// Seed of the planners' random streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Control-step limit (0.1 s each).
    #[arg(long, default_value_t = 500)]
    pub max_steps: u32,
    /// Fidelity preset: original or fixed [default: original].
    #[arg(long)]
    pub preset: Option<String>,
    /// Print one JSON object instead of the summary line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct DriveReport {
    planned: bool,
    reached_goal: bool,
    collision: bool,
    steps: u32,
    travelled_m: f64,
}

pub fn run(a: DriveArgs, _common: &Common) -> Result<()> {
    let map = super::load_map(a.map.as_deref())?;
    super::check_inside("--from", a.from, &map)?;
    super::check_inside("--to", a.to, &map)?;
    if let Some(y) = a.yaw.filter(|y| !y.is_finite()) {
        return Err(crate::failure::bad_input(format!(
            "--yaw {y}: expected a finite angle in radians"
        )));
    }
    let spec = super::planners(a.global.as_deref(), a.local.as_deref(), a.preset.as_deref())?;
    let (gk, lk, fidelity) = (spec.global, spec.local, spec.preset.fidelity());
    let layer = map.layer();
    let mut global = build_global(gk, &fidelity.global_options(), a.seed);
    global.reseed(a.seed);
    let mut local = build_local(lk, a.seed);
    local.reseed(a.seed);
    let plan = global.plan(&layer.inflated, a.from, a.to);
    let d = a.to - a.from;
    let yaw = a.yaw.unwrap_or_else(|| libm::atan2(d.y, d.x));
    let mut robot = RobotState {
        pose: Pose::new(a.from.x, a.from.y, yaw),
        velocity: Twist::default(),
    };
    let mut r = DriveReport {
        planned: plan.success(),
        reached_goal: false,
        collision: false,
        steps: 0,
        travelled_m: 0.0,
    };
    if r.planned {
        let merged = nav_world::MergedMap::new(layer.clone());
        while r.steps < a.max_steps {
            let ctx = LocalContext {
                map: &layer.inflated,
                pose: robot.pose,
                velocity: robot.velocity,
                goal: a.to,
                path: &plan.path,
            };
            let out = local.step(&ctx);
            if out.goal_reached {
                r.reached_goal = true;
                break;
            }
            let p0 = robot.pose.pos();
            robot.step(out.command, replan_pomdp::CONTROL_DT_S);
            r.steps += 1;
            r.travelled_m += nav_world::math::norm(robot.pose.pos() - p0);
            if merged.collision(robot.pose.pos(), 1.0) {
                r.collision = true;
                break;
            }
        }
    }
    if a.json {
        print_json(&r)
    } else {
        print_text(&format!(
            "{gk} + {lk} on map {}: planned {}, reached goal {}, collision {}, {} steps, {:.2} m",
            map.label, r.planned, r.reached_goal, r.collision, r.steps, r.travelled_m
        ))
    }
}
