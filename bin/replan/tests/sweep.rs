//! End-to-end tests of `replan sweep` and `replan table`: sharding, skip-done, merging, errors.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn replan_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_replan"));
    c.env("REPLAN_CACHE", "off");
    c.args(args)
        .env_remove("RAYON_NUM_THREADS")
        .env_remove("REPLAN_SHARED")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SLURM_ARRAY_TASK_MIN");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run replan")
}

fn replan(args: &[&str]) -> Output {
    replan_env(args, &[])
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit code 2 and one stderr line containing every `needle`.
fn bad(o: Output, needles: &[&str]) {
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

const SMALL: &str = r#"
name = "small"
maps = [16]
planners = [["dijkstra", "dwa"]]
strategies = ["no-replan", "time-based"]
episodes = 6
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            fs::copy(e.path(), target).unwrap();
        }
    }
}

fn tables(dir: &Path) -> [String; 3] {
    ["md", "tex", "csv"].map(|f| ok(replan(&["table", s(dir), "--format", f])))
}

#[test]
fn merged_shards_give_the_unsharded_table_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = write(tmp.path(), "small.toml", SMALL);
    let whole = tmp.path().join("whole");
    let out = ok(replan(&[
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&whole),
    ]));
    assert!(out.contains("2 jobs to run, 0 already done"), "{out}");
    let reference = tables(&whole);
    assert!(reference[0].contains("| time-based |") && reference[0].contains("(6 episodes)"));
    // The sweep's own table.md is the table `replan table` prints.
    assert_eq!(
        fs::read_to_string(whole.join("table.md")).unwrap(),
        reference[0]
    );

    // Three shards on three "machines", then copied into one folder. Shard 3 of 3 has no job.
    let merged = tmp.path().join("merged");
    for k in 1..=3 {
        let dir = tmp.path().join(format!("shard{k}"));
        let shard = format!("{k}/3");
        let log = ok(replan(&[
            "--quiet",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&dir),
            "--shard",
            &shard,
        ]));
        let expected = if k == 3 {
            "0 jobs to run"
        } else {
            "1 jobs to run"
        };
        assert!(log.contains(expected), "{log}");
        copy_tree(&dir, &merged);
    }
    assert_eq!(tables(&merged), reference);

    // The same shards from Slurm's variables into one shared folder, on one thread.
    let shared = tmp.path().join("shared");
    for id in ["0", "1", "2"] {
        let env = [
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
        ];
        let args = [
            "--quiet",
            "--threads",
            "1",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&shared),
        ];
        ok(replan_env(&args, &env));
    }
    assert_eq!(tables(&shared), reference);
}

#[test]
fn a_rerun_runs_only_the_missing_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("run");
    let args = [
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&out),
    ];
    ok(replan(&args));
    let reference = tables(&out);
    let jobs = out.join("jobs");
    let kept = jobs
        .join("eval-16-dijkstra-dwa-no-replan")
        .join("episodes.csv");
    let kept_before = fs::metadata(&kept).unwrap().modified().unwrap();
    // As after kill -9 during the second job: its folder is gone, a partial one is left.
    fs::remove_dir_all(jobs.join("eval-16-dijkstra-dwa-time-based")).unwrap();
    fs::create_dir_all(jobs.join(".partial-eval-16-dijkstra-dwa-time-based-1-2")).unwrap();
    let partial_table = ok(replan(&["table", s(&out)]));
    assert!(!partial_table.contains("time-based"), "{partial_table}");
    let log = ok(replan(&args));
    assert!(log.contains("1 jobs to run, 1 already done"), "{log}");
    assert!(
        log.contains("eval-16-dijkstra-dwa-time-based")
            && !log.contains("] eval-16-dijkstra-dwa-no-replan"),
        "{log}"
    );
    assert_eq!(
        fs::metadata(&kept).unwrap().modified().unwrap(),
        kept_before
    );
    assert_eq!(tables(&out), reference);
    // Nothing left to do.
    let log = ok(replan(&args));
    assert!(log.contains("0 jobs to run, 2 already done"), "{log}");
    // The same folder with other settings is refused.
    let mut other = args.to_vec();
    other.extend(["--episodes", "5"]);
    bad(replan(&other), &["experiment.toml", "different experiment"]);
}

