//! The viewer's page against the simulator: the robot positions embedded in the page (read back
//! from the HTML) are the ones a separate traced run of the same seed records, step by step.

use replan_figures::{embedded_json, trace_episode};
use replan_pomdp::{EnvLayer, EnvText};
use replan_run::{Silent, ViewRequest, named_policy};

fn spec() -> replan_pomdp::EnvSpec {
    EnvLayer::parse(EnvText {
        map: Some("16"),
        ..EnvText::default()
    })
    .expect("map 16")
    .finish()
}

#[test]
fn embedded_positions_are_the_simulators() {
    let seed = 37;
    let out = ViewRequest {
        env: spec(),
        seed,
        strategies: "time-based,distance-based".into(),
        model: None,
    }
    .run(&Silent)
    .expect("view");
    let json = embedded_json(&out.html).expect("the page embeds #replan-data");
    let data: serde_json::Value = serde_json::from_str(json).expect("valid JSON");
    assert_eq!(data["format"], "replan-view/1");
    let episodes = data["episodes"].as_array().expect("episodes");
    assert_eq!(episodes.len(), 2);

    for (i, name) in ["time-based", "distance-based"].into_iter().enumerate() {
        // An independent run through the figures' tracing path (what `replan render` draws).
        let resolved = spec().resolve_named().expect("resolves");
        let mut env = resolved.build().expect("env");
        let factory = named_policy(name, None, &Silent).expect("rule");
        let mut policy = factory();
        let (run, trace) =
            trace_episode(&mut env, policy.as_mut(), seed, &resolved.label, name).expect("episode");
        let ep = &episodes[i];
        assert_eq!(ep["strategy"], name);
        assert_eq!(ep["control_steps"].as_u64(), Some(run.record.control_steps));
        assert_eq!(ep["nr"].as_u64(), Some(run.record.nr));
        let robot = ep["robot"].as_array().expect("robot");
        assert_eq!(robot.len(), trace.robot.len());
        assert!(robot.len() > 50, "a short episode: {}", robot.len());
        let last = robot.len() - 1;
        for k in [0, 1, 10, last / 2, last] {
            let p = &robot[k];
            let (x, y) = (p[0].as_f64().expect("x"), p[1].as_f64().expect("y"));
            let sim = trace.robot[k];
            assert!(
                (x - sim.x).abs() <= 0.005 && (y - sim.y).abs() <= 0.005,
                "{name} step {k}: page ({x}, {y}) against simulator ({}, {})",
                sim.x,
                sim.y
            );
        }
        // The robot moves, so the check above compares distinct positions.
        assert_ne!(robot[0], robot[last / 2]);
        assert_eq!(
            ep["lidar"].as_array().map(Vec::len),
            Some(trace.robot.len())
        );
        assert_eq!(
            ep["paths"].as_array().map(Vec::len),
            Some(trace.paths.len())
        );
    }
}

#[test]
fn an_oracle_page_carries_both_branch_values() {
    let out = ViewRequest {
        env: spec(),
        seed: 3,
        strategies: "oracle:horizon=20".into(),
        model: None,
    }
    .run(&Silent)
    .expect("view");
    let ep = &out.data.episodes[0];
    assert!(!ep.decisions.is_empty());
    for d in &ep.decisions {
        let (Some(k), Some(r)) = (d.values[0], d.values[1]) else {
            panic!("a value is missing: {d:?}");
        };
        // The oracle takes replan only when its branch is worth at least as much (ties go to
        // the continuation); the page rounds to hundredths.
        assert!(
            d.action != "replan" || k <= r + 0.011,
            "replan chosen with keep {k} > replan {r}"
        );
    }
}

#[test]
fn unknown_strategy_is_an_input_error() {
    let e = ViewRequest {
        env: spec(),
        seed: 0,
        strategies: "time-based,no-such-rule".into(),
        model: None,
    }
    .run(&Silent)
    .expect_err("refused");
    assert!(e.is_input(), "{e}");
    assert!(e.to_string().contains("no-such-rule"), "{e}");
}
