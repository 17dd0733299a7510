//! Cross-checks the NumPy stream replay (`rng = "numpy"`) against the original's test vectors:
//! SeedSequence, PCG64 and the Generator methods (`pcg64.json`, including the parameter
//! handler's call-by-call trace), MT19937 and legacy `randint` (`mt19937.json`), the accepted
//! scenarios of seeds 0-199 on 9, 16 and 25 pillars with every rejected candidate's verdict,
//! OL and tie-draw counts (`scenarios-*.json`), and three full tie-broken paths (`ties-16.json`).
//!
//! Usage: `cargo run --release -p replan-pomdp --example crosscheck_numpy -- SHARED_DIR`, where
//! SHARED_DIR holds `when2replan/numpy-streams`. Exits 1 on any difference or missing data, 2 on
//! bad usage.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use nav_agents::{MotionModel, Scenario};
use nav_world::numpy::{Generator, LegacyRandom, Pcg64, SeedSequence};
use nav_world::{StaticLayer, pillar_map};
use replan_pomdp::{EnvConfig, RejectRule, ReplanEnv, RngSource};
use serde_json::Value;

/// Collects differences; prints the first few of each check.
struct Report {
    failures: usize,
    shown: usize,
}

impl Report {
    fn fail(&mut self, what: String) {
        self.failures += 1;
        if self.shown < 40 {
            self.shown += 1;
            eprintln!("  MISMATCH {what}");
        }
    }

    fn check<T: PartialEq + std::fmt::Debug>(&mut self, what: &str, ours: T, theirs: T) {
        if ours != theirs {
            self.fail(format!("{what}: ours {ours:?}, original {theirs:?}"));
        }
    }
}

fn load(dir: &Path, name: &str) -> Result<Value, String> {
    let p = dir.join(name);
    let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))
}

fn hex(v: &Value) -> u128 {
    let s = v.as_str().unwrap_or_default().trim_start_matches("0x");
    u128::from_str_radix(s, 16).unwrap_or(u128::MAX)
}