#[test]
fn trained_models_are_trained_first_and_evaluated_in_the_same_shard() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = write(
        tmp.path(),
        "t.toml",
        r#"
name = "t"
maps = [16]
strategies = ["time-based", { train = { timesteps = 100000, envs = 2, buffer = 400, dqn = { learning_starts = 60, batch_size = 16 } } }]
episodes = 3
"#,
    );
    let out = tmp.path().join("run");
    // Shard 1/2 owns the training (index 0) and so its evaluation; shard 2/2 the rule strategy.
    let common = [
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&out),
        "--train-timesteps",
        "120",
    ];
    let mut a = common.to_vec();
    a.extend(["--shard", "1/2"]);
    let log = ok(replan(&a));
    let train_at = log
        .find("train-16-dijkstra-dwa-dqn-s0")
        .expect("training ran");
    let eval_at = log
        .find("eval-16-dijkstra-dwa-dqn")
        .expect("its evaluation ran");
    assert!(train_at < eval_at, "{log}");
    assert!(!log.contains("eval-16-dijkstra-dwa-time-based"), "{log}");
    assert!(
        out.join("jobs/train-16-dijkstra-dwa-dqn-s0/model.safetensors")
            .is_file()
    );
    let mut b = common.to_vec();
    b.extend(["--shard", "2/2"]);
    let log = ok(replan(&b));
    assert!(log.contains("1 jobs to run, 0 already done"), "{log}");
    let md = ok(replan(&["table", s(&out), "--paired", "dqn,time-based"]));
    assert!(
        md.contains("| dqn |") && md.contains("| time-based |"),
        "{md}"
    );
    assert!(
        md.contains("### Paired difference dqn − time-based"),
        "{md}"
    );
    assert!(md.contains("| 16 | dijkstra + dwa | 3 |"), "{md}");
    bad(
        replan(&["table", s(&out), "--paired", "dqn,tim-based"]),
        &["--paired", "tim-based", "time-based"],
    );
}

#[test]
fn training_seeds_are_one_row_unless_per_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let train = "timesteps = 100000, envs = 2, buffer = 400, dqn = { learning_starts = 60, batch_size = 16 }";
    let exp = write(
        tmp.path(),
        "s.toml",
        &format!(
            r#"
name = "s"
maps = [16]
strategies = ["time-based", {{ train = {{ seeds = [0, 1], {train} }} }},
              {{ label = "other", train = {{ seeds = [0, 2], {train} }} }}]
episodes = 3
"#
        ),
    );
    let out = tmp.path().join("run");
    ok(replan(&[
        "--quiet",
        "sweep",
        "--experiment",
        s(&exp),
        "--out",
        s(&out),
        "--train-timesteps",
        "120",
    ]));
    let md = ok(replan(&["table", s(&out)]));
    assert!(
        md.contains("| Strategy | Seeds |")
            && md.contains("| time-based |  |")
            && md.contains("| dqn | 2 |")
            && md.contains("| other | 2 |")
            && md.contains("Spread over training seeds")
            && !md.contains("dqn-t0"),
        "{md}"
    );
    assert_eq!(fs::read_to_string(out.join("table.md")).unwrap(), md);
    let per_seed = ok(replan(&["table", s(&out), "--per-seed"]));
    assert!(
        per_seed.contains("| dqn-t0 |")
            && per_seed.contains("| dqn-t1 |")
            && per_seed.contains("| other-t2 |")
            && !per_seed.contains("Seeds"),
        "{per_seed}"
    );
    // paired within each training seed against a rule; per-seed labels need --per-seed
    let paired = ok(replan(&["table", s(&out), "--paired", "dqn,time-based"]));
    assert!(
        paired.contains("### Paired difference dqn − time-based over training seeds")
            && paired.contains("| 16 | dijkstra + dwa | 2 | 6 |"),
        "{paired}"
    );
    bad(
        replan(&["table", s(&out), "--paired", "dqn-t0,time-based"]),
        &[
            "--paired",
            "\"dqn-t0\" is one training seed of \"dqn\"",
            "--per-seed",
        ],
    );
    let one = ok(replan(&[
        "table",
        s(&out),
        "--per-seed",
        "--paired",
        "dqn-t0,time-based",
    ]));
    assert!(
        one.contains("### Paired difference dqn-t0 − time-based (same seeds;")
            && one.contains("| 16 | dijkstra + dwa | 3 |"),
        "{one}"
    );
    bad(
        replan(&["table", s(&out), "--paired", "dqn,other"]),
        &[
            "--paired dqn,other",
            "dqn has training seeds [0, 1] but other has [0, 2]",
        ],
    );
    // JSON: one object per row with the seed fields
    let json: serde_json::Value =
        serde_json::from_str(&ok(replan(&["table", s(&out), "--format", "json"]))).unwrap();
    let rows = json.as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["time-based", "dqn", "other"]);
    assert!(rows[0]["seeds"].is_null() && rows[0]["sr_seed_sd"].is_null());
    assert_eq!(rows[1]["seeds"], 2);
    assert!(rows[1]["sgt"].is_f64() && rows[1]["sgt_seed_min"].is_f64());
    assert_eq!(rows[1]["episodes"], 3);
    let csv = ok(replan(&["table", s(&out), "--format", "csv"]));
    assert!(
        csv.lines().next().unwrap().ends_with(",nr_seed_max"),
        "{csv}"
    );
    bad(
        replan(&[
            "table",
            s(&out),
            "--format",
            "json",
            "--paired",
            "dqn,time-based",
        ]),
        &["--format json", "--paired"],
    );
    bad(
        replan(&["table", s(&out), "--format", "xml"]),
        &["--format xml", "md, tex, csv or json"],
    );
}

