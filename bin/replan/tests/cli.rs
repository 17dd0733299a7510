//! End-to-end tests of the `replan` binary: outputs, exit codes, error lines.

use std::path::Path;
use std::process::{Command, Output};

fn replan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .args(args)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("run replan")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "stderr: {}", stderr(o));
    serde_json::from_str(stdout(o).trim()).expect("one JSON object")
}

#[test]
fn map_stats_json_counts() {
    let v = json(&replan(&["map", "stats", "--map", "16", "--json"]));
    assert_eq!(v["occupied_cells"], 7056);
    assert_eq!(v["inflated_cells"], 18_752);
    assert_eq!(v["free_cells"], 62_500 - 7056);
    assert_eq!(v["unknown_cells"], 0);
}

#[test]
fn map_export_round_trips_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m9");
    let o = replan(&[
        "map",
        "export",
        "--map",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let yaml = out.join("map.yaml");
    let v = json(&replan(&[
        "map",
        "stats",
        "--map",
        yaml.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(v["occupied_cells"], 8649);
    assert_eq!(v["inflated_cells"], 14_148);
    let again = replan(&[
        "map",
        "export",
        "--map",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    let forced = replan(&[
        "map",
        "export",
        "--map",
        "9",
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert!(forced.status.success());
}

fn one_error_line(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(2),
        "stdout {} stderr {}",
        stdout(o),
        stderr(o)
    );
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    e
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("map.yaml");
    std::fs::write(&yaml, "image: missing.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    let e = one_error_line(&replan(&["map", "stats", "--map", yaml.to_str().unwrap()]));
    assert!(e.contains("map.yaml") && e.contains("origin"), "{e}");
    std::fs::write(&yaml, "{{{ not yaml").unwrap();
    let e = one_error_line(&replan(&["map", "stats", "--map", yaml.to_str().unwrap()]));
    assert!(e.contains("map.yaml"), "{e}");
    let e = one_error_line(&replan(&["map", "stats", "--map", "7"]));
    assert!(e.contains("--map 7"), "{e}");
    let e = one_error_line(&replan(&[
        "plan", "--map", "16", "--global", "astar", "--from", "1,24", "--to", "24,1",
    ]));
    assert!(e.contains("--global"), "{e}");
    let e = one_error_line(&replan(&["eval", "--strategy", "dqn", "--episodes", "1"]));
    assert!(e.contains("--model"), "{e}");
    let e = one_error_line(&replan(&[
        "eval",
        "--strategy",
        "sometimes",
        "--episodes",
        "1",
    ]));
    assert!(e.contains("sometimes"), "{e}");
    let bad = dir.path().join("model.zip");
    std::fs::write(&bad, b"PK\x03\x04 truncated").unwrap();
    let e = one_error_line(&replan(&[
        "eval",
        "--strategy",
        "dqn",
        "--model",
        bad.to_str().unwrap(),
        "--episodes",
        "1",
    ]));
    assert!(e.contains("model.zip"), "{e}");
    // clap's own usage errors are exit 2 as well
    assert_eq!(replan(&["plan", "--map", "16"]).status.code(), Some(2));
    assert_eq!(
        replan(&["plan", "--map", "16", "--from", "1", "--to", "2,2"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn plan_reports_the_spec_lengths() {
    let v = json(&replan(&[
        "plan", "--map", "16", "--from", "1,24", "--to", "24,1", "--json",
    ]));
    assert_eq!(v["success"], true);
    let l = v["smoothed_length_m"].as_f64().unwrap();
    assert!((l - 35.73).abs() < 0.2, "{l}");
    assert!(v["points"].as_u64().unwrap() > 200);
    // A goal inside a pillar is unreachable: the JSON record says success false, one line on
    // stderr says why, exit 2.
    let o = replan(&[
        "plan", "--map", "16", "--from", "1,24", "--to", "21,21", "--json",
    ]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    assert_eq!(v["success"], false);
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--to 21,21") && err.contains("unreachable"),
        "{err}"
    );
}

/// Every accepted corner pair of docs/original-behaviour.md §2.3 (9, 16 and 25 pillars), driven by
/// both local planners
/// from the scenario's start yaw, without obstacles and without replanning.
#[test]
fn drive_reaches_the_goal_on_every_accepted_pair() {
    let yaw = |from: &str| {
        if from.starts_with("1,") {
            "-0.75"
        } else {
            "2.25"
        }
    };
    let pairs: [(&str, &[(&str, &str)]); 3] = [
        (
            "9",
            &[
                ("1,1", "24,24"),
                ("24,24", "1,1"),
                ("1,24", "24,1"),
                ("24,1", "1,24"),
            ],
        ),
        (
            "16",
            &[("24,24", "1,1"), ("1,24", "24,1"), ("24,1", "1,24")],
        ),
        (
            "25",
            &[
                ("1,1", "21,21"),
                ("24,24", "1,1"),
                ("1,24", "24,1"),
                ("24,1", "1,24"),
            ],
        ),
    ];
    for local in ["dwa", "mpc"] {
        for (map, list) in pairs {
            for &(from, to) in list {
                let v = json(&replan(&[
                    "drive",
                    "--map",
                    map,
                    "--local",
                    local,
                    "--from",
                    from,
                    "--to",
                    to,
                    "--yaw",
                    yaw(from),
                    "--json",
                ]));
                assert_eq!(
                    v["reached_goal"], true,
                    "map {map} {local} {from}->{to}: {v}"
                );
                assert_eq!(v["collision"], false, "map {map} {local} {from}->{to}: {v}");
                assert!(v["travelled_m"].as_f64().unwrap() > 25.0);
            }
        }
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The README's main job, shortened: a real table, a complete results folder, and identical
/// bytes on 1 and 2 threads.
#[test]
fn eval_smoke_and_thread_count_determinism() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let o = replan(&[
            "eval",
            "--map",
            "16",
            "--strategy",
            "no-replan,time-based",
            "--episodes",
            "3",
            "--seed",
            "10",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = stdout(&o);
        assert!(s.contains("| time-based |") && s.contains("SR [%]"), "{s}");
        for f in [
            "config.resolved.toml",
            "episodes.csv",
            "summary.csv",
            "table.md",
            "table.tex",
            "timings.csv",
        ] {
            assert!(out.join(f).exists(), "{f} missing");
        }
        outs.push(out);
    }
    for f in [
        "episodes.csv",
        "summary.csv",
        "table.md",
        "table.tex",
        "config.resolved.toml",
    ] {
        assert_eq!(
            read(&outs[0].join(f)),
            read(&outs[1].join(f)),
            "{f} differs between 1 and 2 threads"
        );
    }
    let csv = String::from_utf8(read(&outs[0].join("episodes.csv"))).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
    // an existing --out is refused without --force
    let o = replan(&[
        "eval",
        "--strategy",
        "no-replan",
        "--episodes",
        "1",
        "--out",
        outs[0].to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let v = json(&replan(&[
        "eval",
        "--strategy",
        "no-replan",
        "--episodes",
        "2",
        "--out",
        outs[0].to_str().unwrap(),
        "--force",
        "--json",
    ]));
    let r = &v["results"][0];
    for k in [
        "sr",
        "sr_lo",
        "sr_hi",
        "cr",
        "sgt",
        "spl",
        "nr_per_episode",
        "nr_per_episode_lo",
        "episodes",
    ] {
        assert!(!r[k].is_null(), "{k} missing in {r}");
    }
    assert_eq!(r["episodes"], 2);
}

#[test]
fn table_headroom_share_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ev");
    let o = replan(&[
        "--quiet",
        "eval",
        "--map",
        "9",
        "--strategy",
        "no-replan,time-based,nav2-rate:hz=2,oracle",
        "--episodes",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dir_s = out.to_str().unwrap();
    let pair = "time-based,oracle:continue=time-based";
    let md = replan(&["table", dir_s, "--headroom", pair]);
    let text = stdout(&md);
    assert!(
        text.contains("Headroom share of the SR gap between time-based"),
        "{text}"
    );
    // every row but the rule and the oracle, the paired episodes of the block
    assert!(
        text.contains("| 9 | dijkstra + dwa | no-replan | 1 | 12 |"),
        "{text}"
    );
    assert!(
        text.contains("| 9 | dijkstra + dwa | nav2-rate:hz=2 | 1 | 12 |"),
        "{text}"
    );
    assert!(
        !text.contains("| 9 | dijkstra + dwa | time-based | 1 |"),
        "{text}"
    );
    let csv = stdout(&replan(&[
        "table",
        dir_s,
        "--headroom",
        pair,
        "--format",
        "csv",
    ]));
    assert!(csv.contains("map,global,local,strategy,rule,oracle,training_seeds,episodes,gain_pp,gap_pp,share,share_lo,share_hi\n"), "{csv}");
    let v = json(&replan(&[
        "table",
        dir_s,
        "--headroom",
        pair,
        "--format",
        "json",
    ]));
    let rows = v["headroom"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    // the share is the gain over the gap, both paired on the same seeds
    for r in rows {
        let (gain, gap) = (r["gain"].as_f64().unwrap(), r["gap"].as_f64().unwrap());
        match r["share"].as_f64() {
            Some(s) => assert!((s - gain / gap).abs() < 1e-12, "{r}"),
            None => assert_eq!(gap, 0.0, "{r}"),
        }
    }
    assert_eq!(v["rows"].as_array().unwrap().len(), 4);
    for bad in ["time-based,time-based", "time-based", "time-based,wat"] {
        let e = one_error_line(&replan(&["table", dir_s, "--headroom", bad]));
        assert!(e.contains("--headroom"), "{e}");
    }
}

#[test]
fn lookahead_names_are_checked_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (name, says) in [
        ("lookahead:belief=psychic", "truth, visible, tracked"),
        (
            "lookahead:belief=tracked:model=kalman",
            "cv, ctrv, social-force",
        ),
        ("lookahead:belief=tracked:samples=0", "samples"),
        ("lookahead:belief=tracked:horizon=-1", "horizon"),
        ("lookahead:belief=tracked:every=-3", "every"),
        ("lookahead:belief=tracked:every=0", "every"),
        (
            "lookahead:belief=tracked:ties=both",
            "expected keep or replan",
        ),
        ("lookahead:belief=visible:samples=2", "belief=tracked only"),
        (
            "lookahead:belief=tracked:continue=nav2-rate",
            "rule strategy",
        ),
        ("lookahead", "needs belief="),
        ("lookahead:belief=none:model=cv", "visible or tracked only"),
        ("preview:gain=-1", "gain=-1"),
        ("preview:gian=1", "unknown parameter \"gian\""),
        ("preview:screen=-1", "screen=-1"),
        ("preview:screen=4,speed=0", "speed=0"),
        ("preview:screen=4:base=1", "expected a number"),
    ] {
        let o = replan(&[
            "eval",
            "--strategy",
            name,
            "--episodes",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = one_error_line(&o);
        assert!(e.contains("--strategy") && e.contains(says), "{name}: {e}");
        assert!(!out.exists(), "{name}: wrote {}", out.display());
    }
    // A good name runs like any strategy and keeps its canonical label.
    let o = replan(&[
        "eval",
        "--map",
        "9",
        "--strategy",
        "lookahead:belief=tracked:horizon=1.0:every=5",
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        table.contains("lookahead:belief=tracked:horizon=1:every=5"),
        "{table}"
    );
    let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
    assert!(
        timings.starts_with("seed,strategy,wall_ms,plan_ms,control_steps,decisions,decide_ms\n")
    );
}