fn u64s(v: &Value) -> Vec<u64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn check_pcg(d: &Value, r: &mut Report) -> usize {
    let mut n = 0;
    for s in d["seeds"].as_array().into_iter().flatten() {
        let seed = s["seed"].as_u64().unwrap_or(u64::MAX);
        let seq = SeedSequence::new(seed);
        let pool: Vec<u128> = seq.pool().iter().map(|&w| w as u128).collect();
        let want: Vec<u128> = s["pool_u32"]
            .as_array()
            .into_iter()
            .flatten()
            .map(hex)
            .collect();
        r.check(&format!("seed {seed} pool"), pool, want);
        let st: Vec<u128> = seq
            .generate_state_u32(8)
            .iter()
            .map(|&w| w as u128)
            .collect();
        let want: Vec<u128> = s["generate_state_u32_x8"]
            .as_array()
            .into_iter()
            .flatten()
            .map(hex)
            .collect();
        r.check(&format!("seed {seed} generate_state u32"), st, want);
        let st: Vec<u128> = seq
            .generate_state_u64(4)
            .iter()
            .map(|&w| w as u128)
            .collect();
        let want: Vec<u128> = s["generate_state_u64_x4"]
            .as_array()
            .into_iter()
            .flatten()
            .map(hex)
            .collect();
        r.check(&format!("seed {seed} generate_state u64"), st, want);
        let mut g = Pcg64::default_rng(seed);
        let raw: Vec<u128> = (0..8).map(|_| g.next_u64() as u128).collect();
        let want: Vec<u128> = s["raw_u64_first8"]
            .as_array()
            .into_iter()
            .flatten()
            .map(hex)
            .collect();
        r.check(&format!("seed {seed} raw u64"), raw, want);
        let fresh = || Generator::default_rng(seed);
        let floats = |f: &dyn Fn(&mut Generator) -> f64| {
            let mut g = fresh();
            (0..5).map(|_| f(&mut g).to_bits()).collect::<Vec<_>>()
        };
        let bits = |k: &str| f64s(&s[k]).iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        r.check(
            &format!("seed {seed} random"),
            floats(&|g| g.random()),
            bits("random_first5"),
        );
        r.check(
            &format!("seed {seed} uniform(1,24)"),
            floats(&|g| g.uniform(1.0, 24.0)),
            bits("uniform_1_24_first5"),
        );
        #[allow(clippy::approx_constant)]
        let yaw = floats(&|g| g.uniform(-3.14, 3.14));
        r.check(
            &format!("seed {seed} uniform(-3.14,3.14)"),
            yaw,
            bits("uniform_m3.14_3.14_first5"),
        );
        r.check(
            &format!("seed {seed} uniform(-1,1)"),
            floats(&|g| g.uniform(-1.0, 1.0)),
            bits("uniform_m1_1_first5"),
        );
        let ints = |lo: i64, hi: i64| {
            let mut g = fresh();
            (0..5)
                .map(|_| g.integers(lo, hi) as u64)
                .collect::<Vec<_>>()
        };
        r.check(
            &format!("seed {seed} integers(0,4)"),
            ints(0, 4),
            u64s(&s["integers_0_4_first5"]),
        );
        r.check(
            &format!("seed {seed} choice(3)"),
            ints(0, 3),
            u64s(&s["choice_3_first5"]),
        );
        r.check(
            &format!("seed {seed} integers(0,1000003)"),
            ints(0, 1_000_003),
            u64s(&s["integers_0_1000003_first5"]),
        );
        n += 1;
    }
    // The parameter handler's own calls, with the 32-bit buffer after each integer draw.
    for t in d["original_draw_order"]["traces"]
        .as_array()
        .into_iter()
        .flatten()
    {
        let seed = t["seed"].as_u64().unwrap_or(u64::MAX);
        let mut g = Generator::default_rng(seed);
        let mut raw = 0u64;
        for (k, c) in t["calls"].as_array().into_iter().flatten().enumerate() {
            let what = format!("trace seed {seed} call {k}");
            let (m, args, res) = (&c[0], &c[1], &c[2]);
            match m.as_str().unwrap_or_default() {
                "uniform" if args[0].is_array() => {
                    let (lo, hi) = (f64s(&args[0]), f64s(&args[1]));
                    let ours: Vec<u64> = lo
                        .iter()
                        .zip(&hi)
                        .map(|(&a, &b)| g.uniform(a, b).to_bits())
                        .collect();
                    raw += lo.len() as u64;
                    r.check(&what, ours, f64s(res).iter().map(|x| x.to_bits()).collect());
                }
                "uniform" => {
                    let (a, b) = (
                        args[0].as_f64().unwrap_or(0.0),
                        args[1].as_f64().unwrap_or(0.0),
                    );
                    raw += 1;
                    r.check(
                        &what,
                        g.uniform(a, b).to_bits(),
                        res.as_f64().unwrap_or(0.0).to_bits(),
                    );
                }
                m @ ("integers" | "choice") => {
                    let before = g.bits().has_kept_u32();
                    let v = if m == "integers" {
                        g.integers(args[0].as_i64().unwrap_or(0), args[1].as_i64().unwrap_or(1))
                    } else {
                        g.choice_index(args[0].as_u64().unwrap_or(1) as usize) as i64
                    };
                    let after = g.bits().kept_u32();
                    if !before && after.is_some() {
                        raw += 1;
                    }
                    r.check(&what, v, res.as_i64().unwrap_or(-1));
                    let has = c[3][0].as_u64() == Some(1);
                    r.check(&format!("{what} buffer flag"), after.is_some(), has);
                    if has {
                        r.check(
                            &format!("{what} buffer"),
                            after.map(|w| w as u128),
                            Some(hex(&c[3][1])),
                        );
                    }
                }
                other => r.fail(format!("{what}: unknown method {other}")),
            }
        }
        r.check(
            &format!("trace seed {seed} u64 consumed (without redraws)"),
            raw,
            t["raw_u64_consumed"].as_u64().unwrap_or(0),
        );
        n += 1;
    }
    n
}