#[test]
fn bad_inputs_exit_2_with_one_line_naming_file_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let run = |name: &str, text: &str| {
        let p = write(tmp.path(), name, text);
        replan(&["--quiet", "sweep", "--experiment", s(&p), "--out", s(&out)])
    };
    bad(
        run("a.toml", &format!("{SMALL}episode = 4\n")),
        &["a.toml:7:1", "unknown field `episode`"],
    );
    bad(
        run(
            "b.toml",
            "name = \"b\"\nmaps = [16]\nstrategies = [\"time\"]\n",
        ),
        &["b.toml", "strategies[0]", "unknown strategy \"time\""],
    );
    bad(
        run(
            "c.toml",
            "name = \"c\"\nmaps = [16]\nstrategies = [{ model = \"${SHARED}/m.zip\" }]\n",
        ),
        &["c.toml", "strategies[0].model", "REPLAN_SHARED"],
    );
    bad(
        run(
            "d.toml",
            "name = \"d\"\nmaps = [16]\nstrategies = [{ model = \"none.zip\" }]\n",
        ),
        &["d.toml", "strategies[0].model", "none.zip", "not found"],
    );
    // `${MAP}` takes each map's label; a relative --shared is relative to the working folder.
    let p = write(
        tmp.path(),
        "m.toml",
        "name = \"m\"\nmaps = [9, 25]\nstrategies = [{ model = \"${SHARED}/${MAP}pillar.zip\" }]\n",
    );
    let o = Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .args(["--quiet", "sweep", "--experiment", s(&p), "--out", s(&out)])
        .args(["--shared", "rel/shared"])
        .current_dir({
            let w = tmp.path().join("work");
            fs::create_dir_all(&w).unwrap();
            w
        })
        .env_remove("REPLAN_SHARED")
        .output()
        .unwrap();
    let cwd = tmp.path().join("work").canonicalize().unwrap();
    let want = format!("{}/rel/shared/9pillar.zip not found", cwd.display());
    bad(o, &["m.toml", "strategies[0].model", &want]);
    bad(
        run(
            "e.toml",
            "name = \"e\"\nmaps = [16]\nstrategies = [{ train = { dqn = { lerning_rate = 1.0 } } }]\n",
        ),
        &["e.toml", "strategies[0].train.dqn", "lerning_rate"],
    );
    bad(
        run(
            "f.toml",
            "name = \"f\"\nmaps = [\"nope/map.yaml\"]\nstrategies = [\"no-replan\"]\n",
        ),
        &["f.toml", "maps[0]", "no such file"],
    );
    bad(run("g.toml", "name = \"g\"\nmaps = [16\n"), &["g.toml:2:"]);
    let good = write(tmp.path(), "ok.toml", SMALL);
    bad(
        replan(&[
            "sweep",
            "--experiment",
            s(&good),
            "--out",
            s(&out),
            "--shard",
            "4/3",
        ]),
        &["--shard", "K/N"],
    );
    bad(
        replan_env(
            &["sweep", "--experiment", s(&good), "--out", s(&out)],
            &[
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
        ),
        &["SLURM_ARRAY_TASK_ID"],
    );
    bad(
        replan(&["sweep", "--experiment", s(&tmp.path().join("none.toml"))]),
        &["none.toml", "cannot read"],
    );
    bad(replan(&["table", s(tmp.path())]), &["not a sweep folder"]);
    assert!(!out.exists(), "no output folder for rejected experiments");
}

