//! The Nav2 behaviour-tree importer on small fixtures (tests/data/bt), and the equivalence of
//! an imported tree with the built-in strategy it spells out.

use std::path::{Path, PathBuf};

use replan_pomdp::EnvConfig;
use replan_strategies::StrategySpec;
use replan_strategies::bt::{BtError, import_file, import_str};
use replan_strategies::nav2::{Nav2Kind, NodeSpec};

use crate::common;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bt")
        .join(name)
}

fn err(name: &str) -> String {
    let e: BtError = import_file(&fixture(name)).unwrap_err();
    e.to_string()
}

fn cptp() -> Box<NodeSpec> {
    Box::new(NodeSpec::ComputePathToPose)
}

#[test]
fn rate_controller_v3_with_ignored_siblings() {
    let t = import_file(&fixture("rate_v3.xml")).unwrap();
    assert_eq!(t.format, 3);
    assert_eq!(
        t.tree,
        NodeSpec::RateController {
            hz: 2.5,
            child: cptp()
        }
    );
    assert_eq!(
        t.ignored,
        [
            "RecoveryNode",
            "PipelineSequence",
            "PlannerSelector",
            "FollowPath",
            "Wait"
        ]
    );
}

#[test]
fn distance_controller_v4_equals_nav2_distance() {
    let t = import_file(&fixture("distance_v4.xml")).unwrap();
    assert_eq!(t.format, 4);
    assert_eq!(
        Some(t.tree),
        StrategySpec::nav2_default(Nav2Kind::Distance).tree()
    );
    assert_eq!(
        t.ignored,
        ["PipelineSequence", "ControllerSelector", "FollowPath"]
    );
}

#[test]
fn speed_controller_ports() {
    let t = import_file(&fixture("speed_v4.xml")).unwrap();
    assert_eq!(
        t.tree,
        NodeSpec::SpeedController {
            min_rate: 0.2,
            max_rate: 2.0,
            min_speed: 0.1,
            max_speed: 1.5,
            child: cptp(),
        }
    );
}

#[test]
fn expiring_or_invalid_equals_nav2_consistent() {
    let t = import_file(&fixture("expiring_invalid.xml")).unwrap();
    assert_eq!(
        Some(t.tree),
        StrategySpec::nav2_default(Nav2Kind::Consistent).tree()
    );
    assert_eq!(
        t.ignored,
        ["PipelineSequence", "FollowPath", "ClearEntireCostmap"]
    );
}

#[test]
fn goal_nearby_goal_updated_reactive_fallback_sequence() {
    let t = import_file(&fixture("goal_nearby.xml")).unwrap();
    let want = NodeSpec::RateController {
        hz: 1.0,
        child: Box::new(NodeSpec::ReactiveFallback(vec![
            NodeSpec::Sequence(vec![
                NodeSpec::IsGoalNearby {
                    proximity_threshold: 4.0,
                    max_robot_pose_search_dist: 1.5,
                },
                NodeSpec::Inverter(Box::new(NodeSpec::GoalUpdated)),
            ]),
            NodeSpec::ComputePathToPose,
        ])),
    };
    assert_eq!(t.tree, want);
}

#[test]
fn generic_forms_and_inlined_subtrees() {
    let t = import_file(&fixture("generic_forms_v3.xml")).unwrap();
    assert_eq!(
        t.tree,
        NodeSpec::RateController {
            hz: 4.0,
            child: cptp()
        }
    );
    assert!(t.ignored.is_empty(), "{:?}", t.ignored);
}

#[test]
fn missing_ports_take_nav2_port_defaults() {
    let xml = r#"<root><BehaviorTree><RateController><ComputePathToPose/></RateController></BehaviorTree></root>"#;
    let t = import_str(xml, Path::new("inline.xml")).unwrap();
    assert_eq!(
        t.tree,
        NodeSpec::RateController {
            hz: 10.0,
            child: cptp()
        }
    );
}

#[test]
fn errors_name_the_file_the_line_and_the_node() {
    let m = err("unknown_node.xml");
    assert!(
        m.contains("unknown_node.xml:6: unknown node <IsBatteryLow>"),
        "{m}"
    );
    let m = err("no_planner.xml");
    assert!(m.contains("no_planner.xml:3: no ComputePathToPose"), "{m}");
    let m = err("malformed.xml");
    assert!(m.contains("malformed.xml:6: malformed XML"), "{m}");
    let m = err("zero_rate.xml");
    assert!(
        m.contains("zero_rate.xml:3: <RateController> hz=0: expected a rate > 0"),
        "{m}"
    );
    let m = import_file(&fixture("absent.xml")).unwrap_err().to_string();
    assert!(m.contains("absent.xml: cannot read"), "{m}");
    for m in [
        err("unknown_node.xml"),
        err("malformed.xml"),
        err("no_planner.xml"),
    ] {
        assert!(!m.contains('\n'), "{m}");
    }
    let bad = |xml: &str| import_str(xml, Path::new("x.xml")).unwrap_err().to_string();
    assert!(bad("<tree/>").contains("expected a <root> element"));
    assert!(
        bad(r#"<root BTCPP_format="5"><BehaviorTree><ComputePathToPose/></BehaviorTree></root>"#)
            .contains("expected 3 or 4")
    );
    assert!(bad(r#"<root main_tree_to_execute="A"><BehaviorTree ID="B"><ComputePathToPose/></BehaviorTree></root>"#).contains("no <BehaviorTree ID=\"A\">"));
    assert!(bad(r#"<root><BehaviorTree><RateController hz="{r}"><ComputePathToPose/></RateController></BehaviorTree></root>"#).contains("blackboard"));
    assert!(
        bad(r#"<root><BehaviorTree><Inverter><Wait/></Inverter></BehaviorTree></root>"#)
            .contains("no ComputePathToPose")
    );
    assert!(bad(r#"<root><BehaviorTree><Inverter><ComputePathToPose/><ComputePathToPose/></Inverter></BehaviorTree></root>"#).contains("exactly one child"));
    assert!(
        bad(r#"<root><BehaviorTree ID="A"><SubTree ID="A"/></BehaviorTree></root>"#)
            .contains("includes itself")
    );
}

/// The imported distance tree and `nav2-distance` give the same episodes.
#[test]
fn imported_tree_runs_the_same_episodes_as_the_builtin_strategy() {
    let spec: StrategySpec = format!("bt:{}", fixture("distance_v4.xml").display())
        .parse()
        .unwrap();
    let mut from_xml = spec.build().unwrap();
    let mut builtin = "nav2-distance:distance=1.0"
        .parse::<StrategySpec>()
        .unwrap()
        .build()
        .unwrap();
    let mut env = common::env(16, EnvConfig::default());
    for seed in 0..3 {
        env.enable_trace(true);
        common::run(&mut env, from_xml.as_mut(), seed);
        let (a, ta) = (env.info().clone(), env.trace().cloned());
        common::run(&mut env, builtin.as_mut(), seed);
        assert_eq!(&a, env.info());
        assert_eq!(ta.as_ref(), env.trace());
        assert!(a.replans > 0, "seed {seed}: the tree never replanned");
    }
}