fn check_mt(d: &Value, r: &mut Report) -> usize {
    let mut n = 0;
    for s in d["seeds"].as_array().into_iter().flatten() {
        let seed = s["seed"].as_u64().unwrap_or(u64::MAX);
        let mut m = LegacyRandom::seed(seed);
        let raw: Vec<u64> = (0..8).map(|_| m.next_u32() as u64).collect();
        r.check(
            &format!("mt seed {seed} raw"),
            raw,
            u64s(&s["raw_u32_first8"]),
        );
        for (k, want) in s["randint_fresh"].as_object().into_iter().flatten() {
            let nn: u64 = k.parse().unwrap_or(1);
            let mut m = LegacyRandom::seed(seed);
            let want = u64s(want);
            let ours: Vec<u64> = (0..want.len()).map(|_| m.randint(nn)).collect();
            r.check(&format!("mt seed {seed} randint({nn})"), ours, want);
        }
        let mix = &s["randint_mixed"];
        let mut m = LegacyRandom::seed(seed);
        let ours: Vec<u64> = u64s(&mix["n"]).iter().map(|&k| m.randint(k)).collect();
        r.check(&format!("mt seed {seed} mixed"), ours, u64s(&mix["values"]));
        r.check(
            &format!("mt seed {seed} position"),
            m.words_drawn(),
            mix["state_pos_after"].as_u64().unwrap_or(0),
        );
        n += 1;
    }
    n
}

fn model_of(name: &str) -> Option<MotionModel> {
    match name {
        "point_mass_model" => Some(MotionModel::PointMass),
        "social_force_model" => Some(MotionModel::SocialForce),
        "reactive_stop_model" => Some(MotionModel::ReactiveStop),
        _ => None,
    }
}

fn verdict(rule: RejectRule) -> &'static str {
    match rule {
        RejectRule::StartBlocked => "start_clearance",
        RejectRule::GoalBlocked => "goal_clearance",
        RejectRule::NoPath => "planner_fail",
        RejectRule::TooShort => "too_short",
    }
}

fn numpy_env(pillars: u32) -> Result<(ReplanEnv, Arc<StaticLayer>), String> {
    let grid = pillar_map(pillars).ok_or(format!("no pillar map {pillars}"))?;
    let layer = Arc::new(StaticLayer::new(grid));
    let sc = Scenario::builtin_for_pillars(pillars).ok_or("no scenario")?;
    let cfg = EnvConfig {
        rng: RngSource::NumPy,
        ..EnvConfig::default()
    };
    let env = ReplanEnv::new(cfg, &sc, layer.clone()).map_err(|e| e.to_string())?;
    Ok((env, layer))
}