/// Two trainings (tiny) and two rules: enough jobs to run side by side, with dependencies.
const TRAINED: &str = r#"
name = "par"
maps = [16]
strategies = ["no-replan", "time-based", { episodes = 3, train = { seeds = [0, 1], timesteps = 100000, envs = 2, buffer = 400, dqn = { learning_starts = 60, batch_size = 16 } } }]
episodes = 4
"#;

/// Every file of a sweep folder that holds results (not wall-clock timings), with its bytes.
fn result_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let jobs = dir.join("jobs");
    let mut names: Vec<_> = fs::read_dir(&jobs)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    for job in names {
        for f in [
            "episodes.csv",
            "summary.csv",
            "model.safetensors",
            "progress.csv",
        ] {
            let p = jobs.join(&job).join(f);
            if p.is_file() {
                out.push((format!("{job}/{f}"), fs::read(p).unwrap()));
            }
        }
    }
    for f in ["table.md", "table.tex"] {
        out.push((f.to_owned(), fs::read(dir.join(f)).unwrap()));
    }
    out
}

#[test]
fn parallel_jobs_give_the_serial_results_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = write(tmp.path(), "par.toml", TRAINED);
    let run = |name: &str, threads: &str, jobs: &str| {
        let out = tmp.path().join(name);
        let log = ok(replan(&[
            "--quiet",
            "--threads",
            threads,
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&out),
            "--train-timesteps",
            "120",
            "--jobs",
            jobs,
        ]));
        assert!(log.contains("6 jobs to run"), "{log}");
        out
    };
    let serial = result_files(&run("serial", "1", "1"));
    // The entry's own `episodes` (3) beside the file's (4): a header and one row per episode.
    let rows = |job: &str| {
        let (_, bytes) = serial
            .iter()
            .find(|(n, _)| n == &format!("{job}/episodes.csv"))
            .unwrap();
        String::from_utf8_lossy(bytes).lines().count() - 1
    };
    assert_eq!(
        (
            rows("eval-16-dijkstra-dwa-time-based"),
            rows("eval-16-dijkstra-dwa-dqn-t1")
        ),
        (4, 3)
    );
    assert!(serial.iter().any(|(n, _)| n.ends_with("model.safetensors")));
    assert_eq!(
        serial
            .iter()
            .filter(|(n, _)| n.ends_with("episodes.csv"))
            .count(),
        4
    );
    for (name, threads, jobs) in [("two", "2", "2"), ("four", "2", "4"), ("wide", "3", "3")] {
        let other = result_files(&run(name, threads, jobs));
        assert_eq!(other.len(), serial.len(), "{name}");
        for ((n, a), (m, b)) in serial.iter().zip(&other) {
            assert_eq!(n, m);
            assert!(a == b, "{n} differs with --threads {threads} --jobs {jobs}");
        }
    }
    bad(
        replan(&["sweep", "--experiment", s(&exp), "--jobs", "0"]),
        &["--jobs 0", "at least 1"],
    );
}

