//! End-to-end tests of settings precedence (default < file < flag), of input validation before
//! anything is written, and of corrupt sweep job files.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn replan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .args(args)
        .env_remove("RAYON_NUM_THREADS")
        .env_remove("REPLAN_SHARED")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SLURM_ARRAY_TASK_MIN")
        .output()
        .expect("run replan")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit code 2 and one stderr line containing every `needle`.
fn bad(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

const NINE: &str = "name = \"mine\"\nmap = 9\nstart_candidates = [[1.0, 1.0, -0.75], [24.0, 24.0, 2.25]]\ngoal_candidates = [[1.0, 24.0], [24.0, 1.0]]\n";

#[test]
fn a_scenario_file_gives_the_map_a_flag_wins_and_a_contradiction_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = write(tmp.path(), "nine.toml", NINE);
    let out = tmp.path().join("file");
    let base = [
        "--quiet",
        "eval",
        "--strategy",
        "no-replan",
        "--scenario",
        s(&sc),
        "--episodes",
        "2",
    ];
    let mut args = base.to_vec();
    args.extend(["--out", s(&out)]);
    let table = ok(&replan(&args));
    assert!(
        table.contains("### Map 9, dijkstra + dwa (2 episodes)"),
        "{table}"
    );
    let cfg = fs::read_to_string(out.join("config.resolved.toml")).unwrap();
    // Each value with its source: the scenario file's map, the flag's episodes, the default preset.
    for needle in [
        "[settings.map]\nvalue = [\"9\"]\nfrom = \"file ",
        "[settings.episodes]\nvalue = 2\nfrom = \"flag\"",
        "[settings.preset]\nvalue = \"original\"\nfrom = \"default\"",
        "name = \"mine\"",
    ] {
        assert!(cfg.contains(needle), "{needle:?} not in\n{cfg}");
    }
    let csv = fs::read_to_string(out.join("episodes.csv")).unwrap();
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.starts_with("0,9,") || l.starts_with("1,9,")),
        "{csv}"
    );
    // The same map as a flag is fine; another map is refused before anything is written.
    let same = tmp.path().join("same");
    let mut args = base.to_vec();
    args.extend(["--map", "9", "--out", s(&same)]);
    ok(&replan(&args));
    let other = tmp.path().join("other");
    let mut args = base.to_vec();
    args.extend(["--map", "16", "--out", s(&other)]);
    bad(
        &replan(&args),
        &["--map 16 contradicts map = 9", "nine.toml"],
    );
    assert!(!other.exists());
}

#[test]
fn range_and_input_errors_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = s(&out);
    let outside = write(
        tmp.path(),
        "outside.toml",
        &NINE.replace("[24.0, 1.0]]", "[30.0, 1.0]]"),
    );
    let nan = write(
        tmp.path(),
        "nan.toml",
        &NINE.replace("[24.0, 1.0]]", "[nan, 1.0]]"),
    );
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![
                "eval",
                "--seed",
                "18446744073709551615",
                "--episodes",
                "2",
                "--out",
                o,
            ],
            vec!["--seed/--episodes", "overflow"],
        ),
        (
            vec!["eval", "--episodes", "5000000", "--out", o],
            vec!["--seed/--episodes", "5000000", "1000000"],
        ),
        (
            vec!["eval", "--episodes", "0", "--out", o],
            vec!["--seed/--episodes", "at least 1"],
        ),
        (
            vec!["eval", "--map", "9,16,9", "--episodes", "1", "--out", o],
            vec!["--map 9,16,9", "9 listed twice"],
        ),
        (
            vec![
                "eval",
                "--scenario",
                s(&outside),
                "--episodes",
                "1",
                "--out",
                o,
            ],
            vec!["goal_candidates[1] = [30.0, 1.0] lies outside map 9"],
        ),
        (
            vec!["eval", "--scenario", s(&nan), "--episodes", "1", "--out", o],
            vec!["nan.toml", "goal_candidates[1]", "not finite"],
        ),
        (
            vec!["--threads", "100000", "eval", "--episodes", "1", "--out", o],
            vec!["--threads 100000", "1024"],
        ),
        (
            vec!["eval", "--preset", "paper", "--episodes", "1", "--out", o],
            vec!["--preset", "paper"],
        ),
    ];
    for (args, needles) in cases {
        let r = replan(&args);
        bad(&r, &needles);
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
    let exp = write(
        tmp.path(),
        "e.toml",
        "name = \"e\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisodes = 2\n",
    );
    for (flag, value, needle) in [
        ("--episodes", "0", "at least 1"),
        ("--episodes", "2000000", "1000000"),
        ("--train-timesteps", "0", "expected 1 to"),
    ] {
        let r = replan(&["sweep", "--experiment", s(&exp), "--out", o, flag, value]);
        bad(&r, &[flag, needle]);
        assert!(!out.exists(), "sweep {flag} {value} wrote {o}");
    }
    let huge = write(
        tmp.path(),
        "h.toml",
        "name = \"h\"\nmaps = [16]\nstrategies = [{ train = { envs = 100000 } }]\n",
    );
    bad(
        &replan(&["sweep", "--experiment", s(&huge), "--out", o]),
        &["h.toml", "strategies[0].train.envs", "100000"],
    );
    assert!(!out.exists());
}

