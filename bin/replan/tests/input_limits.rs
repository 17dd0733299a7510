//! Inputs past the stated limits (docs/limits.md) and the faults of issue 24 part 3, with the
//! real binary: each is one line on stderr, exit 2, nothing written; and the fixed numbers
//! (SGT of a time-out, the dataset CSV's floats, the last seed).

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bad, replan, stderr};

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    o
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A ROS map of `w` x `h` cells of 0.1 m, free but for the cells `wall(i, j)` (i along x, j
/// along y from the bottom).
fn ros_map(
    dir: &Path,
    name: &str,
    w: usize,
    h: usize,
    wall: impl Fn(usize, usize) -> bool,
) -> PathBuf {
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    // PGM rows run from the top (largest y) down.
    for row in 0..h {
        let j = h - 1 - row;
        pgm.extend((0..w).map(|i| if wall(i, j) { 0u8 } else { 254 }));
    }
    std::fs::write(dir.join(format!("{name}.pgm")), pgm).unwrap();
    let yaml = dir.join(format!("{name}.yaml"));
    std::fs::write(
        &yaml,
        format!(
            "image: {name}.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        ),
    )
    .unwrap();
    yaml
}

/// One start, one goal, no unforeseen obstacles, on `map`.
fn scenario(dir: &Path, map: &Path, start: [f64; 3], goal: [f64; 2], ratio: f64) -> PathBuf {
    let f = dir.join(format!(
        "{}-scenario.toml",
        map.file_stem().unwrap().to_str().unwrap()
    ));
    std::fs::write(
        &f,
        format!(
            "name = \"one\"\nmap = {:?}\nstart_candidates = [[{}, {}, {}]]\ngoal_candidates = [[{}, {}]]\nmin_path_length_ratio = {ratio}\n[obstacles]\ncount = 0\n",
            p(map),
            start[0],
            start[1],
            start[2],
            goal[0],
            goal[1]
        ),
    )
    .unwrap();
    f
}

/// The column `name` of a CSV's rows.
fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().to_owned())
        .collect()
}

#[test]
fn episode_counts_past_the_limit_are_refused_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let set = dir.path().join("s.toml");
    let data = dir.path().join("d.csv");
    let huge = ["4294967297", "18446744073709551615", "1000001"];
    for n in huge {
        bad(
            &replan(&["scenarios", "--episodes", n, "--out", p(&set)]),
            &["--episodes", "1000000"],
        );
        for cmd in ["eval", "dataset", "counterfactual"] {
            let mut a = vec![cmd, "--episodes", n, "--out"];
            a.push(if cmd == "dataset" { p(&data) } else { p(&out) });
            if cmd == "counterfactual" {
                a.extend(["--strategy", "time-based"]);
            }
            bad(&replan(&a), &["--episodes", "1000000"]);
        }
    }
    // within the cell cap, above what a scenario set holds
    bad(
        &replan(&["scenarios", "--episodes", "200000", "--out", p(&set)]),
        &["--episodes", "at most 10000"],
    );
    assert!(!set.exists() && !out.exists() && !data.exists());
}

#[test]
fn the_last_seed_may_be_2_pow_64_minus_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e");
    let max = u64::MAX.to_string();
    ok(replan(&[
        "--quiet",
        "eval",
        "--map",
        "4",
        "--strategy",
        "no-replan",
        "--seed",
        &max,
        "--episodes",
        "1",
        "--out",
        p(&out),
    ]));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    assert_eq!(column(&csv, "seed"), [max.as_str()]);
    let e = bad(
        &replan(&[
            "eval",
            "--map",
            "4",
            "--seed",
            &max,
            "--episodes",
            "2",
            "--out",
            p(&dir.path().join("f")),
        ]),
        &["--seed", "--episodes", "at most 1 episodes fit"],
    );
    assert!(!e.contains("must be at most 18446744073709551615"), "{e}");
    let set = dir.path().join("s.toml");
    ok(replan(&[
        "--quiet",
        "scenarios",
        "--map",
        "4",
        "--seed",
        &max,
        "--episodes",
        "1",
        "--out",
        p(&set),
    ]));
    assert!(
        std::fs::read_to_string(&set)
            .unwrap()
            .contains(&format!("seed = {max}"))
    );
}

