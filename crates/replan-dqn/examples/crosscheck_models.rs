//! Cross-checks the shipped When2Replan models: loads every model listed in
//! `<shared_dir>/when2replan/expected-q-values.json` (SB3 zips under `trained_model/`) and
//! compares our Q-values on the reference inputs (zeros; sin: 3.0 sin(0.37 k); ramp:
//! (k - 31) / 10) with the expected ones, tolerance 1e-4. One line per model; exit code 1 on
//! any mismatch or missing data, 2 on bad usage.
//!
//! Run: `cargo run -p replan-dqn --example crosscheck_models -- DATA_DIR` (the folder holding `when2replan/`)

use std::path::PathBuf;
use std::process::ExitCode;

use replan_dqn::load_qmlp;

const TOL: f32 = 1e-4;

fn input(kind: &str) -> Option<Vec<f32>> {
    let k = 0..62;
    match kind {
        "zeros" => Some(vec![0.0; 62]),
        "sin" => Some(k.map(|k| (3.0 * (0.37 * k as f64).sin()) as f32).collect()),
        "ramp" => Some(k.map(|k| ((k as f64 - 31.0) / 10.0) as f32).collect()),
        _ => None,
    }
}

fn main() -> ExitCode {
    let Some(shared) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: crosscheck_models <shared_dir>");
        return ExitCode::from(2);
    };
    let root = shared.join("when2replan");
    let json_path = root.join("expected-q-values.json");
    let text = match std::fs::read_to_string(&json_path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", json_path.display());
            return ExitCode::from(1);
        }
    };
    let doc: serde_json::Value = match serde_json::from_str(&text) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{}: {e}", json_path.display());
            return ExitCode::from(1);
        }
    };
    let Some(models) = doc
        .get("q_values")
        .and_then(|v| v.as_object())
        .filter(|m| !m.is_empty())
    else {
        eprintln!("{}: no `q_values` object", json_path.display());
        return ExitCode::from(1);
    };
    let mut failures = 0;
    for (name, cases) in models {
        let path = root.join("trained_model").join(name);
        let net = match load_qmlp(&path, Some(62), Some(2)) {
            Ok((n, _)) => n,
            Err(e) => {
                println!("FAIL {name}: {e}");
                failures += 1;
                continue;
            }
        };
        let mut worst = 0f32;
        let mut problem = None;
        let cases = cases.as_object().cloned().unwrap_or_default();
        if cases.is_empty() {
            problem = Some("no expected values".to_string());
        }
        for (kind, expect) in &cases {
            let Some(x) = input(kind) else {
                problem = Some(format!("unknown input `{kind}`"));
                break;
            };
            let want: Vec<f32> = expect
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(|v| v.as_f64())
                        .map(|v| v as f32)
                        .collect()
                })
                .unwrap_or_default();
            if want.len() != 2 {
                problem = Some(format!("`{kind}`: expected two values"));
                break;
            }
            let got = net.q_values(&x);
            for a in 0..2 {
                worst = worst.max((got[a] - want[a]).abs());
            }
        }
        match problem {
            Some(p) => {
                println!("FAIL {name}: {p}");
                failures += 1;
            }
            None if worst > TOL => {
                println!("FAIL {name}: max |dQ| = {worst:.2e} > {TOL:.0e}");
                failures += 1;
            }
            None => println!(
                "ok   {name}: {} inputs, max |dQ| = {worst:.2e}",
                cases.len()
            ),
        }
    }
    if failures > 0 {
        println!("{failures} of {} models failed", models.len());
        ExitCode::from(1)
    } else {
        println!("all {} models match", models.len());
        ExitCode::SUCCESS
    }
}