/// Seeds 0-199 of one map: returns (seeds checked, scenarios exact, max |OL| difference).
fn check_scenarios(
    d: &Value,
    pillars: u32,
    r: &mut Report,
    ol_exact: &mut usize,
) -> Result<(usize, usize, f64), String> {
    let (mut env, _) = numpy_env(pillars)?;
    let sc = Scenario::builtin_for_pillars(pillars).ok_or("no scenario")?;
    let starts: Vec<Vec<f64>> = d["start_candidates"]
        .as_array()
        .into_iter()
        .flatten()
        .map(f64s)
        .collect();
    let goals: Vec<Vec<f64>> = d["goal_candidates"]
        .as_array()
        .into_iter()
        .flatten()
        .map(f64s)
        .collect();
    r.check(
        &format!("{pillars}: start candidates"),
        sc.start_candidates
            .iter()
            .map(|c| c.to_vec())
            .collect::<Vec<_>>(),
        starts,
    );
    r.check(
        &format!("{pillars}: goal candidates"),
        sc.goal_candidates
            .iter()
            .map(|c| c.to_vec())
            .collect::<Vec<_>>(),
        goals,
    );
    let (mut n, mut exact, mut max_ol) = (0, 0, 0.0f64);
    for e in d["episodes"].as_array().into_iter().flatten() {
        let seed = e["seed"].as_u64().ok_or("episode without seed")?;
        let before = r.failures;
        let what = |k: &str| format!("{pillars} pillars seed {seed} {k}");
        let found = env.find_scenario(seed).map_err(|e| e.to_string())?;
        r.check(
            &what("rejected"),
            found.rejected as u64,
            e["rejected"].as_u64().unwrap_or(0),
        );
        let mut want_counts = [0u32; 4];
        let mut want_words = 0u64;
        for rej in e["rejections"].as_array().into_iter().flatten() {
            let v = rej[2].as_str().unwrap_or_default();
            for (k, rule) in [
                RejectRule::StartBlocked,
                RejectRule::GoalBlocked,
                RejectRule::NoPath,
                RejectRule::TooShort,
            ]
            .into_iter()
            .enumerate()
            {
                if verdict(rule) == v {
                    want_counts[k] += 1;
                }
            }
            want_words += rej[4].as_u64().unwrap_or(0);
        }
        let c = found.rejections;
        r.check(
            &what("verdicts"),
            [c.start_blocked, c.goal_blocked, c.no_path, c.too_short],
            want_counts,
        );
        r.check(
            &what("legacy words before"),
            found.legacy_words_before,
            Some(want_words),
        );
        let dr = &found.draw;
        r.check(
            &what("start"),
            vec![dr.start.x, dr.start.y, dr.start.yaw],
            f64s(&e["start"]),
        );
        r.check(&what("goal"), vec![dr.goal.x, dr.goal.y], f64s(&e["goal"]));
        let obs = e["obstacles"].as_array().cloned().unwrap_or_default();
        r.check(&what("obstacle count"), dr.obstacles.len(), obs.len());
        for (k, (o, w)) in dr.obstacles.iter().zip(&obs).enumerate() {
            r.check(
                &what(&format!("obstacle {k} model")),
                Some(o.model),
                model_of(w["model"].as_str().unwrap_or_default()),
            );
            let ours = [
                o.pos.x,
                o.pos.y,
                o.yaw,
                o.target_vel.x,
                o.target_vel.y,
                o.vel.x,
                o.vel.y,
                o.omega,
                o.radius,
            ];
            let f = |k: &str| w[k].as_f64().unwrap_or(f64::NAN);
            let theirs = [
                f("x"),
                f("y"),
                f("yaw"),
                f("vx"),
                f("vy"),
                f("vx"),
                f("vy"),
                f("omega"),
                1.5,
            ];
            r.check(
                &what(&format!("obstacle {k} state")),
                ours.map(f64::to_bits),
                theirs.map(f64::to_bits),
            );
        }
        // OL: the smoothed length sums in another order than NumPy's pairwise sum, so its last
        // bit may differ; more than a few ulp would be a different path.
        let ol = e["ol"].as_f64().unwrap_or(f64::NAN);
        max_ol = max_ol.max((found.length - ol).abs());
        if found.length.to_bits() == ol.to_bits() {
            *ol_exact += 1;
        }
        if (found.length - ol).abs() > 4.0 * f64::EPSILON * ol.abs() {
            r.fail(format!(
                "{}: ours {}, original {ol}",
                what("OL"),
                found.length
            ));
        }
        let feas = u64s(&e["feasibility_dijkstra"]);
        r.check(
            &what("feasibility path cells"),
            found.path.len() as u64,
            feas.get(2).copied().unwrap_or(0),
        );
        // The whole reset: its step's own search draws fresh ties.
        env.try_reset(seed).map_err(|e| e.to_string())?;
        let reset = u64s(&e["reset_step_dijkstra"]);
        r.check(
            &what("reset-step path cells"),
            env.path().len() as u64,
            reset.get(2).copied().unwrap_or(0),
        );
        let total =
            want_words + feas.get(1).copied().unwrap_or(0) + reset.get(1).copied().unwrap_or(0);
        r.check(
            &what("legacy words after reset"),
            env.numpy_tie_words(),
            Some(total),
        );
        n += 1;
        if r.failures == before {
            exact += 1;
        }
    }
    Ok((n, exact, max_ol))
}

