//! The replanning branch of a tree, converted to [`NodeSpec`].

use std::collections::BTreeSet;

use super::xml::{PLANNER, XNode};
use crate::nav2::{Nav2Kind, NodeSpec};

type Fail = (Option<u32>, String);
type X<'a, 'i> = XNode<'a, 'i>;

/// Decorators (BT.CPP's and Nav2's): exactly one child wherever they are, as BT.CPP requires
/// when it loads a tree; a childless one outside the branch is a mistake, not a node to ignore.
const DECORATORS: [&str; 15] = [
    "RateController",
    "DistanceController",
    "SpeedController",
    "Inverter",
    "GoalUpdatedController",
    "SingleTrigger",
    "PathLongerOnApproach",
    "ForceSuccess",
    "ForceFailure",
    "Repeat",
    "RetryUntilSuccessful",
    "KeepRunningUntilFailure",
    "Timeout",
    "Delay",
    "RunOnce",
];

/// The ignored node names, each once, in document order (the set keeps the check linear in
/// the number of nodes even when every name differs).
#[derive(Default)]
struct Ignored {
    names: Vec<String>,
    seen: BTreeSet<String>,
}

/// Leaves that plan.
const PLANNERS: [&str; 2] = [PLANNER, "ComputePathThroughPoses"];
/// Actions that succeed at once inside the branch.
const NO_OPS: [&str; 2] = ["PlannerSelector", "ControllerSelector"];
/// Every node the branch may contain.
const SUPPORTED: [&str; 19] = [
    "RateController",
    "DistanceController",
    "SpeedController",
    "PathExpiringTimer",
    "IsPathValid",
    "GoalUpdated",
    "GlobalUpdatedGoal",
    "IsGoalNearby",
    "Inverter",
    "Fallback",
    "ReactiveFallback",
    "Sequence",
    "ReactiveSequence",
    "PipelineSequence",
    "RecoveryNode",
    "PlannerSelector",
    "ControllerSelector",
    "ComputePathToPose",
    "ComputePathThroughPoses",
];

fn plans(n: &X<'_, '_>) -> bool {
    PLANNERS.contains(&n.name) || n.children.iter().any(plans)
}

/// Child indices from `root` to the first planning leaf (document order).
fn path_to_planner(n: &X<'_, '_>, out: &mut Vec<usize>) -> bool {
    if PLANNERS.contains(&n.name) {
        return true;
    }
    for (i, c) in n.children.iter().enumerate() {
        out.push(i);
        if path_to_planner(c, out) {
            return true;
        }
        out.pop();
    }
    false
}

fn note(ignored: &mut Ignored, name: &str) {
    if ignored.seen.insert(name.to_owned()) {
        ignored.names.push(name.to_owned());
    }
}

fn note_all(ignored: &mut Ignored, n: &X<'_, '_>) {
    note(ignored, n.name);
    n.children.iter().for_each(|c| note_all(ignored, c));
}

/// Every decorator of the tree has one child (the tree's depth is bounded by the parser).
fn check_decorators(n: &X<'_, '_>) -> Result<(), Fail> {
    if DECORATORS.contains(&n.name) {
        arity(n, "exactly one child", n.children.len() == 1)?;
    }
    n.children.iter().try_for_each(check_decorators)
}

pub(crate) fn replanning_branch(main: &X<'_, '_>) -> Result<(NodeSpec, Vec<String>), Fail> {
    check_decorators(main)?;
    let mut path = Vec::new();
    if !path_to_planner(main, &mut path) {
        return Err((
            Some(main.line),
            "no ComputePathToPose in the main tree: nothing in it plans, so nothing decides when to replan".to_owned(),
        ));
    }
    // The branch starts below the deepest PipelineSequence on the way to the planner.
    let mut chain = vec![main];
    for &i in &path {
        let last = chain[chain.len() - 1];
        chain.push(&last.children[i]);
    }
    let start = chain[..chain.len() - 1]
        .iter()
        .rposition(|n| n.name == "PipelineSequence")
        .map_or(0, |k| k + 1);
    let branch = chain[start];
    let mut ignored = Ignored::default();
    outside(main, branch, &mut ignored);
    let spec = convert(branch, &mut ignored)?;
    Ok((spec, ignored.names))
}

/// Notes every node of `n` except those of `branch`.
fn outside(n: &X<'_, '_>, branch: &X<'_, '_>, ignored: &mut Ignored) {
    if std::ptr::eq(n, branch) {
        return;
    }
    note(ignored, n.name);
    n.children.iter().for_each(|c| outside(c, branch, ignored));
}

fn number(n: &X<'_, '_>, key: &str, default: f64) -> Result<f64, Fail> {
    let Some(v) = n.attr(key) else {
        return Ok(default);
    };
    let bad = |what: &str| {
        (
            Some(n.line),
            format!("<{}> {key}={v:?}: expected {what}", n.name),
        )
    };
    if v.trim_start().starts_with('{') {
        return Err(bad("a number (blackboard values are not supported here)"));
    }
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad("a number"))
}