#[test]
fn oversized_or_out_of_range_network_configs_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("net_arch = [100000, 100000]\n", "net_arch"),
        ("net_arch = [4096, 4096, 4096]\n", "parameters"),
        ("gamma = 1e308\n", "gamma"),
        ("gamma = 0.0\n", "gamma"),
        ("learning_rate = 1e300\n", "learning_rate"),
        ("adam_beta2 = 1.0\n", "adam_beta2"),
        ("max_grad_norm = inf\n", "max_grad_norm"),
        ("per_alpha = nan\n", "per_alpha"),
    ];
    for (k, (text, says)) in cases.iter().enumerate() {
        let config = dir.path().join(format!("c{k}.toml"));
        std::fs::write(&config, text).unwrap();
        let out = dir.path().join(format!("t{k}"));
        bad(
            &replan(&[
                "train",
                "--map",
                "4",
                "--envs",
                "2",
                "--buffer",
                "400",
                "--timesteps",
                "100",
                "--config",
                p(&config),
                "--out",
                p(&out),
            ]),
            &[says],
        );
        assert!(!out.exists(), "{text}: wrote {}", out.display());
    }
    let config = dir.path().join("imitate.toml");
    std::fs::write(&config, "net_arch = [4096, 4096, 4096, 4096]\n").unwrap();
    let out = dir.path().join("im");
    bad(
        &replan(&[
            "imitate",
            "--map",
            "9",
            "--teacher",
            "distance-based",
            "--config",
            p(&config),
            "--out",
            p(&out),
        ]),
        &["net_arch", "parameters"],
    );
    assert!(!out.exists());
}

/// Draws a 2-episode set on 9 pillars and returns its text.
fn nine_pillar_set(dir: &Path) -> String {
    let set = dir.join("nine.toml");
    ok(replan(&[
        "--quiet",
        "scenarios",
        "--map",
        "9",
        "--episodes",
        "2",
        "--out",
        p(&set),
    ]));
    std::fs::read_to_string(&set).unwrap()
}

#[test]
fn scenario_sets_are_checked_against_their_map_and_the_caps() {
    let dir = tempfile::tempdir().unwrap();
    let text = nine_pillar_set(dir.path());
    assert!(text.contains("map_fingerprint = \"fnv1a64:"), "{text}");
    let eval = |name: &str, body: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, body).unwrap();
        let out = dir.path().join(format!("{name}.out"));
        let o = replan(&[
            "eval",
            "--strategy",
            "no-replan",
            "--scenario-set",
            p(&f),
            "--out",
            p(&out),
        ]);
        (o, out)
    };
    // the set as drawn evaluates
    let (o, _) = eval("same.toml", &text);
    ok(o);
    // a 9-pillar set told it is a 16-pillar one
    let (o, out) = eval("moved.toml", &text.replacen("map = 9", "map = 16", 1));
    bad(
        &o,
        &[
            "moved.toml",
            "map_fingerprint",
            "map 16",
            "drawn on another map",
        ],
    );
    assert!(!out.exists());
    // a goal off the 25 m map
    let goal = text.lines().find(|l| l.starts_with("goal = ")).unwrap();
    let (o, out) = eval("off.toml", &text.replacen(goal, "goal = [100.0, -50.0]", 1));
    bad(
        &o,
        &[
            "off.toml",
            "episodes[0].goal",
            "[100, -50] lies outside map 9",
        ],
    );
    assert!(!out.exists());
    // 10,000 obstacles in one episode
    let mut many = String::from(
        "map = 9\n[[episodes]]\nseed = 0\nstart = [1.0, 1.0, 0.0]\ngoal = [24.0, 24.0]\n",
    );
    for _ in 0..10_000 {
        many.push_str("[[episodes.obstacles]]\nmodel = \"point-mass\"\nx = 12.0\ny = 12.0\nyaw = 0.0\nvx = 0.0\nvy = 0.0\nomega = 0.0\nradius_m = 0.5\n");
    }
    let (o, out) = eval("crowd.toml", &many);
    bad(
        &o,
        &[
            "crowd.toml",
            "episodes[0].obstacles",
            "more than 100 obstacles",
        ],
    );
    assert!(!out.exists());
    // 200,000 episodes
    let mut long = String::from("map = 9\n");
    for seed in 0..200_000 {
        long.push_str(&format!(
            "[[episodes]]\nseed = {seed}\nstart = [1.0, 1.0, 0.0]\ngoal = [24.0, 24.0]\n"
        ));
    }
    let (o, out) = eval("long.toml", &long);
    bad(&o, &["long.toml", "more than 10000 episodes"]);
    assert!(!out.exists());
}

