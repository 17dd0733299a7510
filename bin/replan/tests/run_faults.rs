//! Run-level faults with the real binary: a damaged training-cache entry is found and trained
//! again (`--cache-only` refuses instead), a model whose training did not finish is refused, a
//! killed sweep continues its trainings from their checkpoints, a closed stdout ends quietly,
//! `compare` reads sweep folders, permission errors are one line with one exit code, and an
//! infeasible scenario is one line and leaves no folder. Tiny runs on the 4-pillar map.

use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// A small DqnConfig: training starts early and is cheap, a progress row every 20 transitions.
const SMALL: &str = "seed = 3\nlearning_starts = 40\nbatch_size = 16\ngradient_steps = 2\n\
target_update_interval = 40\nlog_interval = 20\nnet_arch = [16, 16]\n";

/// The same settings as a sweep's `train` entry.
const SMALL_ENTRY: &str = "envs = 2, buffer = 400, dqn = { learning_starts = 40, batch_size = 16, \
gradient_steps = 2, target_update_interval = 40, log_interval = 20, net_arch = [16, 16] }";

mod common;
use common::{bad, replan_with, stderr};

fn run_with(cache: &str, args: &[&str]) -> Output {
    replan_with(cache).args(args).output().expect("run replan")
}

fn run(args: &[&str]) -> Output {
    run_with("off", args)
}

fn ok(o: Output) -> String {
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn train_args<'a>(config: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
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
        s(config),
        "--timesteps",
        "200",
        "--out",
        s(out),
    ];
    v.extend(extra);
    v
}