fn positive(n: &X<'_, '_>, key: &str, default: f64) -> Result<f64, Fail> {
    let v = number(n, key, default)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err((
            Some(n.line),
            format!(
                "<{}> {key}={v}: expected a rate > 0 (Nav2 refuses it too)",
                n.name
            ),
        ))
    }
}

fn non_negative(n: &X<'_, '_>, key: &str, default: f64) -> Result<f64, Fail> {
    let v = number(n, key, default)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err((
            Some(n.line),
            format!("<{}> {key}={v}: expected a value >= 0", n.name),
        ))
    }
}

fn arity(n: &X<'_, '_>, want: &str, ok: bool) -> Result<(), Fail> {
    if ok {
        Ok(())
    } else {
        Err((
            Some(n.line),
            format!(
                "<{}> needs {want}, has {} children",
                n.name,
                n.children.len()
            ),
        ))
    }
}

fn only_child(n: &X<'_, '_>, ignored: &mut Ignored) -> Result<Box<NodeSpec>, Fail> {
    arity(n, "exactly one child", n.children.len() == 1)?;
    Ok(Box::new(convert(&n.children[0], ignored)?))
}

fn all_children(n: &X<'_, '_>, ignored: &mut Ignored) -> Result<Vec<NodeSpec>, Fail> {
    arity(n, "at least one child", !n.children.is_empty())?;
    n.children.iter().map(|c| convert(c, ignored)).collect()
}

fn leaf(n: &X<'_, '_>, spec: NodeSpec) -> Result<NodeSpec, Fail> {
    arity(n, "no children", n.children.is_empty())?;
    Ok(spec)
}

fn convert(n: &X<'_, '_>, ignored: &mut Ignored) -> Result<NodeSpec, Fail> {
    Ok(match n.name {
        "RateController" => NodeSpec::RateController {
            hz: positive(n, "hz", 10.0)?,
            child: only_child(n, ignored)?,
        },
        "DistanceController" => NodeSpec::DistanceController {
            distance: non_negative(n, "distance", 1.0)?,
            child: only_child(n, ignored)?,
        },
        "SpeedController" => {
            let v = [
                positive(n, "min_rate", 0.1)?,
                positive(n, "max_rate", 1.0)?,
                non_negative(n, "min_speed", 0.0)?,
                non_negative(n, "max_speed", 0.5)?,
            ];
            Nav2Kind::Speed
                .check(&v)
                .map_err(|m| (Some(n.line), format!("<SpeedController> {m}")))?;
            NodeSpec::SpeedController {
                min_rate: v[0],
                max_rate: v[1],
                min_speed: v[2],
                max_speed: v[3],
                child: only_child(n, ignored)?,
            }
        }
        "PathExpiringTimer" => leaf(
            n,
            NodeSpec::PathExpiringTimer {
                seconds: non_negative(n, "seconds", 1.0)?,
            },
        )?,
        "IsPathValid" => leaf(n, NodeSpec::IsPathValid)?,
        "GoalUpdated" => leaf(n, NodeSpec::GoalUpdated)?,
        "GlobalUpdatedGoal" => leaf(n, NodeSpec::GlobalUpdatedGoal)?,
        "IsGoalNearby" => leaf(
            n,
            NodeSpec::IsGoalNearby {
                proximity_threshold: non_negative(n, "proximity_threshold", 1.0)?,
                max_robot_pose_search_dist: number(n, "max_robot_pose_search_dist", -1.0)?,
            },
        )?,
        "Inverter" => NodeSpec::Inverter(only_child(n, ignored)?),
        "Fallback" => NodeSpec::Fallback(all_children(n, ignored)?),
        "ReactiveFallback" => NodeSpec::ReactiveFallback(all_children(n, ignored)?),
        "Sequence" => NodeSpec::Sequence(all_children(n, ignored)?),
        "ReactiveSequence" => NodeSpec::ReactiveSequence(all_children(n, ignored)?),
        "PipelineSequence" => NodeSpec::PipelineSequence(all_children(n, ignored)?),
        "RecoveryNode" => {
            arity(n, "two children", n.children.len() == 2)?;
            let retries = number(n, "number_of_retries", 1.0)?;
            if retries < 0.0 || retries.fract() != 0.0 || retries > f64::from(u32::MAX) {
                return Err((
                    Some(n.line),
                    format!(
                        "<RecoveryNode> number_of_retries={retries}: expected a whole number >= 0"
                    ),
                ));
            }
            let mut children = Vec::new();
            for (i, c) in n.children.iter().enumerate() {
                children.push(if i == 1 && !plans(c) {
                    // the recovery actions (clear costmaps ...)
                    note_all(ignored, c);
                    NodeSpec::NoOp(c.name.to_owned())
                } else {
                    convert(c, ignored)?
                });
            }
            NodeSpec::RecoveryNode {
                number_of_retries: retries as u32,
                children,
            }
        }
        name if NO_OPS.contains(&name) => {
            note(ignored, name);
            NodeSpec::NoOp(name.to_owned())
        }
        name if PLANNERS.contains(&name) => NodeSpec::ComputePathToPose,
        name => {
            return Err((
                Some(n.line),
                format!(
                    "unknown node <{name}> in the replanning branch (supported: {})",
                    SUPPORTED.join(", ")
                ),
            ));
        }
    })
}