fn check_ties(d: &Value, r: &mut Report) -> Result<usize, String> {
    let (mut env, layer) = numpy_env(16)?;
    let geom = layer.grid.geom;
    let cells = |pts: &[nav_world::Vec2]| -> Vec<Vec<u64>> {
        pts.iter()
            .map(|&p| {
                let c = geom.world_to_cell(p);
                vec![c.i as u64, c.j as u64]
            })
            .collect()
    };
    let want =
        |v: &Value| -> Vec<Vec<u64>> { v.as_array().into_iter().flatten().map(u64s).collect() };
    let mut n = 0;
    for e in d["episodes"].as_array().into_iter().flatten() {
        let seed = e["seed"].as_u64().ok_or("episode without seed")?;
        env.try_reset(seed).map_err(|e| e.to_string())?;
        r.check(
            &format!("ties seed {seed} feasibility path"),
            cells(env.reset_path()),
            want(&e["feasibility_path"]),
        );
        r.check(
            &format!("ties seed {seed} reset-step path"),
            cells(env.path()),
            want(&e["reset_step_path"]),
        );
        n += 1;
    }
    Ok(n)
}

fn run(dir: &Path) -> Result<usize, String> {
    let mut r = Report {
        failures: 0,
        shown: 0,
    };
    let n = check_pcg(&load(dir, "pcg64.json")?, &mut r);
    println!("pcg64: {n} seeds/traces checked");
    let n = check_mt(&load(dir, "mt19937.json")?, &mut r);
    println!("mt19937: {n} seeds checked");
    for p in [9, 16, 25] {
        let mut ol_exact = 0;
        let (n, exact, max_ol) = check_scenarios(
            &load(dir, &format!("scenarios-{p}.json"))?,
            p,
            &mut r,
            &mut ol_exact,
        )?;
        println!(
            "scenarios {p} pillars: {exact}/{n} seeds exact (scenario, verdicts, tie words, paths; OL within 4 ulp); OL bit for bit {ol_exact}/{n}, max |OL diff| {max_ol:e} m"
        );
    }
    let n = check_ties(&load(dir, "ties-16.json")?, &mut r)?;
    println!("ties-16: {n} seeds' feasibility and reset-step paths checked");
    Ok(r.failures)
}

fn main() -> ExitCode {
    let Some(arg) = std::env::args().nth(1) else {
        eprintln!("usage: crosscheck_numpy SHARED_DIR");
        return ExitCode::from(2);
    };
    let arg = PathBuf::from(arg);
    let Some(dir) = [
        arg.join("when2replan/numpy-streams"),
        arg.join("numpy-streams"),
    ]
    .into_iter()
    .find(|p| p.is_dir()) else {
        eprintln!(
            "crosscheck_numpy: no when2replan/numpy-streams folder under {}",
            arg.display()
        );
        return ExitCode::from(1);
    };
    match run(&dir) {
        Ok(0) => {
            println!("crosscheck_numpy: all NumPy stream vectors match");
            ExitCode::SUCCESS
        }
        Ok(k) => {
            eprintln!("crosscheck_numpy: {k} mismatches");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("crosscheck_numpy: {e}");
            ExitCode::from(1)
        }
    }
}
