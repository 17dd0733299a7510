//! Model loading: SB3 fixture zips built here with the `zip` crate, our safetensors, errors.

use std::io::Write;
use std::path::Path;

use replan_dqn::{DqnError, DqnPolicy, QMlp};
use replan_dqn::{ModelFormat, pytorch_default_init, write_model, write_state_dict};
use replan_pomdp::{Action, PolicyContext, ReplanPolicy};
use zip::write::SimpleFileOptions;

fn zip_bytes(entries: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in entries {
        w.start_file(
            *name,
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored),
        )
        .unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn le(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A policy.pth like torch writes: `archive/data.pkl` + storages `archive/data/<k>`. Storage
/// keys are assigned in reverse to prove the loader follows the pickle, not the entry order.
fn pth(net: &QMlp, skip: Option<&str>, shape_override: Option<(&str, Vec<usize>)>) -> Vec<u8> {
    let mut meta: Vec<(String, String, Vec<usize>)> = Vec::new();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut k = 11;
    for prefix in ["q_net.q_net", "q_net_target.q_net"] {
        for (li, l) in net.layers().iter().enumerate() {
            for (suffix, data, shape) in [
                ("weight", &l.weight, vec![l.out_dim, l.in_dim]),
                ("bias", &l.bias, vec![l.out_dim]),
            ] {
                let name = format!("{prefix}.{}.{suffix}", 2 * li);
                let shape = match &shape_override {
                    Some((n, s)) if *n == name => s.clone(),
                    _ => shape,
                };
                if skip != Some(name.as_str()) {
                    meta.push((name, k.to_string(), shape));
                }
                files.push((format!("archive/data/{k}"), le(data)));
                k -= 1;
            }
        }
    }
    let entries: Vec<(&str, &str, &[usize])> = meta
        .iter()
        .map(|(a, b, c)| (a.as_str(), b.as_str(), c.as_slice()))
        .collect();
    let mut all = vec![
        ("archive/data.pkl".to_string(), write_state_dict(&entries)),
        ("archive/version".to_string(), b"3\n".to_vec()),
    ];
    all.extend(files);
    let refs: Vec<(&str, Vec<u8>)> = all.iter().map(|(n, d)| (n.as_str(), d.clone())).collect();
    zip_bytes(&refs)
}

fn sb3_zip(policy: Option<Vec<u8>>) -> Vec<u8> {
    let mut e = vec![
        ("data", b"{}".to_vec()),
        ("_stable_baselines3_version", b"1.7.0a1".to_vec()),
    ];
    if let Some(p) = policy {
        e.push(("policy.pth", p));
    }
    zip_bytes(&e)
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn net() -> QMlp {
    pytorch_default_init(&[62, 128, 128, 2], 5)
}

#[test]
fn sb3_zip_loads_and_matches_the_source_network() {
    let dir = tempfile::tempdir().unwrap();
    let m = net();
    let p = write(dir.path(), "model.bin", &sb3_zip(Some(pth(&m, None, None))));
    let pol = DqnPolicy::load(&p).unwrap();
    assert_eq!(pol.format(), Some(ModelFormat::Sb3Zip));
    assert_eq!(pol.net(), &m);
    let obs: [f32; 62] = std::array::from_fn(|k| 3.0 * (0.37 * k as f32).sin());
    let q = pol.q_values(&obs);
    assert_eq!(q.to_vec(), m.q_values(&obs));
}

#[test]
fn safetensors_is_told_by_content_and_acts_greedily() {
    let dir = tempfile::tempdir().unwrap();
    let m = net();
    // a safetensors file named .zip
    let p = dir.path().join("odd-name.zip");
    write_model(&p, &m, &m).unwrap();
    let mut pol = DqnPolicy::load(&p).unwrap();
    assert_eq!(pol.format(), Some(ModelFormat::Safetensors));
    assert_eq!(pol.name(), "dqn");
    for seed in 0..20 {
        let obs: [f32; 62] = std::array::from_fn(|k| ((k as f32 + seed as f32) * 0.7).cos() * 4.0);
        let ctx = PolicyContext {
            dist_to_goal: 10.0,
            ..PolicyContext::minimal(&obs)
        };
        let q = m.q_values(&obs);
        let want = if q[1] > q[0] {
            Action::Replan
        } else {
            Action::Keep
        };
        assert_eq!(pol.act(&ctx), want);
    }
}

fn load_err(dir: &Path, name: &str, bytes: &[u8]) -> DqnError {
    let p = write(dir, name, bytes);
    let e = DqnPolicy::load(&p).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(name), "error does not name the file: {msg}");
    assert!(!msg.contains('\n'), "multi-line error: {msg}");
    e
}

#[test]
fn typed_errors_for_bad_model_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = net();
    assert!(matches!(
        load_err(d, "garbage.zip", b"hello world, not a model"),
        DqnError::UnknownFormat { .. }
    ));
    let mut corrupt = sb3_zip(Some(pth(&m, None, None)));
    corrupt.truncate(corrupt.len() / 2);
    assert!(matches!(
        load_err(d, "corrupt.zip", &corrupt),
        DqnError::BadZip { .. }
    ));
    assert!(
        matches!(load_err(d, "nopolicy.zip", &sb3_zip(None)), DqnError::MissingEntry { ref entry, .. } if entry == "policy.pth")
    );
    let e = load_err(
        d,
        "nobias.zip",
        &sb3_zip(Some(pth(&m, Some("q_net.q_net.4.bias"), None))),
    );
    assert!(
        matches!(e, DqnError::MissingTensor { ref name, .. } if name == "q_net.q_net.4.bias"),
        "{e}"
    );
    let e = load_err(
        d,
        "noinput.zip",
        &sb3_zip(Some(pth(&m, Some("q_net.q_net.0.weight"), None))),
    );
    assert!(
        matches!(e, DqnError::MissingTensor { ref name, .. } if name == "q_net.q_net.0.weight"),
        "{e}"
    );
    let e = load_err(
        d,
        "shape.zip",
        &sb3_zip(Some(pth(
            &m,
            None,
            Some(("q_net.q_net.0.weight", vec![128, 61])),
        ))),
    );
    assert!(
        matches!(e, DqnError::WrongShape { ref name, .. } if name == "q_net.q_net.0.weight"),
        "{e}"
    );
    // a 3-action network is not a replanning policy
    let m3 = pytorch_default_init(&[62, 8, 3], 1);
    let e = load_err(d, "three.zip", &sb3_zip(Some(pth(&m3, None, None))));
    assert!(
        matches!(e, DqnError::WrongShape { ref name, .. } if name == "q_net.q_net.2.weight"),
        "{e}"
    );
    // storage smaller than the tensor claims
    let e = load_err(
        d,
        "big.zip",
        &sb3_zip(Some(pth(&m, None, Some(("q_net.q_net.4.bias", vec![3]))))),
    );
    assert!(matches!(e, DqnError::WrongShape { .. }), "{e}");
    let e = DqnPolicy::load(&d.join("absent.zip")).unwrap_err();
    assert!(matches!(e, DqnError::Io { .. }) && e.to_string().contains("absent.zip"));
}
