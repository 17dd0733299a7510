//! `replan counterfactual`, `replan dataset`, `replan eval --strategy oracle` and
//! `--replan-metrics`, end to end: the files they write, that the thread count changes no byte,
//! and one-line errors.

use std::path::Path;

mod common;
use common::{bad, ok, p, replan};

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

#[test]
fn counterfactual_writes_decisions_and_is_thread_count_free() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str, out: &Path| {
        ok(replan(&[
            "--quiet",
            "--threads",
            threads,
            "counterfactual",
            "--map",
            "9",
            "--strategy",
            "time-based",
            "--episodes",
            "3",
            "--horizon",
            "8",
            "--out",
            p(out),
        ]))
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let o = run("1", &a);
    run("2", &b);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("time-based continued by time-based, horizon 8"),
        "{text}"
    );
    for f in [
        "counterfactual_decisions.csv",
        "counterfactual_episodes.csv",
        "counterfactual_summary.csv",
        "episodes.csv",
        "summary.csv",
        "config.resolved.toml",
    ] {
        assert_eq!(read(&a, f), read(&b, f), "{f}");
    }
    let decisions = read(&a, "counterfactual_decisions.csv");
    let header = decisions.lines().next().unwrap();
    assert!(
        header.starts_with("seed,decision,control_step,taken,continuation,keep_value"),
        "{header}"
    );
    let episodes = read(&a, "counterfactual_episodes.csv");
    assert_eq!(episodes.lines().count(), 4, "{episodes}");
    // Every decision row has a non-negative regret (its last column).
    for line in decisions.lines().skip(1) {
        let regret: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert!(regret >= 0.0, "{line}");
    }
    // The played episodes are the plain evaluation's.
    let e = dir.path().join("e");
    ok(replan(&[
        "--quiet",
        "eval",
        "--map",
        "9",
        "--strategy",
        "time-based",
        "--episodes",
        "3",
        "--out",
        p(&e),
    ]));
    assert_eq!(read(&a, "episodes.csv"), read(&e, "episodes.csv"));
    let cfg = read(&a, "config.resolved.toml");
    assert!(cfg.contains("command = \"counterfactual\""), "{cfg}");
    assert!(cfg.contains("horizon = 8"), "{cfg}");
}

#[test]
fn oracle_evaluates_like_a_strategy_with_replanning_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = ok(replan(&[
        "--quiet",
        "eval",
        "--map",
        "9",
        "--strategy",
        "no-replan,oracle:continue=no-replan:horizon=30",
        "--episodes",
        "4",
        "--replan-metrics",
        "--out",
        p(&out),
    ]));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("| oracle:continue=no-replan:horizon=30 |"),
        "{text}"
    );
    assert!(text.contains("| Flips |"), "{text}");
    let replanning = read(&out, "replanning.csv");
    assert_eq!(replanning.lines().count(), 1 + 8, "{replanning}");
    assert!(
        replanning
            .lines()
            .next()
            .unwrap()
            .contains("min_clearance_m"),
        "{replanning}"
    );
    // Both rows are real episodes of the same four seeds.
    let episodes = read(&out, "episodes.csv");
    assert_eq!(episodes.lines().count(), 1 + 8);
    let cfg = read(&out, "config.resolved.toml");
    assert!(cfg.contains("replan_metrics = true"), "{cfg}");
    assert!(cfg.contains("continuation = \"no-replan\""), "{cfg}");
    // `replan table` reads the eval folder: the same table, the paired rows and the metrics
    // (without the planner times, which are not in the files).
    let t = ok(replan(&[
        "table",
        p(&out),
        "--paired",
        "no-replan,oracle:continue=no-replan:horizon=30",
        "--replan-metrics",
    ]));
    let table = String::from_utf8_lossy(&t.stdout);
    assert!(table.contains(text.lines().next().unwrap()), "{table}");
    assert!(
        table.contains("| Flips |") && table.contains("| - |"),
        "{table}"
    );
    bad(
        &replan(&["table", p(&out), "--paired", "no-replan,time-based"]),
        &["no strategy \"time-based\" in this folder"],
    );
}

