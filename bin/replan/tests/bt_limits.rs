//! The behaviour-tree importer's limits and the strategy-parameter checks through the CLI
//! (docs/nav2.md "Limits"): one line, exit 2, nothing written; valid inputs run.

use std::path::Path;
use std::process::Output;

mod common;
use common::{bad, replan, stderr};

/// Exit 2 with exactly one line on stderr, which is returned.
fn one_error_line(o: &Output) -> String {
    bad(o, &[])
}

/// `replan eval` of one episode on the 9-pillar map into `out`.
fn eval(strategy: &str, out: &Path) -> Output {
    replan(&[
        "eval",
        "--map",
        "9",
        "--strategy",
        strategy,
        "--episodes",
        "1",
        "--threads",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Refused by `eval` in one line naming the file, with nothing written.
fn refused_tree(dir: &Path, name: &str, xml: &str) -> String {
    let file = dir.join(name);
    std::fs::write(&file, xml).unwrap();
    let out = dir.join(format!("out-{name}"));
    let e = one_error_line(&eval(&format!("bt:{}", file.display()), &out));
    assert!(e.contains(name), "{e}");
    assert!(!out.exists(), "{e}: {} was written", out.display());
    e
}

#[test]
fn a_deeply_nested_tree_exits_2_not_134() {
    let dir = tempfile::tempdir().unwrap();
    let n = 10_000;
    let xml = format!(
        "<root><BehaviorTree ID=\"M\">{}<ComputePathToPose/>{}</BehaviorTree></root>",
        "<Inverter>".repeat(n),
        "</Inverter>".repeat(n)
    );
    let e = refused_tree(dir.path(), "deep.xml", &xml);
    assert!(e.contains("nested deeper than 64 levels"), "{e}");
}

#[test]
fn subtrees_that_fan_out_are_refused_at_the_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut xml = String::from("<root main_tree_to_execute=\"T0\">\n");
    for i in 0..40 {
        xml.push_str(&format!(
            "<BehaviorTree ID=\"T{i}\"><Sequence><SubTree ID=\"T{j}\"/><SubTree ID=\"T{j}\"/></Sequence></BehaviorTree>\n",
            j = i + 1
        ));
    }
    xml.push_str("<BehaviorTree ID=\"T40\"><ComputePathToPose/></BehaviorTree>\n</root>\n");
    let e = refused_tree(dir.path(), "fan.xml", &xml);
    assert!(
        e.contains("more than 1048576 nodes after SubTree expansion"),
        "{e}"
    );
}

#[test]
fn undefined_subtrees_and_childless_decorators_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused_tree(
        dir.path(),
        "undef.xml",
        r#"<root><BehaviorTree ID="M"><SubTree ID="Planning"/></BehaviorTree></root>"#,
    );
    assert!(e.contains("<SubTree ID=\"Planning\">"), "{e}");
    let e = refused_tree(
        dir.path(),
        "childless.xml",
        r#"<root><BehaviorTree ID="M"><PipelineSequence><RateController hz="2.5"/><ComputePathToPose/><FollowPath/></PipelineSequence></BehaviorTree></root>"#,
    );
    assert!(
        e.contains("<RateController> needs exactly one child, has 0 children"),
        "{e}"
    );
}

#[test]
fn devices_and_oversized_files_are_not_read() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = one_error_line(&eval("bt:/dev/urandom", &out));
    assert!(e.contains("/dev/urandom: not a regular file"), "{e}");
    assert!(!out.exists());
    let big = "<!-- padding -->\n".repeat((4 << 20) / 17 + 1);
    let e = refused_tree(dir.path(), "big.xml", &big);
    assert!(e.contains("file-size limit of 4194304 bytes"), "{e}");
}

#[test]
fn a_sibling_heavy_tree_imports_and_runs() {
    // About 3 MB of siblings beside the planning branch (an import of minutes before).
    let dir = tempfile::tempdir().unwrap();
    let mut xml = String::from(
        "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"M\">\n<PipelineSequence>\n<RateController hz=\"1\">\n<ComputePathToPose/>\n</RateController>\n<Sequence>\n",
    );
    while xml.len() < 3_000_000 {
        xml.push_str("<Wait name=\"w\"/>\n");
    }
    xml.push_str("</Sequence>\n</PipelineSequence>\n</BehaviorTree>\n</root>\n");
    let file = dir.path().join("siblings.xml");
    std::fs::write(&file, &xml).unwrap();
    let out = dir.path().join("out");
    let o = eval(&format!("bt:{}", file.display()), &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("PipelineSequence, Sequence, Wait"));
    assert!(out.join("episodes.csv").is_file());
}

#[test]
fn nav2_parameters_are_checked_after_all_keys() {
    let dir = tempfile::tempdir().unwrap();
    for (i, s) in [
        "nav2-speed:min_speed=0.5,max_speed=1",
        "nav2-speed:max_speed=1,min_speed=0.5",
        "nav2-speed:min_rate=2,max_rate=3",
    ]
    .iter()
    .enumerate()
    {
        let o = eval(s, &dir.path().join(format!("e{i}")));
        assert!(o.status.success(), "{s}: {}", stderr(&o));
    }
    let e = one_error_line(&eval(
        "nav2-speed:max_speed=1,min_speed=2",
        &dir.path().join("bad"),
    ));
    assert!(e.contains("min_speed=2 must be below max_speed=1"), "{e}");
    // Experiment files: the table and the string form.
    let exp = dir.path().join("exp.toml");
    std::fs::write(
        &exp,
        "name = \"speed\"\nmaps = [9]\nstrategies = [{ strategy = \"nav2-speed\", max_speed = 1.0, min_speed = 0.5 }, { strategy = \"nav2-speed\", min_rate = 2.0, max_rate = 3.0 }]\nepisodes = 1\n",
    )
    .unwrap();
    let o = replan(&[
        "sweep",
        "--experiment",
        exp.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
        "--out",
        dir.path().join("sweep").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn repeated_and_conflicting_keys_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (s, want) in [
        ("oracle:horizon=5:horizon=6", "horizon= given twice"),
        ("nav2-rate:hz=2,hz=3", "hz given twice"),
        (
            "lookahead:belief=truth:every=2:every=3",
            "every given twice",
        ),
    ] {
        let e = one_error_line(&eval(s, &out));
        assert!(e.contains(want), "{s}: {e}");
        assert!(!out.exists());
    }
    let tune = |params: &[&str], strategy: &str| {
        let mut args = vec!["tune", "--strategy", strategy, "--episodes", "1"];
        for p in params {
            args.extend(["--param", p]);
        }
        let out = dir.path().join("tune");
        args.extend(["--out", out.to_str().unwrap()]);
        let e = one_error_line(&replan(&args));
        assert!(!out.exists(), "{e}");
        e
    };
    let e = tune(&["hz=1,2", "hz=3"], "nav2-rate");
    assert!(e.contains("--param") && e.contains("hz given twice"), "{e}");
    let e = tune(&["hz=1,2"], "nav2-rate:hz=3");
    assert!(
        e.contains("hz is fixed in the strategy (nav2-rate:hz=3) and tuned at once"),
        "{e}"
    );
}