#[test]
fn the_training_cache_reuses_a_model_across_folders_and_experiments() {
    let tmp = tempfile::tempdir().unwrap();
    let cache = tmp.path().join("cache");
    let env = [("REPLAN_CACHE", s(&cache))];
    let exp = write(tmp.path(), "par.toml", TRAINED);
    // The same trainings in an experiment of another name and row set.
    let other = write(
        tmp.path(),
        "other.toml",
        &TRAINED
            .replace("name = \"par\"", "name = \"other\"")
            .replace("\"no-replan\", ", ""),
    );
    let sweep = |exp: &Path, name: &str, extra: &[&str]| {
        let out = tmp.path().join(name);
        let mut args = vec!["--quiet", "sweep", "--experiment", s(exp), "--out", s(&out)];
        if !extra.contains(&"--train-timesteps") {
            args.extend(["--train-timesteps", "120"]);
        }
        args.extend(extra);
        let log = ok(replan_env(&args, &env));
        (out, log)
    };
    let model = |out: &Path, seed: u32| {
        fs::read(out.join(format!(
            "jobs/train-16-dijkstra-dwa-dqn-s{seed}/model.safetensors"
        )))
        .unwrap()
    };
    let (first, log) = sweep(&exp, "first", &[]);
    assert!(!log.contains("training cache"), "{log}");
    let (second, log) = sweep(&other, "second", &[]);
    assert_eq!(log.matches("(from the training cache)").count(), 2, "{log}");
    for seed in [0, 1] {
        assert!(model(&first, seed) == model(&second, seed));
    }
    let rows = |out: &Path| {
        fs::read_to_string(out.join("jobs/eval-16-dijkstra-dwa-dqn-t1/episodes.csv")).unwrap()
    };
    assert_eq!(rows(&first), rows(&second));
    // --no-cache trains; another budget is another training.
    let (_, log) = sweep(&exp, "forced", &["--no-cache"]);
    assert!(!log.contains("training cache"), "{log}");
    let (_, log) = sweep(&exp, "longer", &["--train-timesteps", "140"]);
    assert!(!log.contains("training cache"), "{log}");

    // replan train: a second run of one configuration copies the first.
    let train = |out: &str| {
        let dir = tmp.path().join(out);
        let args = [
            "--quiet",
            "train",
            "--timesteps",
            "120",
            "--envs",
            "2",
            "--buffer",
            "400",
            "--out",
            s(&dir),
        ];
        (ok(replan_env(&args, &env)), dir)
    };
    let (log, a) = train("t1");
    assert!(log.contains("training finished"), "{log}");
    let (log, b) = train("t2");
    assert!(log.contains("the same training is in the cache"), "{log}");
    assert!(
        fs::read(a.join("model.safetensors")).unwrap()
            == fs::read(b.join("model.safetensors")).unwrap()
    );
    // The copy is a finished run: resuming it has nothing to do.
    let o = replan_env(&["--quiet", "train", "--resume", s(&b)], &env);
    assert!(ok(o).contains("training already finished"));
}

const IMITATED: &str = r#"
name = "im"
maps = [9]
strategies = ["time-based", { imitate = { teacher = "distance-based", seeds = [0, 1], iterations = 2, episodes_per_iteration = 3, epochs = 2, history = 1 }, label = "dagger" }]
episodes = 3
"#;

/// Every file of a job folder but the wall-clock ones (`wall_s` of the curves and the state).
fn job_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for name in ["model.safetensors", "dataset.safetensors"] {
        out.push((name.to_owned(), fs::read(dir.join(name)).unwrap()));
    }
    out
}

