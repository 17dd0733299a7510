//! The importer's limits (docs/nav2.md "Limits"): nesting depth, tree size after SubTree
//! expansion, recursive and undefined SubTrees, file size and kind, childless decorators, and
//! a sibling-heavy file that must import (the import is linear).

use std::path::Path;

use replan_strategies::bt::{MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES, import_file, import_str};
use replan_strategies::nav2::NodeSpec;

fn bad(xml: &str) -> String {
    let m = import_str(xml, Path::new("t.xml")).unwrap_err().to_string();
    assert!(!m.contains('\n'), "{m}");
    assert!(m.starts_with("t.xml"), "{m}");
    m
}

/// `n` Inverters around ComputePathToPose: the planner sits at level `n + 1`.
pub fn nested(n: usize) -> String {
    format!(
        "<root><BehaviorTree ID=\"M\">{}<ComputePathToPose/>{}</BehaviorTree></root>",
        "<Inverter>".repeat(n),
        "</Inverter>".repeat(n)
    )
}

/// SubTrees T0..T{levels-1}, each referencing the next twice: 2^levels leaves once inlined.
pub fn fan_out(levels: usize) -> String {
    let mut s = String::from("<root main_tree_to_execute=\"T0\">\n");
    for i in 0..levels {
        s.push_str(&format!(
            "<BehaviorTree ID=\"T{i}\"><Sequence><SubTree ID=\"T{j}\"/><SubTree ID=\"T{j}\"/></Sequence></BehaviorTree>\n",
            j = i + 1
        ));
    }
    s.push_str(&format!(
        "<BehaviorTree ID=\"T{levels}\"><ComputePathToPose/></BehaviorTree>\n</root>\n"
    ));
    s
}

/// A rate-controlled planner beside `n` sibling actions (each with its own name, one a line).
pub fn siblings(n: usize) -> String {
    let mut s = String::from(
        "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"M\">\n<PipelineSequence>\n<RateController hz=\"1\">\n<ComputePathToPose/>\n</RateController>\n<Sequence>\n",
    );
    for i in 0..n {
        s.push_str(&format!("<Action ID=\"Wait{i}\"/>\n"));
    }
    s.push_str("</Sequence>\n</PipelineSequence>\n</BehaviorTree>\n</root>\n");
    s
}

#[test]
fn nesting_depth_is_capped_before_recursion() {
    // 10,000 levels overflowed the stack (abort) before the limit.
    let m = bad(&nested(10_000));
    assert!(
        m.contains(&format!("nested deeper than {MAX_DEPTH} levels")),
        "{m}"
    );
    // The limit itself imports: MAX_DEPTH - 1 Inverters put the planner at level MAX_DEPTH.
    let t = import_str(&nested(MAX_DEPTH - 1), Path::new("t.xml")).unwrap();
    let mut depth = 1;
    let mut n = &t.tree;
    while let NodeSpec::Inverter(c) = n {
        depth += 1;
        n = c;
    }
    assert_eq!((depth, n), (MAX_DEPTH, &NodeSpec::ComputePathToPose));
    assert!(bad(&nested(MAX_DEPTH)).contains("t.xml:1: nodes nested deeper"));
    // Inlined SubTrees count their levels where they are inlined.
    let half = MAX_DEPTH / 2;
    let xml = format!(
        "<root main_tree_to_execute=\"M\"><BehaviorTree ID=\"M\">{}<SubTree ID=\"S\"/>{}</BehaviorTree><BehaviorTree ID=\"S\">{}<ComputePathToPose/>{}</BehaviorTree></root>",
        "<Inverter>".repeat(half),
        "</Inverter>".repeat(half),
        "<Inverter>".repeat(half),
        "</Inverter>".repeat(half)
    );
    assert!(bad(&xml).contains("nested deeper"));
}

#[test]
fn subtrees_that_fan_out_stop_at_the_tree_size_limit() {
    // 40 levels would expand to 2^40 nodes (8 GB before the limit).
    let xml = fan_out(40);
    assert!(xml.len() < 5000, "{}", xml.len());
    let m = bad(&xml);
    assert!(
        m.contains(&format!(
            "more than {MAX_NODES} nodes after SubTree expansion"
        )),
        "{m}"
    );
    // A small fan-out is a valid tree: 2^4 planners in nested Sequences.
    let t = import_str(&fan_out(4), Path::new("t.xml")).unwrap();
    fn leaves(n: &NodeSpec) -> usize {
        match n {
            NodeSpec::Sequence(c) => c.iter().map(leaves).sum(),
            _ => 1,
        }
    }
    assert_eq!(leaves(&t.tree), 16);
}