/// The only entry folder of the cache's DQN trainings.
fn only_entry(cache: &Path) -> PathBuf {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(cache.join("train"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    entries.pop().unwrap()
}

#[test]
fn a_damaged_cache_entry_is_one_warning_and_trains_again() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("small.toml");
    std::fs::write(&config, SMALL).unwrap();
    let cache = tmp.path().join("cache");
    let c = s(&cache);
    let (first, second, third) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    // --cache-only with nothing cached: exit 2 naming the entry, nothing trained
    let o = run_with(c, &train_args(&config, &first, &["--cache-only"]));
    bad(&o, &["--cache-only", "no train cache entry", s(&cache)]);
    assert!(!first.join("model.safetensors").exists());

    ok(run_with(c, &train_args(&config, &first, &[])));
    let entry = only_entry(&cache);
    assert!(entry.join("manifest.json").is_file());
    let model = std::fs::read(first.join("model.safetensors")).unwrap();
    // one flipped byte in the cached model
    let mut bytes = std::fs::read(entry.join("model.safetensors")).unwrap();
    let at = bytes.len() - 5;
    bytes[at] ^= 0x40;
    std::fs::write(entry.join("model.safetensors"), &bytes).unwrap();
    // --cache-only refuses the broken entry, naming it and the file
    let o = run_with(c, &train_args(&config, &second, &["--cache-only"]));
    bad(
        &o,
        &["is broken", "model.safetensors does not match", s(&entry)],
    );
    // without it: one warning, the entry is discarded, the run trains again to the same bytes
    let o = run_with(c, &train_args(&config, &second, &["--force"]));
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("warning: training cache entry")
            && err.contains("model.safetensors does not match")
            && err.contains("trains again"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&o.stdout).contains("from the training cache"));
    assert_eq!(
        std::fs::read(second.join("model.safetensors")).unwrap(),
        model
    );
    // the new entry is whole again: a hit, copied without a word, --cache-only accepts it
    assert_eq!(only_entry(&cache), entry);
    let o = run_with(c, &train_args(&config, &third, &["--cache-only"]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    assert_eq!(
        std::fs::read(third.join("model.safetensors")).unwrap(),
        model
    );
    // --cache-only and --no-cache contradict each other
    let o = run_with(
        c,
        &train_args(
            &config,
            &tmp.path().join("d"),
            &["--cache-only", "--no-cache"],
        ),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn an_unfinished_model_is_refused_unless_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("small.toml");
    std::fs::write(&config, SMALL).unwrap();
    let out = tmp.path().join("run");
    ok(run(&train_args(&config, &out, &[])));
    let evaluated = tmp.path().join("eval");
    let eval = |extra: &[&str]| {
        let mut v = vec![
            "--quiet",
            "eval",
            "--map",
            "4",
            "--strategy",
            "dqn",
            "--model",
            s(&out),
            "--episodes",
            "1",
            "--out",
            s(&evaluated),
            "--force",
        ];
        v.extend(extra);
        run(&v)
    };
    ok(eval(&[]));
    // as a training killed half-way leaves it
    let meta = out.join("checkpoint.json");
    let text = std::fs::read_to_string(&meta).unwrap();
    assert!(text.contains("\"finished\": true"), "{text}");
    std::fs::write(
        &meta,
        text.replace("\"finished\": true", "\"finished\": false"),
    )
    .unwrap();
    let o = eval(&[]);
    bad(
        &o,
        &[
            "did not finish",
            "\"finished\": false",
            s(&meta),
            "--allow-unfinished",
            "--resume",
        ],
    );
    let o = eval(&["--out", s(&tmp.path().join("e"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp.path().join("e").exists(), "nothing written");
    ok(eval(&["--allow-unfinished"]));
}

fn checkpoint_steps(dir: &Path) -> Option<(u64, bool)> {
    let bytes = std::fs::read(dir.join("checkpoint.json")).ok()?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    Some((
        v["counters"]["num_timesteps"].as_u64()?,
        v["finished"].as_bool()?,
    ))
}

fn progress_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("progress.csv")).map_or(0, |t| t.lines().count())
}

fn wait_for(what: &str, child: &mut Child, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        if let Ok(Some(st)) = child.try_wait() {
            panic!("the run ended ({st}) before: {what}");
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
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

/// A sweep killed (SIGKILL) during its training, run again, continues the training from its
/// last periodic checkpoint and ends with the bytes of a sweep that was never stopped.
#[test]
fn a_killed_sweep_continues_its_training_byte_identically() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = tmp.path().join("k.toml");
    std::fs::write(
        &exp,
        format!(
            "name = \"k\"\nmaps = [4]\nstrategies = [{{ train = {{ timesteps = 1600, {SMALL_ENTRY} }} }}]\nepisodes = 2\n"
        ),
    )
    .unwrap();
    let sweep = |out: &Path| {
        let mut c = replan_with("off");
        c.args([
            "--quiet",
            "--threads",
            "2",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(out),
            "--checkpoint-every",
            "200",
        ]);
        c
    };
    let (killed, full) = (tmp.path().join("killed"), tmp.path().join("full"));
    let job = "train-4-dijkstra-dwa-dqn-s0";
    let partial = killed.join("jobs").join(format!(".resume-{job}"));
    let mut child = sweep(&killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // killed after a periodic checkpoint, with progress rows beyond it
    wait_for(
        "a periodic checkpoint and rows after it",
        &mut child,
        || {
            checkpoint_steps(&partial).is_some_and(|(t, fin)| {
                t >= 200 && !fin && progress_rows(&partial) > (t / 20) as usize + 3
            })
        },
    );
    child.kill().unwrap(); // SIGKILL
    assert_eq!(child.wait().unwrap().code(), None, "killed by a signal");
    let (at, finished) = checkpoint_steps(&partial).unwrap();
    assert!(!finished && at < 1600, "{at}");

    let log = ok(sweep(&killed).output().unwrap());
    assert!(
        log.contains(&format!("continued from the checkpoint at {at}")),
        "the training started over: {log}"
    );
    ok(sweep(&full).output().unwrap());
    let (a, b) = (killed.join("jobs").join(job), full.join("jobs").join(job));
    for f in ["model.safetensors", "checkpoint.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs from the uninterrupted sweep"
        );
    }
    assert_eq!(rows_without_fps(&a), rows_without_fps(&b));
    for f in ["table.md", "table.tex"] {
        assert_eq!(
            std::fs::read(killed.join(f)).unwrap(),
            std::fs::read(full.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(!partial.exists(), "the resumable folder is committed");
    // a finished job keeps no resume state
    let states = std::fs::read_dir(&a)
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            n.to_string_lossy().starts_with("resume-")
        })
        .count();
    assert_eq!(states, 0);
}

/// Reads one line of stdout, closes the pipe, and expects a quiet end (exit 0 or 141).
fn closed_pipe(args: &[&str]) {
    use std::io::{BufRead, BufReader};
    let mut child = replan_with("off")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    out.read_line(&mut line).unwrap();
    assert!(!line.is_empty(), "{args:?} printed nothing");
    drop(out);
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(
        matches!(o.status.code(), Some(0 | 141)),
        "{args:?}: {:?} {err}",
        o.status
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(err, "", "{args:?}");
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = tmp.path().join("p.toml");
    std::fs::write(
        &exp,
        "name = \"p\"\nmaps = [4, 9]\nstrategies = [\"all\"]\nepisodes = 3\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    closed_pipe(&[
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&out),
        "--jobs",
        "1",
    ]);
    closed_pipe(&["table", s(&out)]);
    closed_pipe(&[
        "--quiet",
        "eval",
        "--map",
        "4",
        "--strategy",
        "all",
        "--episodes",
        "3",
        "--out",
        s(&tmp.path().join("piped-eval")),
    ]);
    closed_pipe(&["map", "stats", "--map", "16"]);
    closed_pipe(&["--help"]);
}

#[test]
fn compare_reads_a_sweep_folder_and_names_the_folder_kinds() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = tmp.path().join("c.toml");
    std::fs::write(
        &exp,
        "name = \"c\"\nmaps = [16]\nstrategies = [\"no-replan\", \"time-based\"]\nepisodes = 2\n",
    )
    .unwrap();
    let out = tmp.path().join("sweep");
    ok(run(&[
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&out),
    ]));
    let evaluated = tmp.path().join("eval");
    ok(run(&[
        "--quiet",
        "eval",
        "--map",
        "16",
        "--strategy",
        "no-replan,time-based",
        "--episodes",
        "2",
        "--out",
        s(&evaluated),
    ]));
    let from_sweep = ok(run(&["compare", "--paper", "1", s(&out)]));
    let from_eval = ok(run(&["compare", "--paper", "1", s(&evaluated)]));
    assert!(from_sweep.contains("time-based"), "{from_sweep}");
    assert_eq!(
        from_sweep, from_eval,
        "the same episodes, the same comparison"
    );
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    bad(
        &run(&["compare", "--paper", "1", s(&empty)]),
        &[
            s(&empty),
            "not a results folder",
            "replan eval",
            "replan sweep",
        ],
    );
}

/// A folder even root cannot create or write in (sysfs), or `None` (and a line) elsewhere.
fn unwritable() -> Option<PathBuf> {
    let dir = PathBuf::from("/sys/replan-test-unwritable");
    if std::fs::create_dir(&dir).is_ok() {
        let _ = std::fs::remove_dir(&dir);
        eprintln!("skipped: /sys is writable here");
        return None;
    }
    if !Path::new("/sys").is_dir() {
        eprintln!("skipped: no /sys");
        return None;
    }
    Some(dir)
}

#[test]
fn permission_errors_are_one_line_and_exit_2_everywhere() {
    let Some(denied) = unwritable() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let exp = tmp.path().join("p.toml");
    std::fs::write(
        &exp,
        "name = \"p\"\nmaps = [4]\nstrategies = [\"no-replan\"]\nepisodes = 1\n",
    )
    .unwrap();
    let file = Path::new("/sys/replan-test.svg");
    let d = s(&denied);
    let cases: Vec<Vec<&str>> = vec![
        vec!["eval", "--map", "4", "--episodes", "1", "--out", d],
        vec!["map", "export", "--map", "4", "--out", d],
        vec![
            "render",
            "--map",
            "4",
            "--seed",
            "0",
            "--strategy",
            "no-replan",
            "--out",
            s(file),
        ],
        vec!["sweep", "--experiment", s(&exp), "--out", d],
        vec![
            "tune",
            "--strategy",
            "nav2-rate",
            "--param",
            "hz=1,2",
            "--map",
            "4",
            "--episodes",
            "1",
            "--out",
            d,
        ],
        vec![
            "scenarios",
            "--map",
            "4",
            "--episodes",
            "1",
            "--out",
            s(file),
        ],
    ];
    for args in cases {
        let mut v = vec!["--quiet"];
        v.extend(args);
        let o = run(&v);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{v:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{v:?}: {err}");
        for code in ["(os error 13)", "(os error 1)"] {
            assert!(err.matches(code).count() <= 1, "{v:?}: {err}");
        }
        assert!(!err.contains("panicked"), "{v:?}: {err}");
    }
}

#[test]
fn an_infeasible_scenario_is_one_line_without_colour_and_leaves_no_folder() {
    let tmp = tempfile::tempdir().unwrap();
    // no draw can ever be accepted: the goal is the start, never the required 25 m away
    let scenario = tmp.path().join("s.toml");
    std::fs::write(
        &scenario,
        "name = \"same\"\nmap = 4\nstart_candidates = [[1.0, 1.0, 0.0]]\n\
         goal_candidates = [[1.0, 1.0]]\nmin_path_length_ratio = 1.0\n[obstacles]\ncount = 10\n\
         radius_m = 1.5\nx = [1.0, 24.0]\ny = [1.0, 24.0]\nyaw = [-3.14, 3.14]\n\
         vx = [-1.0, 1.0]\nvy = [-1.0, 1.0]\nomega = [-1.0, 1.0]\n\
         models = [\"point-mass\", \"social-force\", \"reactive-stop\"]\n",
    )
    .unwrap();
    for quiet in [true, false] {
        let out = tmp.path().join(format!("out-{quiet}"));
        let mut v = vec![];
        if quiet {
            v.push("--quiet");
        }
        v.extend([
            "eval",
            "--map",
            "4",
            "--scenario",
            s(&scenario),
            "--episodes",
            "1",
            "--out",
            s(&out),
        ]);
        let o = run(&v);
        let err = bad(&o, &["cannot give a scenario", "10000 draws rejected"]);
        assert!(!err.contains('\u{1b}'), "colour codes in a file: {err:?}");
        assert!(!out.exists(), "an empty --out folder was left behind");
    }
    // the search's progress lines are there for who asks, without colour codes in a file
    let o = replan_with("off")
        .env("REPLAN_LOG", "info")
        .args([
            "eval",
            "--map",
            "4",
            "--scenario",
            s(&scenario),
            "--episodes",
            "1",
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("scenario draws rejected so far"), "{err}");
    assert!(!err.contains('\u{1b}'), "colour codes in a file: {err:?}");
}