#[test]
fn imitation_entries_run_first_resume_hit_the_cache_and_aggregate_over_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let cache = tmp.path().join("cache");
    let exp = write(tmp.path(), "im.toml", IMITATED);
    let sweep = |name: &str, cache_env: &str| {
        let out = tmp.path().join(name);
        let args = [
            "--quiet",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&out),
        ];
        let log = ok(replan_env(&args, &[("REPLAN_CACHE", cache_env)]));
        (out, log)
    };
    let (first, log) = sweep("first", s(&cache));
    let at = |needle: &str| {
        log.find(needle)
            .unwrap_or_else(|| panic!("{needle}: {log}"))
    };
    // Both imitations finish before the evaluations of their students.
    assert!(
        at("imitate-9-dijkstra-dwa-dagger-s1: 2 iterations") < at("eval-9-dijkstra-dwa-dagger-t1")
    );
    assert!(!log.contains("training cache"), "{log}");
    let job = first.join("jobs/imitate-9-dijkstra-dwa-dagger-s0");
    for f in [
        "model.safetensors",
        "iterations.csv",
        "imitate.json",
        "done.json",
    ] {
        assert!(job.join(f).is_file(), "{f}");
    }
    let md = ok(replan(&["table", s(&first)]));
    assert!(
        md.contains("| dagger | 2 |")
            && md.contains("| time-based |  |")
            && !md.contains("dagger-t0"),
        "{md}"
    );
    let per_seed = ok(replan(&["table", s(&first), "--per-seed"]));
    assert!(
        per_seed.contains("| dagger-t0 |") && per_seed.contains("| dagger-t1 |"),
        "{per_seed}"
    );
    // A rerun has nothing to do.
    let again = ok(replan_env(
        &[
            "--quiet",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&first),
        ],
        &[("REPLAN_CACHE", s(&cache))],
    ));
    assert!(again.contains("0 jobs to run, 5 already done"), "{again}");

    // Another folder: both students come from the cache, with the same bytes and rows.
    let (second, log) = sweep("second", s(&cache));
    assert_eq!(log.matches("(from the training cache)").count(), 2, "{log}");
    let model = |out: &Path, seed: u32| {
        fs::read(out.join(format!(
            "jobs/imitate-9-dijkstra-dwa-dagger-s{seed}/model.safetensors"
        )))
        .unwrap()
    };
    for seed in [0, 1] {
        assert!(model(&first, seed) == model(&second, seed));
    }
    let rows = |out: &Path| {
        fs::read_to_string(out.join("jobs/eval-9-dijkstra-dwa-dagger-t1/episodes.csv")).unwrap()
    };
    assert_eq!(rows(&first), rows(&second));

    // A sweep killed in an imitation job's second iteration resumes it: the job's folder as a
    // kill leaves it (iteration 0 recorded, more files written), no cache.
    let third = tmp.path().join("third");
    copy_tree(&first, &third);
    let id = "imitate-9-dijkstra-dwa-dagger-s1";
    let stopped = third.join(format!("jobs/.resume-{id}"));
    fs::rename(third.join("jobs").join(id), &stopped).unwrap();
    fs::remove_file(stopped.join("done.json")).unwrap();
    let state_file = stopped.join("imitate.json");
    let mut state: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(&state_file).unwrap()).unwrap();
    state["iterations_done"] = 1.into();
    state["finished"] = false.into();
    state["curve"].as_array_mut().unwrap().truncate(1);
    fs::write(&state_file, serde_json::to_string(&state).unwrap()).unwrap();
    fs::remove_dir_all(third.join("jobs/eval-9-dijkstra-dwa-dagger-t1")).unwrap();
    let log = ok(replan_env(
        &[
            "--quiet",
            "sweep",
            "--experiment",
            s(&exp),
            "--out",
            s(&third),
        ],
        &[("REPLAN_CACHE", "off")],
    ));
    assert!(
        log.contains("2 jobs to run") && log.contains(&format!("{id}: iteration 1:")),
        "{log}"
    );
    assert!(
        !log.contains(&format!("{id}: iteration 0:")),
        "restarted instead of resumed: {log}"
    );
    assert!(!stopped.exists());
    assert!(job_bytes(&first.join("jobs").join(id)) == job_bytes(&third.join("jobs").join(id)));
    assert_eq!(rows(&first), rows(&third));

    // replan plot on the imitation folder: its curves as PNG and SVG.
    let plots = tmp.path().join("plots");
    let o = ok(replan(&["plot", s(&job), "--out", s(&plots)]));
    assert!(o.contains("2 iterations of"), "{o}");
    for f in ["imitation_curves.png", "imitation_curves.svg"] {
        assert!(fs::metadata(plots.join(f)).unwrap().len() > 100, "{f}");
    }
}

#[test]
fn bad_imitate_entries_exit_2_naming_file_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    for (body, needles) in [
        (
            "{ imitate = { teacher = \"distance-based\", iterations = 0 } }",
            &[
                "e.toml",
                "strategies[0].imitate.iterations",
                "expected 1 to 1000",
            ][..],
        ),
        (
            "{ imitate = { teacher = \"distance-based\", iteratons = 2 } }",
            &["e.toml:3:", "imitate: unknown field `iteratons`"][..],
        ),
        (
            "{ imitate = { teacher = \"nope\" } }",
            &["e.toml", "strategies[0].imitate.teacher", "\"nope\""][..],
        ),
    ] {
        let exp = write(
            tmp.path(),
            "e.toml",
            &format!("name = \"e\"\nmaps = [9]\nstrategies = [{body}]\n"),
        );
        bad(
            replan(&["sweep", "--experiment", s(&exp), "--out", s(&out)]),
            needles,
        );
        assert!(!out.exists());
    }
}
