//! Helpers shared by the CLI test files: the real binary with a clean environment, and the
//! checks of an input error (one line, exit 2). Each test file uses a part of them.
#![allow(dead_code)]

use std::process::{Command, Output};

/// The `replan` binary with the training cache at `cache` ("off" for none) and no variables
/// from the caller's environment that change what it does.
pub fn replan_with(cache: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_replan"));
    c.env("REPLAN_CACHE", cache)
        .env_remove("RAYON_NUM_THREADS")
        .env_remove("REPLAN_SHARED")
        .env_remove("REPLAN_LOG")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SLURM_ARRAY_TASK_MIN");
    c
}

/// Runs `replan ARGS` without a cache.
pub fn replan(args: &[&str]) -> Output {
    replan_with("off").args(args).output().expect("run replan")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2 and one stderr line containing every `needle`; returns the line.
pub fn bad(o: &Output, needles: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
    err
}

/// Exit 0, or the test fails showing stderr.
pub fn ok(o: Output) -> Output {
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    o
}

/// A path as a command-line argument.
pub fn p(path: &std::path::Path) -> &str {
    path.to_str().expect("UTF-8 path")
}
