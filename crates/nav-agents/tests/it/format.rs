//! The committed scenario files, parsing, and one-line errors naming file and field.

use nav_agents::{MapRef, MotionModel, Scenario, ScenarioError};
use std::path::PathBuf;

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../experiments/scenarios")
}

#[test]
fn committed_files_equal_the_builtins() {
    for name in ["nine_pillar", "sixteen_pillar", "twenty_five_pillar"] {
        let path = scenarios_dir().join(format!("{name}.toml"));
        let parsed = Scenario::from_toml_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(Some(parsed), Scenario::builtin(name), "{name}");
    }
}

#[test]
fn omitted_fields_take_the_paper_defaults() {
    let s = Scenario::from_toml_str(
        "name = \"mini\"\nmap = 16\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[24.0, 24.0]]\n",
    )
    .unwrap();
    let full = Scenario::builtin("sixteen_pillar").unwrap();
    assert_eq!(s.obstacles, full.obstacles);
    assert_eq!(s.min_path_length_ratio, 1.0);
    assert_eq!(s.required_path_length_m(25.0), 25.0);
    // Partial obstacle tables keep the other defaults; original model names are aliases.
    let s = Scenario::from_toml_str(
        "name = \"m\"\nmap = \"maps/floor.yaml\"\nstart_candidates = [[1.0, 1.0, 0.0]]\n\
         goal_candidates = [[2.0, 2.0]]\n[obstacles]\ncount = 3\nmodels = [\"reactive_stop_model\"]\n",
    )
    .unwrap();
    assert_eq!(s.obstacles.count, 3);
    assert_eq!(s.obstacles.vx, [-1.0, 1.0]);
    assert_eq!(s.obstacles.models, vec![MotionModel::ReactiveStop]);
    assert_eq!(s.map, MapRef::Path("maps/floor.yaml".into()));
    assert_eq!(
        s.map.resolve(std::path::Path::new("/exp")),
        Some(PathBuf::from("/exp/maps/floor.yaml"))
    );
}

#[test]
fn toml_round_trip_is_lossless() {
    for name in nav_agents::BUILTIN_SCENARIOS {
        let s = Scenario::builtin(name).unwrap();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml_str(&text).unwrap(), s, "{text}");
    }
}

/// Parses `body` as a file and returns the single-line error message.
#[track_caller]
fn error_of(body: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, body).unwrap();
    let e = Scenario::from_toml_file(&path).unwrap_err();
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "not one line: {msg}");
    assert!(msg.contains("bad.toml"), "file not named: {msg}");
    msg
}

const HEAD: &str = "name = \"t\"\nmap = 16\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[2.0, 2.0]]\n";

#[test]
fn parse_errors_name_file_line_and_field() {
    let m = error_of(&format!("{HEAD}[obstacles]\ncout = 3\n"));
    assert!(m.contains("cout") && m.contains("line 6"), "{m}");
    let m = error_of(&format!(
        "{HEAD}[obstacles]\nmodels = [\"point-mass\", \"walker\"]\n"
    ));
    assert!(
        m.contains("walker") && m.contains("models") && m.contains("social-force"),
        "{m}"
    );
    let m = error_of(&format!("{HEAD}[obstacles]\ncount = \"ten\"\n"));
    assert!(m.contains("count"), "{m}");
    let m = error_of("name = \"t\"\nmap = 16\ngoal_candidates = [[2.0, 2.0]]\n");
    assert!(m.contains("start_candidates"), "{m}");
    let m = error_of(
        "name = \"t\"\nmap = -3\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[2.0, 2.0]]\n",
    );
    assert!(m.contains("map") && m.contains("pillar count"), "{m}");
    let m = error_of(
        "name = \"t\"\nmap = 16\nstart_candidates = [[1.0, 1.0]]\ngoal_candidates = [[2.0, 2.0]]\n",
    );
    assert!(m.contains("start_candidates"), "{m}");
}

#[test]
fn validation_errors_name_the_field() {
    let cases = [
        (
            format!("{HEAD}[obstacles]\nvx = [1.0, -1.0]\n"),
            "obstacles.vx",
        ),
        (
            format!("{HEAD}[obstacles]\ncount = 101\n"),
            "obstacles.count",
        ),
        (
            format!("{HEAD}[obstacles]\nradius_m = 0.0\n"),
            "obstacles.radius_m",
        ),
        (
            format!("{HEAD}[obstacles]\nmodels = []\n"),
            "obstacles.models",
        ),
        (
            format!("{HEAD}min_path_length_ratio = -1.0\n"),
            "min_path_length_ratio",
        ),
        (HEAD.replace("map = 16", "map = 17"), "map"),
        (HEAD.replace("[[2.0, 2.0]]", "[]"), "goal_candidates"),
        (HEAD.replace("[[1.0, 1.0, 0.0]]", "[]"), "start_candidates"),
        (HEAD.replace("\"t\"", "\"\""), "name"),
    ];
    for (body, field) in cases {
        let m = error_of(&body);
        assert!(m.contains(&format!("field `{field}`")), "{field}: {m}");
    }
    // 100 is still allowed, and so is 0 (the obs0 variant).
    assert!(Scenario::from_toml_str(&format!("{HEAD}[obstacles]\ncount = 100\n")).is_ok());
    assert!(Scenario::from_toml_str(&format!("{HEAD}[obstacles]\ncount = 0\n")).is_ok());
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = Scenario::from_toml_file("/nonexistent/dir/s.toml").unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/dir/s.toml"));
}