#[test]
fn a_corrupt_sweep_job_file_is_an_error_not_a_smaller_table() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = write(
        tmp.path(),
        "e.toml",
        "name = \"e\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisodes = 3\n",
    );
    let out = tmp.path().join("sweep");
    let run = || {
        replan(&[
            "--quiet",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&out),
        ])
    };
    ok(&run());
    let csv = out.join("jobs/eval-16-dijkstra-dwa-no-replan/episodes.csv");
    let text = fs::read_to_string(&csv).unwrap();
    let cut: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    fs::write(&csv, cut).unwrap();
    bad(&run(), &["episodes.csv", "2 episodes, expected 3", "rerun"]);
    bad(
        &replan(&["table", s(&out)]),
        &["episodes.csv", "2 episodes, expected 3"],
    );
    // Deleting the job folder reruns it and gives the table again.
    fs::remove_dir_all(csv.parent().unwrap()).unwrap();
    let md = ok(&run());
    assert!(md.contains("(3 episodes)"), "{md}");
    assert!(
        fs::read_to_string(out.join("config.resolved.toml"))
            .unwrap()
            .contains("[settings.episodes]")
    );
}

#[test]
fn a_yaml_map_without_a_scenario_gets_one_from_its_size() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("floor");
    ok(&replan(&["map", "export", "--map", "16", "--out", s(&dir)]));
    let out = tmp.path().join("eval");
    let yaml = dir.join("map.yaml");
    ok(&replan(&[
        "--quiet",
        "eval",
        "--map",
        s(&yaml),
        "--strategy",
        "no-replan",
        "--episodes",
        "1",
        "--out",
        s(&out),
    ]));
    let cfg = fs::read_to_string(out.join("config.resolved.toml")).unwrap();
    assert!(cfg.contains("name = \"derived_floor\""), "{cfg}");
    assert!(
        cfg.contains("[1.0, 24.0]") || cfg.contains("[\n    1.0,\n    24.0,\n]"),
        "{cfg}"
    );
}

/// `replan scenarios` follows the same map rule as `eval` and `train`: the scenario file's map
/// unless `--map` is given, and a contradicting `--map` is an error that writes nothing.
#[test]
fn scenarios_take_the_scenario_files_map() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = write(tmp.path(), "nine.toml", NINE);
    let set = tmp.path().join("set.toml");
    let args = [
        "--quiet",
        "scenarios",
        "--scenario",
        s(&sc),
        "--episodes",
        "1",
    ];
    let mut a = args.to_vec();
    a.extend(["--out", s(&set)]);
    ok(&replan(&a));
    let text = fs::read_to_string(&set).unwrap();
    assert!(text.contains("map = 9"), "{text}");
    let other = tmp.path().join("other.toml");
    let mut a = args.to_vec();
    a.extend(["--map", "16", "--out", s(&other)]);
    bad(&replan(&a), &["--map 16 contradicts map = 9", "nine.toml"]);
    assert!(!other.exists());
}

/// `replan tune` records every setting and its source in `config.resolved.toml`, as `eval` and
/// `sweep` do: a flag given is `flag`, a value not given `default`.
#[test]
fn tune_records_each_setting_and_its_source() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("tune");
    ok(&replan(&[
        "--quiet",
        "tune",
        "--strategy",
        "nav2-path-expiring",
        "--param",
        "seconds=5",
        "--episodes",
        "1",
        "--seed",
        "3",
        "--out",
        s(&out),
    ]));
    let text = fs::read_to_string(out.join("config.resolved.toml")).unwrap();
    let cfg: toml::Table = text.parse().unwrap();
    assert_eq!(cfg["command"].as_str(), Some("tune"), "{text}");
    let set = &cfg["settings"];
    for (name, value, from) in [
        ("episodes", toml::Value::Integer(1), "flag"),
        ("seed", toml::Value::Integer(3), "flag"),
        ("map", toml::Value::String("16".into()), "default"),
        ("global", toml::Value::String("dijkstra".into()), "default"),
        ("preset", toml::Value::String("original".into()), "default"),
        (
            "strategy",
            toml::Value::String("nav2-path-expiring".into()),
            "flag",
        ),
    ] {
        assert_eq!(set[name]["value"], value, "{name} in {text}");
        assert_eq!(set[name]["from"].as_str(), Some(from), "{name} in {text}");
    }
    assert!(out.join("tune.md").exists());
}
