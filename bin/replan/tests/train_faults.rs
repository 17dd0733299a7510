//! `replan train` under faults, with the real binary: SIGTERM and SIGKILL during training then
//! `--resume`, `--force` then `--resume`, contradicting flags, settings precedence, and input
//! errors that write nothing. Tiny runs on the 4-pillar map (2 envs, short warm-up).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A small DqnConfig: training starts early and is cheap, a progress row every 20 transitions.
const SMALL: &str = "seed = 3\nlearning_starts = 40\nbatch_size = 16\ngradient_steps = 2\n\
target_update_interval = 40\nlog_interval = 20\nnet_arch = [16, 16]\n";

fn replan() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_replan"));
    c.env("REPLAN_CACHE", "off");
    c.env_remove("RAYON_NUM_THREADS");
    c
}

fn run(args: &[&str]) -> Output {
    replan().args(args).output().expect("run replan")
}

fn spawn(args: &[&str]) -> Child {
    replan()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn replan")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

struct Work {
    _tmp: tempfile::TempDir,
    root: PathBuf,
    config: PathBuf,
}

fn work() -> Work {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().to_path_buf();
    let config = root.join("small.toml");
    std::fs::write(&config, SMALL).unwrap();
    Work {
        _tmp: tmp,
        root,
        config,
    }
}

/// `train --map 4 --envs 2 --buffer 400 --config small.toml --timesteps T --out DIR` + extra.
fn train_args(w: &Work, out: &Path, timesteps: &str, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "--quiet",
        "--threads",
        "2",
        "train",
        "--map",
        "4",
        "--envs",
        "2",
        "--buffer",
        "400",
        "--config",
        s(&w.config),
        "--timesteps",
        timesteps,
        "--out",
        s(out),
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    v.extend(extra.iter().map(|x| x.to_string()));
    v
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn resume(dir: &Path, extra: &[&str]) -> Output {
    let mut v = vec!["--quiet", "--threads", "2", "train", "--resume", s(dir)];
    v.extend(extra);
    run(&v)
}

fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(120), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// time/total_timesteps of every progress.csv row.
fn progress_steps(dir: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(dir.join("progress.csv")).unwrap_or_default();
    text.lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(6)?.parse().ok())
        .collect()
}

fn assert_monotonic(dir: &Path, last: u64) {
    let t = progress_steps(dir);
    assert!(t.windows(2).all(|w| w[0] < w[1]), "not monotonic: {t:?}");
    assert_eq!(t.last(), Some(&last), "{t:?}");
}

fn checkpoint(dir: &Path) -> Option<serde_json::Value> {
    let bytes = std::fs::read(dir.join("checkpoint.json")).ok()?;
    serde_json::from_slice(&bytes).ok()
}

fn ckpt_steps(dir: &Path) -> u64 {
    checkpoint(dir).map_or(0, |c| c["counters"]["num_timesteps"].as_u64().unwrap())
}

fn kill(child: &Child, signal: &str) {
    let st = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
}

fn one_error_line(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    e
}

/// progress.csv without the wall-clock column time/fps.
fn rows_without_fps(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("progress.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(5);
            f.join(",")
        })
        .collect()
}

#[test]
fn sigterm_checkpoints_exits_143_and_resume_finishes() {
    let w = work();
    let out = w.root.join("run");
    let args = train_args(&w, &out, "2000", &["--checkpoint-every", "0"]);
    let child = spawn(&refs(&args));
    wait_for("two progress rows", || progress_steps(&out).len() >= 2);
    kill(&child, "-TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "stderr: {}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("SIGTERM") && e.contains("--resume"), "{e}");
    let c = checkpoint(&out).expect("checkpoint written on SIGTERM");
    assert!(!c["resume"].is_null() && c["finished"] == false, "{c}");
    let at = ckpt_steps(&out);
    assert!(at > 0 && at < 2000, "{at}");
    assert!(progress_steps(&out).iter().all(|&t| t <= at));

    // a flag that contradicts the saved run is refused; one that agrees is fine
    let e = one_error_line(&resume(&out, &["--seed", "9"]));
    assert!(e.contains("--seed 9") && e.contains("seed = 3"), "{e}");
    let e = one_error_line(&resume(&out, &["--map", "9"]));
    assert!(e.contains("--map 9") && e.contains("map = 4"), "{e}");
    assert_eq!(ckpt_steps(&out), at, "a refused resume must not train");

    let o = resume(&out, &["--timesteps", "2000", "--map", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = checkpoint(&out).unwrap();
    assert!(c["finished"] == true && c["resume"].is_null(), "{c}");
    assert_eq!(ckpt_steps(&out), 2000);
    assert_monotonic(&out, 2000);
    assert_eq!(progress_steps(&out).len(), 2000 / 20);
    // resuming a finished run is a no-op
    let o = resume(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("already finished"));
}

/// SIGKILL gives no chance to save: the resume starts from the last periodic checkpoint, drops
/// the progress rows written after it, and ends bit-identical to an uninterrupted run.
#[test]
fn sigkill_resumes_from_the_periodic_checkpoint_bit_identically() {
    let w = work();
    let (killed, full) = (w.root.join("killed"), w.root.join("full"));
    let extra = ["--checkpoint-every", "200"];
    let mut child = spawn(&refs(&train_args(&w, &killed, "1600", &extra)));
    // killed after the first periodic checkpoint, with progress rows beyond it
    wait_for("a periodic checkpoint and rows after it", || {
        let at = ckpt_steps(&killed);
        at >= 200 && progress_steps(&killed).last().is_some_and(|&t| t > at + 40)
    });
    child.kill().unwrap(); // SIGKILL
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), None, "killed by a signal");
    let at = ckpt_steps(&killed);
    assert!(at < 1600, "the run finished before the kill ({at})");
    assert!(progress_steps(&killed).last().unwrap() > &at);

    let o = resume(&killed, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_monotonic(&killed, 1600);

    let o = run(&refs(&train_args(&w, &full, "1600", &extra)));
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = |d: &Path| std::fs::read(d.join("model.safetensors")).unwrap();
    assert_eq!(
        bytes(&killed),
        bytes(&full),
        "weights differ from the uninterrupted run"
    );
    assert_eq!(rows_without_fps(&killed), rows_without_fps(&full));
    let (a, b) = (checkpoint(&killed).unwrap(), checkpoint(&full).unwrap());
    assert_eq!(a["counters"], b["counters"]);
    // a finished run keeps no resume state
    let states = std::fs::read_dir(&killed)
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            n.to_string_lossy().starts_with("resume-")
        })
        .count();
    assert_eq!(states, 0);
}