#[test]
fn recursive_and_undefined_subtrees_are_named() {
    let m = bad(
        r#"<root main_tree_to_execute="A"><BehaviorTree ID="A"><Sequence><ComputePathToPose/><SubTree ID="B"/></Sequence></BehaviorTree><BehaviorTree ID="B"><SubTree ID="A"/></BehaviorTree></root>"#,
    );
    assert!(
        m.contains("SubTree \"A\" includes itself (A -> B -> A)"),
        "{m}"
    );
    // It said "no ComputePathToPose in the main tree" before.
    let m = bad(r#"<root><BehaviorTree ID="M"><SubTree ID="Planning"/></BehaviorTree></root>"#);
    assert!(
        m.contains("<SubTree ID=\"Planning\">: the file defines no <BehaviorTree ID=\"Planning\"> (defined: M;"),
        "{m}"
    );
    // ... outside the branch too (BT.CPP refuses to load it).
    let m = bad(
        r#"<root><BehaviorTree ID="M"><PipelineSequence><ComputePathToPose/><SubTree ID="Follow"/></PipelineSequence></BehaviorTree></root>"#,
    );
    assert!(m.contains("\"Follow\""), "{m}");
    // Nav2's planning subtree stays the planner.
    let t = import_str(
        r#"<root><BehaviorTree ID="M"><SubTree ID="PlanWithLookahead"/></BehaviorTree></root>"#,
        Path::new("t.xml"),
    )
    .unwrap();
    assert_eq!(t.tree, NodeSpec::ComputePathToPose);
}

#[test]
fn childless_decorators_are_refused_anywhere() {
    // Outside the branch (the planner is the PipelineSequence's own child) it was ignored.
    let m = bad(r#"<root><BehaviorTree ID="M"><PipelineSequence>
<RateController hz="2.5"/><ComputePathToPose/><FollowPath/></PipelineSequence></BehaviorTree></root>"#);
    assert!(
        m.contains("t.xml:2: <RateController> needs exactly one child, has 0 children"),
        "{m}"
    );
    let m = bad(
        r#"<root><BehaviorTree ID="M"><DistanceController distance="1"/></BehaviorTree></root>"#,
    );
    assert!(
        m.contains("<DistanceController> needs exactly one child"),
        "{m}"
    );
    let m = bad(
        r#"<root><BehaviorTree ID="M"><Sequence><ComputePathToPose/><Repeat num_cycles="2"><Wait/><Wait/></Repeat></Sequence></BehaviorTree></root>"#,
    );
    assert!(m.contains("<Repeat> needs exactly one child, has 2"), "{m}");
}

#[test]
fn sibling_heavy_files_import_in_linear_time() {
    // About 3 MB: minutes before the line numbers were found by binary search (docs/nav2.md).
    let n = 130_000;
    let xml = siblings(n);
    assert!(xml.len() > 3_000_000 && (xml.len() as u64) < MAX_FILE_BYTES);
    let t = import_str(&xml, Path::new("t.xml")).unwrap();
    assert_eq!(
        t.tree,
        NodeSpec::RateController {
            hz: 1.0,
            child: Box::new(NodeSpec::ComputePathToPose)
        }
    );
    // Every differently named sibling is listed once, in document order.
    assert_eq!(t.ignored.len(), n + 2);
    assert_eq!(t.ignored[..3], ["PipelineSequence", "Sequence", "Wait0"]);
    assert_eq!(t.ignored[n + 1], format!("Wait{}", n - 1));
    // Line numbers stay exact deep in the file.
    let mut tail = siblings(n);
    tail.insert_str(
        tail.len() - "</Sequence>\n</PipelineSequence>\n</BehaviorTree>\n</root>\n".len(),
        "<Inverter/>\n",
    );
    let m = bad(&tail);
    assert!(
        m.starts_with(&format!("t.xml:{}: <Inverter>", n + 8)),
        "{m}"
    );
}

#[test]
fn files_are_capped_in_size_and_kind() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.xml");
    let mut xml = siblings(10);
    xml.push_str(&"<!-- padding -->\n".repeat(MAX_FILE_BYTES as usize / 17 + 1));
    std::fs::write(&big, &xml).unwrap();
    let m = import_file(&big).unwrap_err().to_string();
    assert!(
        m.contains("big.xml: ")
            && m.contains(&format!("file-size limit of {MAX_FILE_BYTES} bytes")),
        "{m}"
    );
    assert!(import_str(&xml, Path::new("t.xml")).is_err());
    // A device is refused before it is read (it never ends).
    let m = import_file(Path::new("/dev/urandom"))
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("/dev/urandom: not a regular file"), "{m}");
    let m = import_file(dir.path()).unwrap_err().to_string();
    assert!(m.contains("not a regular file"), "{m}");
    let bin = dir.path().join("bin.xml");
    std::fs::write(&bin, [0x3c, 0xff, 0xfe, 0x00]).unwrap();
    let m = import_file(&bin).unwrap_err().to_string();
    assert!(m.contains("bin.xml: not UTF-8"), "{m}");
    // At the cap is fine (the tree is valid, the padding a comment).
    let at = dir.path().join("at.xml");
    let mut xml = siblings(10);
    xml.push_str(&" ".repeat(MAX_FILE_BYTES as usize - xml.len()));
    std::fs::write(&at, &xml).unwrap();
    import_file(&at).unwrap();
}