#[test]
fn a_time_out_that_the_optimal_time_outlasts_does_not_score_sgt_1() {
    let dir = tempfile::tempdir().unwrap();
    // 90 m x 90 m, empty: the diagonal is 124 m, OT 62 s, past the 50 s limit
    let map = ros_map(dir.path(), "open90", 900, 900, |_, _| false);
    let sc = scenario(dir.path(), &map, [1.0, 1.0, 0.785], [89.0, 89.0], 1.0);
    for preset in ["original", "fixed"] {
        let out = dir.path().join(format!("e-{preset}"));
        ok(replan(&[
            "--quiet",
            "eval",
            "--scenario",
            p(&sc),
            "--strategy",
            "no-replan",
            "--preset",
            preset,
            "--episodes",
            "1",
            "--out",
            p(&out),
        ]));
        let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
        assert_eq!(column(&csv, "outcome"), ["timeout"], "{csv}");
        let ot: f64 = column(&csv, "ot_s")[0].parse().unwrap();
        let at: f64 = column(&csv, "at_s")[0].parse().unwrap();
        assert!(ot > at, "OT {ot} AT {at}");
        let sgt: f64 = column(&csv, "sgt")[0].parse().unwrap();
        assert!(sgt < 1.0, "{preset}: SGT {sgt} for a time-out");
        assert_eq!(sgt, 0.25, "{preset}");
    }
}

#[test]
fn a_walled_off_goal_is_refused_from_the_static_map() {
    let dir = tempfile::tempdir().unwrap();
    // 30 m floor, a closed wall 0.3 m thick around the square [12, 18] x [12, 18] m
    let wall = |i: usize, j: usize| {
        let ring = |k: usize| (120..=180).contains(&k);
        let edge = |k: usize| (120..123).contains(&k) || (178..=180).contains(&k);
        ring(i) && ring(j) && (edge(i) || edge(j))
    };
    let map = ros_map(dir.path(), "walled", 300, 300, wall);
    let sc = scenario(dir.path(), &map, [2.0, 2.0, 0.0], [15.0, 15.0], 0.1);
    let out = dir.path().join("e");
    bad(
        &replan(&[
            "eval",
            "--scenario",
            p(&sc),
            "--strategy",
            "no-replan",
            "--episodes",
            "1",
            "--out",
            p(&out),
        ]),
        &["none of its 1 goal candidates is reachable", "walled"],
    );
    assert!(!out.exists());
    let set = dir.path().join("s.toml");
    bad(
        &replan(&[
            "scenarios",
            "--scenario",
            p(&sc),
            "--episodes",
            "1",
            "--out",
            p(&set),
        ]),
        &["reachable"],
    );
    assert!(!set.exists());
    let o = replan(&["plan", "--map", p(&map), "--from", "2,2", "--to", "15,15"]);
    bad(&o, &["--to 15,15: unreachable from --from 2,2"]);
    // --json still prints the report, then fails
    let o = replan(&[
        "plan",
        "--map",
        p(&map),
        "--from",
        "2,2",
        "--to",
        "15,15",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"success\":false"));
    // outside the wall the same map plans and evaluates
    ok(replan(&[
        "plan",
        "--map",
        p(&map),
        "--from",
        "2,2",
        "--to",
        "25,25",
    ]));
    let open = scenario(dir.path(), &map, [2.0, 2.0, 0.0], [25.0, 25.0], 0.1);
    ok(replan(&[
        "--quiet",
        "eval",
        "--scenario",
        p(&open),
        "--strategy",
        "no-replan",
        "--episodes",
        "1",
        "--out",
        p(&out),
    ]));
}

#[test]
fn dataset_csv_values_are_the_npz_values_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, npz) = (dir.path().join("d.csv"), dir.path().join("d.npz"));
    for f in [&csv, &npz] {
        ok(replan(&[
            "--quiet",
            "dataset",
            "--map",
            "9",
            "--strategy",
            "oracle:continue=time-based:horizon=10",
            "--episodes",
            "1",
            "--out",
            p(f),
        ]));
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let bytes = std::fs::read(&npz).unwrap();
    for name in ["keep_value", "replan_value"] {
        let from_csv: Vec<f64> = column(&text, name)
            .iter()
            .map(|v| v.parse().unwrap())
            .collect();
        let from_npz = npy_f64(&bytes, &format!("{name}.npy"));
        assert!(!from_csv.is_empty());
        assert_eq!(from_csv.len(), from_npz.len());
        for (a, b) in from_csv.iter().zip(&from_npz) {
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{name}: {a} vs {b}"
            );
        }
    }
}

/// The float64 array `name` of a stored (uncompressed) .npz.
fn npy_f64(zip: &[u8], name: &str) -> Vec<f64> {
    let at = zip
        .windows(name.len())
        .position(|w| w == name.as_bytes())
        .unwrap();
    let magic = at
        + zip[at..]
            .windows(6)
            .position(|w| w == b"\x93NUMPY")
            .unwrap();
    let hlen = u16::from_le_bytes([zip[magic + 8], zip[magic + 9]]) as usize;
    let header = std::str::from_utf8(&zip[magic + 10..magic + 10 + hlen]).unwrap();
    assert!(header.contains("'<f8'"), "{header}");
    let n: usize = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let data = &zip[magic + 10 + hlen..magic + 10 + hlen + 8 * n];
    data.chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