/// `--force` clears the old run: a new run killed before its first checkpoint cannot be
/// "resumed" into the old run's checkpoint.
#[test]
fn force_then_resume_never_continues_the_old_run() {
    let w = work();
    let out = w.root.join("run");
    let mut old = spawn(&refs(&train_args(&w, &out, "2000", &[])));
    wait_for("old run progress", || progress_steps(&out).len() >= 2);
    kill(&old, "-TERM");
    assert_eq!(old.wait().unwrap().code(), Some(143));
    assert!(checkpoint(&out).is_some());

    let no_ckpt = ["--force", "--seed", "4", "--checkpoint-every", "0"];
    let mut new = spawn(&refs(&train_args(&w, &out, "2000", &no_ckpt)));
    wait_for("new run progress", || {
        std::fs::read_to_string(out.join("train.resolved.toml"))
            .is_ok_and(|t| t.contains("seed = 4"))
            && !progress_steps(&out).is_empty()
    });
    new.kill().unwrap();
    new.wait().unwrap();
    assert!(
        checkpoint(&out).is_none(),
        "the old checkpoint survived --force"
    );
    let e = one_error_line(&resume(&out, &[]));
    assert!(e.contains("no checkpoint"), "{e}");
}

#[test]
fn settings_precedence_default_file_flag() {
    let w = work();
    let cfg = w.root.join("c.toml");
    std::fs::write(&cfg, format!("{SMALL}total_timesteps = 60\nn_envs = 3\n")).unwrap();
    let out = w.root.join("a");
    // seed 3 and 60 transitions from the file, 2 envs from the flag, the rest default
    let o = run(&[
        "--quiet",
        "train",
        "--map",
        "4",
        "--config",
        s(&cfg),
        "--envs",
        "2",
        "--buffer",
        "400",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("train.resolved.toml")).unwrap();
    let t: toml::Table = text.parse().unwrap();
    let (dqn, prov) = (&t["dqn"], &t["provenance"]);
    assert_eq!(dqn["seed"].as_integer(), Some(3));
    assert_eq!(dqn["total_timesteps"].as_integer(), Some(60));
    assert_eq!(dqn["n_envs"].as_integer(), Some(2));
    assert_eq!(dqn["gamma"].as_float(), Some(0.99));
    assert_eq!(t["map"].as_str(), Some("4"));
    for (k, src) in [
        ("dqn.seed", "file"),
        ("dqn.total_timesteps", "file"),
        ("dqn.n_envs", "flag"),
        ("dqn.buffer_size", "flag"),
        ("dqn.gamma", "default"),
        ("map", "flag"),
        ("env.global", "default"),
        ("scenario", "default"),
    ] {
        assert_eq!(prov[k].as_str(), Some(src), "{k} in {text}");
    }
    assert_eq!(ckpt_steps(&out), 60);
    // a flag beats the file
    let out = w.root.join("b");
    let o = run(&[
        "--quiet",
        "train",
        "--map",
        "4",
        "--config",
        s(&cfg),
        "--envs",
        "2",
        "--buffer",
        "400",
        "--seed",
        "5",
        "--timesteps",
        "40",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t: toml::Table = std::fs::read_to_string(out.join("train.resolved.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(t["dqn"]["seed"].as_integer(), Some(5));
    assert_eq!(t["provenance"]["dqn.seed"].as_str(), Some("flag"));
    assert_eq!(ckpt_steps(&out), 40);
}

#[test]
fn bad_run_settings_are_one_line_errors_that_write_nothing() {
    let w = work();
    let out = w.root.join("never");
    for (extra, needle) in [
        (vec!["--timesteps", "0"], "--timesteps 0"),
        (vec!["--envs", "1000000"], "--envs 1000000"),
        (vec!["--buffer", "999999999999"], "--buffer 999999999999"),
        (vec!["--replay", "fifo"], "--replay fifo"),
    ] {
        let mut args = vec!["train", "--map", "4", "--out", s(&out)];
        args.extend(extra);
        let e = one_error_line(&run(&args));
        assert!(e.contains(needle), "{e}");
        assert!(!out.exists(), "{needle}: wrote {}", out.display());
    }
    let bad = w.root.join("bad.toml");
    std::fs::write(&bad, "n_envs = 0\n").unwrap();
    let e = one_error_line(&run(&["train", "--config", s(&bad), "--out", s(&out)]));
    assert!(e.contains("bad.toml: n_envs = 0"), "{e}");
    assert!(!out.exists());
}