#[test]
fn dataset_writes_npz_and_csv_with_one_row_per_decision() {
    let dir = tempfile::tempdir().unwrap();
    let npz = dir.path().join("d.npz");
    let csv = dir.path().join("d.csv");
    let args = |out: &Path| {
        vec![
            "--quiet".to_owned(),
            "dataset".into(),
            "--map".into(),
            "9".into(),
            "--strategy".into(),
            "oracle:continue=time-based:horizon=10".into(),
            "--episodes".into(),
            "2".into(),
            "--out".into(),
            p(out).into(),
        ]
    };
    let run = |out: &Path| {
        let a = args(out);
        ok(replan(&a.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    let o = run(&csv);
    run(&npz);
    let text = String::from_utf8_lossy(&o.stdout);
    let n: usize = text.split_whitespace().next().unwrap().parse().unwrap();
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), n + 1);
    let header = rows.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 2 + 62 + 4, "{header}");
    // The npz is a zip of seven .npy arrays (stored): check names and the obs array's shape.
    let bytes = std::fs::read(&npz).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04");
    let s = String::from_utf8_lossy(&bytes);
    for name in [
        "seed.npy",
        "decision.npy",
        "obs.npy",
        "label.npy",
        "continuation.npy",
        "keep_value.npy",
        "replan_value.npy",
    ] {
        assert!(s.contains(name), "{name}");
    }
    assert!(s.contains(&format!("'shape': ({n}, 62)")), "obs shape");
    // Same rows, same bytes.
    let again = dir.path().join("e.npz");
    run(&again);
    assert_eq!(bytes, std::fs::read(&again).unwrap());
    // An existing file is kept without --force.
    bad(
        &replan(&args(&npz).iter().map(String::as_str).collect::<Vec<_>>()),
        &["exists (pass --force"],
    );
}

#[test]
fn bad_counterfactual_inputs_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let o = p(&out);
    bad(
        &replan(&[
            "counterfactual",
            "--strategy",
            "time-based",
            "--horizon",
            "0",
            "--out",
            o,
        ]),
        &["--horizon: expected at least 1 POMDP step"],
    );
    bad(
        &replan(&[
            "counterfactual",
            "--strategy",
            "time-based,no-replan",
            "--out",
            o,
        ]),
        &["expected exactly one strategy"],
    );
    bad(
        &replan(&[
            "counterfactual",
            "--strategy",
            "time-based",
            "--continue-with",
            "oracle",
            "--out",
            o,
        ]),
        &["an oracle cannot continue a branch"],
    );
    bad(
        &replan(&[
            "counterfactual",
            "--strategy",
            "oracle:continue=bogus",
            "--out",
            o,
        ]),
        &["continue=bogus is unknown"],
    );
    bad(
        &replan(&["eval", "--strategy", "oracle:horizon=0", "--out", o]),
        &["horizon= expects a number of POMDP steps >= 1"],
    );
    bad(
        &replan(&["counterfactual", "--strategy", "dqn", "--out", o]),
        &["needs --model"],
    );
    bad(
        &replan(&[
            "dataset",
            "--strategy",
            "time-based,no-replan",
            "--out",
            p(&dir.path().join("d.npz")),
        ]),
        &["expected exactly one strategy"],
    );
    bad(
        &replan(&["dataset", "--out", p(&dir.path().join("d.parquet"))]),
        &["expected a .csv or .npz file"],
    );
    bad(
        &replan(&[
            "counterfactual",
            "--strategy",
            "time-based",
            "--seed",
            "18446744073709551615",
            "--episodes",
            "2",
            "--out",
            o,
        ]),
        &["overflow"],
    );
    assert!(!out.exists(), "nothing is written on bad input");
}

#[test]
fn dataset_of_a_strategy_other_than_the_oracle_labels_its_actions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    let o = replan(&[
        "dataset",
        "--map",
        "9",
        "--strategy",
        "lookahead:belief=tracked:horizon=1:every=3",
        "--episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--track-features",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (label, cont) = (col("label"), col("continuation"));
    let (keep, replan_v) = (col("keep_value"), col("replan_value"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 20);
    assert!(rows.iter().all(|r| r[label] == r[cont]));
    assert!(rows.iter().any(|r| r[label] == "1") && rows.iter().any(|r| r[label] == "0"));
    // The lookahead's own scores where it looked (every third decision), NaN between; where
    // they differ the label is the better branch.
    let scored: Vec<&Vec<&str>> = rows.iter().filter(|r| r[keep] != "NaN").collect();
    assert!(!scored.is_empty() && scored.len() < rows.len());
    for r in scored {
        let (k, p): (f64, f64) = (r[keep].parse().unwrap(), r[replan_v].parse().unwrap());
        if k != p {
            assert_eq!(r[label], if p > k { "1" } else { "0" }, "{r:?}");
        }
    }
    // --track-features: 32 columns trk_0..trk_31 after the values, slot 0's `present` flag 0 or 1
    let trk: Vec<&&str> = header.iter().filter(|h| h.starts_with("trk_")).collect();
    assert_eq!(trk.len(), 32);
    assert_eq!(header[replan_v + 1], "trk_0");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.iter().any(|r| r[replan_v + 1] == "1"));
}
