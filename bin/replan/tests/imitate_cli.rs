//! `replan imitate` with the real binary: bad input (one line, exit 2, nothing written), a run
//! whose model loads as `--strategy dqn`, and SIGKILL / SIGTERM then `--resume` ending with
//! the bytes of an uninterrupted run.

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn replan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .env_remove("RAYON_NUM_THREADS")
        .args(args)
        .output()
        .expect("run replan")
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .env_remove("RAYON_NUM_THREADS")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn replan")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn one_error_line(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    e
}

/// A small run of a rule teacher on 9 pillars into `out`; `extra` flags replace the defaults
/// of the same name.
fn args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let defaults: [(&str, &str); 7] = [
        ("--map", "9"),
        ("--teacher", "distance-based"),
        ("--iterations", "3"),
        ("--episodes-per-iteration", "4"),
        ("--epochs", "3"),
        ("--history", "2"),
        ("--seed", "11"),
    ];
    let mut v = vec!["--quiet", "imitate", "--out", out];
    for (flag, value) in defaults {
        if !extra.contains(&flag) {
            v.extend([flag, value]);
        }
    }
    v.extend_from_slice(extra);
    v
}

#[test]
fn bad_imitation_input_is_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let under_file = file.join("run");
    let bad_toml = dir.path().join("bad.toml");
    std::fs::write(&bad_toml, "iteratons = 3\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (args(o, &["--teacher", "psychic"]), "--teacher"),
        (args(o, &["--iterations", "0"]), "iterations"),
        (args(o, &["--history", "99"]), "history"),
        (args(o, &["--beta", "2"]), "beta"),
        (args(o, &["--loss", "hinge"]), "--loss"),
        (args(o, &["--loss", "regret"]), "scores both actions"),
        (args(o, &["--teacher", "oracle:horizon=5"]), "horizon"),
        (args(o, &["--resume"]), "no imitation run to resume"),
        (
            args(o, &["--config", bad_toml.to_str().unwrap()]),
            "bad.toml",
        ),
    ];
    for (a, says) in cases {
        let e = one_error_line(&replan(&a));
        assert!(e.contains(says), "{a:?}: {e}");
        assert!(!out.exists(), "{a:?} wrote {}", out.display());
    }
    let e = one_error_line(&replan(&args(under_file.to_str().unwrap(), &[])));
    assert!(e.contains("--out") && e.contains("cannot write"), "{e}");
    // An existing folder of something else is neither used nor replaced.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let e = one_error_line(&replan(&args(o, &[])));
    assert!(e.contains("--force"), "{e}");
    let e = one_error_line(&replan(&args(o, &["--force"])));
    assert!(e.contains("not an imitation folder"), "{e}");
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
}

#[test]
fn the_student_loads_as_a_dqn_and_a_model_of_another_width_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = replan(&args(out.to_str().unwrap(), &["--iterations", "2"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("iterations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let o = replan(&[
        "eval",
        "--map",
        "9",
        "--strategy",
        "dqn",
        "--model",
        out.to_str().unwrap(),
        "--episodes",
        "2",
        "--out",
        dir.path().join("eval").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A network whose input is not 62 (k + 1) wide: one line naming the file.
    let bad = dir.path().join("wide.safetensors");
    write_one_layer_model(&bad, 100);
    let e = one_error_line(&replan(&[
        "eval",
        "--map",
        "9",
        "--strategy",
        "dqn",
        "--model",
        bad.to_str().unwrap(),
        "--episodes",
        "1",
        "--out",
        dir.path().join("eval2").to_str().unwrap(),
    ]));
    assert!(
        e.contains("wide.safetensors") && e.contains("62 (k + 1)"),
        "{e}"
    );
}

/// A safetensors file with one linear layer `q_net.q_net.0` of `inputs` inputs and 2 outputs.
fn write_one_layer_model(path: &Path, inputs: usize) {
    let w = 2 * inputs * 4;
    let header = format!(
        "{{\"q_net.q_net.0.bias\":{{\"dtype\":\"F32\",\"shape\":[2],\"data_offsets\":[0,8]}},\"q_net.q_net.0.weight\":{{\"dtype\":\"F32\",\"shape\":[2,{inputs}],\"data_offsets\":[8,{}]}}}}",
        8 + w
    );
    let mut bytes = (header.len() as u64).to_le_bytes().to_vec();
    bytes.extend(header.as_bytes());
    bytes.extend(vec![0u8; 8 + w]);
    std::fs::write(path, bytes).unwrap();
}

fn wait_for(what: &str, cond: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(300), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn killed_and_stopped_runs_resume_to_the_uninterrupted_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    let o = replan(&args(full.to_str().unwrap(), &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    for (signal, code) in [("-KILL", None), ("-TERM", Some(143))] {
        let part = dir.path().join(format!("part{signal}"));
        let p = part.to_str().unwrap();
        let child = spawn(&args(p, &[]));
        wait_for("the first iteration", || {
            part.join("imitate.json").is_file()
        });
        let st = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let o = child.wait_with_output().unwrap();
        if let Some(c) = code {
            // The run may have finished before the signal came; else it says how to go on.
            if !o.status.success() {
                assert_eq!(o.status.code(), Some(c), "{}", stderr(&o));
                assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
            }
        }
        let o = replan(&args(p, &["--resume"]));
        assert!(o.status.success(), "{signal}: {}", stderr(&o));
        for f in [
            "model.safetensors",
            "dataset.safetensors",
            "iterations/02/student.safetensors",
        ] {
            assert!(
                read(&full.join(f)) == read(&part.join(f)),
                "{signal}: {f} differs"
            );
        }
        // Other settings on resume are refused, naming the state file.
        let e = one_error_line(&replan(&args(p, &["--resume", "--epochs", "4"])));
        assert!(e.contains("imitate.json"), "{e}");
    }
}

#[test]
fn a_second_identical_imitation_is_copied_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let o = Command::new(env!("CARGO_BIN_EXE_replan"))
            .env("REPLAN_CACHE", &cache)
            .env_remove("RAYON_NUM_THREADS")
            .args(args(
                out.to_str().unwrap(),
                &[&["--iterations", "2"], extra].concat(),
            ))
            .output()
            .expect("run replan");
        assert!(o.status.success(), "{}", stderr(&o));
        (String::from_utf8_lossy(&o.stdout).into_owned(), out)
    };
    let (log, a) = run("a", &[]);
    assert!(log.contains("finished"), "{log}");
    let (log, b) = run("b", &[]);
    assert!(
        log.contains("the same imitation of distance-based is in the cache"),
        "{log}"
    );
    for f in ["model.safetensors", "iterations.csv", "imitate.json"] {
        assert!(read(&a.join(f)) == read(&b.join(f)), "{f} differs");
    }
    // A copy is a finished run: resuming it has nothing to do.
    let (log, _) = run("b", &["--resume"]);
    assert!(log.contains("finished: 2 iterations"), "{log}");
    // --no-cache runs; another seed is another run.
    let (log, c) = run("c", &["--no-cache"]);
    assert!(!log.contains("in the cache"), "{log}");
    assert!(read(&a.join("model.safetensors")) == read(&c.join("model.safetensors")));
    let (log, _) = run("d", &["--seed", "12"]);
    assert!(!log.contains("in the cache"), "{log}");
}
