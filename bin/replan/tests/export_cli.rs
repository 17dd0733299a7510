//! `replan export`, end to end: a model becomes an .onnx file; every bad input is one line
//! naming the flag and the file, exit 2, nothing written.

use std::path::Path;
use std::process::Output;

mod common;
use common::{p, replan, stderr};

fn bad(o: &Output, want: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let e = stderr(o);
    for w in want {
        assert!(e.contains(w), "{w:?} not in {e}");
    }
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(o.stdout.is_empty());
}

fn export(model: &Path, out: &Path) -> Output {
    replan(&["export", "--model", p(model), "--out", p(out)])
}

/// A model of `in_dim` inputs, 8 hidden units and 2 outputs (a tiny `replan train` would
/// take seconds; replan-dqn writes the same file).
fn model(dir: &Path, name: &str, in_dim: usize) -> std::path::PathBuf {
    let net = replan_dqn::pytorch_default_init(&[in_dim, 8, 2], 0);
    let path = dir.join(name);
    replan_dqn::write_model(&path, &net, &net).unwrap();
    path
}

#[test]
fn export_writes_an_onnx_model_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path(), "model.safetensors", 62 * 4);
    let out = dir.path().join("p.onnx");
    let o = export(&m, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("history k = 3") && text.contains("p.onnx"),
        "{text}"
    );
    let bytes = std::fs::read(&out).unwrap();
    let onnx = replan_onnx::decode(&bytes).unwrap();
    assert_eq!(onnx.graph.unwrap().input[0].name, "obs");
    bad(
        &export(&m, &out),
        &["--out", "p.onnx", "exists (pass --force"],
    );
    let forced = replan(&["export", "--model", p(&m), "--out", p(&out), "--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert_eq!(
        bytes,
        std::fs::read(&out).unwrap(),
        "same model, same bytes"
    );
}

#[test]
fn bad_export_inputs_are_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("x.onnx");
    let good = model(d, "model.safetensors", 62);
    // A missing model, an unreadable one, one that is not a model, one of the wrong shape.
    bad(
        &export(&d.join("nope.zip"), &out),
        &[
            "--model",
            "nope.zip",
            "no such file",
            "Stable-Baselines3 zip",
        ],
    );
    let junk = d.join("junk.zip");
    std::fs::write(&junk, b"hello").unwrap();
    bad(
        &export(&junk, &out),
        &["--model", "junk.zip", "unknown model format"],
    );
    let unreadable = d.join("locked");
    std::fs::create_dir(&unreadable).unwrap();
    let inner = model(&unreadable, "model.safetensors", 62);
    std::fs::remove_file(&inner).unwrap();
    std::fs::create_dir(&inner).unwrap(); // a folder where the file should be: cannot be read
    bad(
        &export(&unreadable, &out),
        &["--model", "model.safetensors"],
    );
    let wrong = model(d, "wrong.safetensors", 100);
    bad(
        &export(&wrong, &out),
        &["--model", "wrong.safetensors", "62 (k + 1)"],
    );
    // An --out that is a folder, in a missing folder, or where nothing can be written.
    bad(&export(&good, d), &["--out", "is a folder"]);
    let force = ["export", "--model", p(&good), "--out", p(&good), "--force"];
    bad(&replan(&force), &["--out", "is the model file"]);
    bad(
        &export(&good, &d.join("no/such/x.onnx")),
        &["--out", "x.onnx", "cannot write"],
    );
    bad(
        &export(&good, Path::new("/proc/x.onnx")),
        &["--out", "/proc/x.onnx", "cannot write"],
    );
    let files: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("onnx"))
        .collect();
    assert!(files.is_empty(), "nothing written: {files:?}");
}
