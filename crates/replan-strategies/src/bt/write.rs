//! A [`NodeSpec`] as Nav2 behaviour-tree XML (BT.CPP v4), to paste into a tree's replanning
//! branch. [`super::import_str`] reads it back to the same spec.

use std::fmt::Write;

use crate::nav2::NodeSpec;

/// The tree as indented XML elements (no `<root>`), with Nav2's usual blackboard ports.
pub fn to_xml(spec: &NodeSpec) -> String {
    let mut s = String::new();
    node(&mut s, spec, 0);
    s
}

/// The tree wrapped in a complete BT.CPP v4 file whose PipelineSequence also follows the path.
pub fn to_xml_file(spec: &NodeSpec, tree_id: &str) -> String {
    let mut body = String::new();
    node(&mut body, spec, 3);
    format!(
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"{tree_id}\">\n  <BehaviorTree ID=\"{tree_id}\">\n    <PipelineSequence name=\"NavigateWithReplanning\">\n{body}      <FollowPath path=\"{{path}}\" controller_id=\"FollowPath\"/>\n    </PipelineSequence>\n  </BehaviorTree>\n</root>\n"
    )
}

fn refs(v: &[NodeSpec]) -> Vec<&NodeSpec> {
    v.iter().collect()
}

fn node(s: &mut String, n: &NodeSpec, depth: usize) {
    let pad = "  ".repeat(depth);
    let leaf = |s: &mut String, tag: &str, attrs: &str| {
        let _ = writeln!(s, "{pad}<{tag}{attrs}/>");
    };
    let open = |s: &mut String, tag: &str, attrs: &str, kids: &[&NodeSpec]| {
        let _ = writeln!(s, "{pad}<{tag}{attrs}>");
        for k in kids {
            node(s, k, depth + 1);
        }
        let _ = writeln!(s, "{pad}</{tag}>");
    };
    match n {
        NodeSpec::RateController { hz, child } => {
            open(s, "RateController", &format!(" hz=\"{hz}\""), &[&**child]);
        }
        NodeSpec::DistanceController { distance, child } => {
            open(
                s,
                "DistanceController",
                &format!(" distance=\"{distance}\""),
                &[&**child],
            );
        }
        NodeSpec::SpeedController {
            min_rate,
            max_rate,
            min_speed,
            max_speed,
            child,
        } => open(
            s,
            "SpeedController",
            &format!(
                " min_rate=\"{min_rate}\" max_rate=\"{max_rate}\" min_speed=\"{min_speed}\" max_speed=\"{max_speed}\""
            ),
            &[&**child],
        ),
        NodeSpec::PathExpiringTimer { seconds } => leaf(
            s,
            "PathExpiringTimer",
            &format!(" seconds=\"{seconds}\" path=\"{{path}}\""),
        ),
        NodeSpec::IsPathValid => leaf(s, "IsPathValid", " path=\"{path}\""),
        NodeSpec::IsGoalNearby {
            proximity_threshold,
            max_robot_pose_search_dist,
        } => leaf(
            s,
            "IsGoalNearby",
            &format!(
                " path=\"{{path}}\" proximity_threshold=\"{proximity_threshold}\" max_robot_pose_search_dist=\"{max_robot_pose_search_dist}\""
            ),
        ),
        NodeSpec::GoalUpdated => leaf(s, "GoalUpdated", ""),
        NodeSpec::GlobalUpdatedGoal => leaf(s, "GlobalUpdatedGoal", ""),
        NodeSpec::Inverter(c) => open(s, "Inverter", "", &[&**c]),
        NodeSpec::Sequence(v) => open(s, "Sequence", "", &refs(v)),
        NodeSpec::ReactiveSequence(v) => open(s, "ReactiveSequence", "", &refs(v)),
        NodeSpec::Fallback(v) => open(s, "Fallback", "", &refs(v)),
        NodeSpec::ReactiveFallback(v) => open(s, "ReactiveFallback", "", &refs(v)),
        NodeSpec::PipelineSequence(v) => open(s, "PipelineSequence", "", &refs(v)),
        NodeSpec::RecoveryNode {
            number_of_retries,
            children,
        } => open(
            s,
            "RecoveryNode",
            &format!(" number_of_retries=\"{number_of_retries}\""),
            &refs(children),
        ),
        NodeSpec::NoOp(name) if name == "ClearEntireCostmap" => leaf(
            s,
            name,
            " name=\"ClearGlobalCostmap-Context\" service_name=\"global_costmap/clear_entirely_global_costmap\"",
        ),
        NodeSpec::NoOp(name) => leaf(s, name, ""),
        NodeSpec::ComputePathToPose => leaf(
            s,
            "ComputePathToPose",
            " goal=\"{goal}\" path=\"{path}\" planner_id=\"GridBased\"",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bt::import_str;
    use crate::nav2::Nav2Kind;
    use std::path::Path;

    #[test]
    fn every_nav2_strategy_reads_back_to_its_tree() {
        for k in Nav2Kind::ALL {
            let v: Vec<f64> = k.params().iter().map(|p| p.default * 1.5).collect();
            let tree = k.tree(&v);
            let file = to_xml_file(&tree, "Tuned");
            let back = import_str(&file, Path::new("written.xml")).unwrap();
            assert_eq!(back.tree, tree, "{}\n{file}", k.name());
        }
        let xml = to_xml(&Nav2Kind::Rate.tree(&[2.0]));
        assert_eq!(
            xml,
            "<RateController hz=\"2\">\n  <ComputePathToPose goal=\"{goal}\" path=\"{path}\" planner_id=\"GridBased\"/>\n</RateController>\n"
        );
    }
}
