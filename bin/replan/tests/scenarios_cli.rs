//! `replan scenarios` and `replan eval --scenario-set` / `--rng numpy`, end to end.

use std::path::Path;

use nav_agents::{MotionModel, ScenarioSet};

mod common;
use common::{bad, ok, p, replan, stderr};

#[test]
fn exported_numpy_scenarios_are_the_originals_and_evaluate_like_the_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("s.toml");
    let args = [
        "--map",
        "16",
        "--seed",
        "0",
        "--episodes",
        "3",
        "--rng",
        "numpy",
    ];
    let mut a = vec!["--quiet", "scenarios"];
    a.extend(args);
    a.extend(["--out", p(&set)]);
    ok(replan(&a));
    let s = ScenarioSet::from_toml_file(&set).unwrap();
    assert_eq!((s.seeds(), s.rng.as_str()), (vec![0, 1, 2], "numpy"));
    // Seed 0 of the original (sixteen pillars), bit for bit.
    let e = &s.episodes[0];
    assert_eq!(
        (e.start, e.goal, e.rejected),
        ([1.0, 1.0, -0.75], [1.0, 24.0], Some(7))
    );
    assert_eq!(e.obstacles[0].model, MotionModel::SocialForce);
    assert_eq!(e.obstacles[0].x, 1.3233589584249725);
    assert_eq!(e.ol_m, Some(28.48310122170467));
    // Refuses to overwrite; --force does.
    bad(&replan(&a), &["file exists"]);

    let from_set = dir.path().join("from-set");
    let from_seeds = dir.path().join("from-seeds");
    ok(replan(&[
        "--quiet",
        "eval",
        "--scenario-set",
        p(&set),
        "--strategy",
        "no-replan,time-based",
        "--out",
        p(&from_set),
    ]));
    let mut a = vec!["--quiet", "eval"];
    a.extend(args);
    a.extend([
        "--strategy",
        "no-replan,time-based",
        "--out",
        p(&from_seeds),
    ]);
    ok(replan(&a));
    let read = |d: &Path| std::fs::read_to_string(d.join("episodes.csv")).unwrap();
    assert_eq!(read(&from_set), read(&from_seeds));
}

#[test]
fn bad_scenario_sets_and_flags_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.toml");
    std::fs::write(&f, "map = 16\nrng = \"numpy\"\n[[episodes]]\nseed = 0\nstart = [1.0, 1.0]\ngoal = [1.0, 24.0]\n").unwrap();
    bad(
        &replan(&["eval", "--scenario-set", p(&f)]),
        &["bad.toml, line 5"],
    );
    std::fs::write(&f, "map = 16\nrng = \"mt\"\nepisodes = []\n").unwrap();
    bad(
        &replan(&["eval", "--scenario-set", p(&f)]),
        &["field `rng`"],
    );
    bad(
        &replan(&["eval", "--scenario-set", p(&dir.path().join("none.toml"))]),
        &["cannot read"],
    );
    bad(
        &replan(&["eval", "--rng", "pcg", "--episodes", "1"]),
        &["--rng: unknown random source"],
    );
    let o = replan(&["eval", "--scenario-set", p(&f), "--map", "9"]);
    assert_eq!(o.status.code(), Some(2));
    bad(
        &replan(&[
            "eval",
            "--rng",
            "numpy",
            "--seed",
            "4294967295",
            "--episodes",
            "2",
            "--strategy",
            "no-replan",
        ]),
        &["below 2^32"],
    );
}

/// A map cut in two by a wall: refused at once from the static map, naming the rule.
#[test]
fn an_unreachable_goal_is_an_input_error_naming_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (80usize, 80usize);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    for _ in 0..h {
        for i in 0..w {
            pgm.push(if (38..42).contains(&i) { 0 } else { 254 });
        }
    }
    std::fs::write(dir.path().join("map.pgm"), pgm).unwrap();
    let yaml = dir.path().join("map.yaml");
    std::fs::write(
        &yaml,
        "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let sc = dir.path().join("sc.toml");
    std::fs::write(
        &sc,
        "name = \"walled\"\nmap = \"map.yaml\"\nstart_candidates = [[2.0, 4.0, 0.0]]\ngoal_candidates = [[6.0, 4.0]]\nmin_path_length_ratio = 0.0\n[obstacles]\ncount = 0\n",
    )
    .unwrap();
    let o = replan(&[
        "--quiet",
        "eval",
        "--map",
        p(&yaml),
        "--scenario",
        p(&sc),
        "--episodes",
        "1",
        "--strategy",
        "no-replan",
        "--out",
        p(&dir.path().join("out")),
    ]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
    // The static map alone shows the goal walled off: refused before any draw, in one line
    // naming the scenario and the rule (docs/limits.md, "Reachability of a scenario").
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(
        e.contains("scenario walled") && e.contains("reachable"),
        "{e}"
    );
    assert!(
        !dir.path().join("out").exists(),
        "an empty --out was left behind"
    );
}

/// The paper's 16-pillar stuck-based row (Table I: 64 / 13 / SGT 0.493 / SPL 0.605 / NR 739) is
/// the stuck rule with a 5 s threshold on the original's seeds 0-99 (docs/results.md); the
/// code's 3 s gives 70 / 11 / NR 778 on the same seeds.
#[test]
fn paper_stuck_row_on_sixteen_pillars_is_the_five_second_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    ok(replan(&[
        "eval",
        "--quiet",
        "--map",
        "16",
        "--strategy",
        "stuck-based:stuck_time=5,stuck-based",
        "--episodes",
        "100",
        "--rng",
        "numpy",
        "--out",
        p(&out),
    ]));
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let row = |label: &str| {
        rows.iter()
            .find(|r| r[3] == label)
            .unwrap_or_else(|| panic!("no row {label} in {csv}"))
    };
    // successes, collisions (columns 5, 6), SGT (14), SPL (20), NR total (23)
    let five = row("stuck-based:stuck_time=5");
    assert_eq!((five[5], five[6], five[23]), ("64", "13", "739"), "{csv}");
    assert_eq!(format!("{:.3}", five[14].parse::<f64>().unwrap()), "0.493");
    assert_eq!(format!("{:.3}", five[20].parse::<f64>().unwrap()), "0.605");
    let three = row("stuck-based");
    assert_eq!(
        (three[5], three[6], three[23]),
        ("70", "11", "778"),
        "{csv}"
    );
}
