//! The RL controls beyond the paper (`double_q`, `n_step`, `history`): off by default, each
//! changes the trained model when on, and a stopped and resumed run ends with the
//! uninterrupted run's bytes with any of them on (the open n-step windows are saved in the
//! checkpoint, the history window is rebuilt by replaying the episode's actions).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use replan_dqn::{
    DqnConfig, MAX_HISTORY, META_FILE, ProgressInfo, ReplayKind, RunControl, RunMeta, RunStatus,
    Trainer, build_pool, read_meta,
};

use crate::chain_env::ChainEnv;

const OBS: usize = 8;

fn cfg(total: u64) -> DqnConfig {
    DqnConfig {
        seed: 7,
        n_envs: 4,
        total_timesteps: total,
        learning_starts: 200,
        target_update_interval: 200,
        exploration_fraction: 0.3,
        learning_rate: 1e-3,
        batch_size: 32,
        buffer_size: 4000,
        net_arch: vec![32, 32],
        gamma: 0.9,
        log_interval: 500,
        gradient_steps: 2,
        ..DqnConfig::default()
    }
}

fn train(cfg: DqnConfig, dir: Option<&Path>) -> Trainer<ChainEnv> {
    let pool = build_pool(2).unwrap();
    let mut t = Trainer::new(cfg, |_| ChainEnv::new(OBS), &pool, RunMeta::default(), dir).unwrap();
    assert_eq!(
        t.run(&pool, RunControl::default()).unwrap(),
        RunStatus::Finished
    );
    t
}

/// Stops `cfg`'s run at `stop_at` transitions, resumes it on another pool size and checks the
/// end against an uninterrupted run.
fn resume_matches(cfg: DqnConfig, stop_at: u64) {
    let full = train(cfg.clone(), None);
    let dir = tempfile::tempdir().unwrap();
    let pool = build_pool(2).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let mut t = Trainer::new(
        cfg.clone(),
        |_| ChainEnv::new(OBS),
        &pool,
        RunMeta::default(),
        Some(dir.path()),
    )
    .unwrap();
    let flag = stop.clone();
    let mut cb = move |p: &ProgressInfo| {
        if p.total_timesteps >= stop_at {
            flag.store(true, Ordering::SeqCst);
        }
    };
    let status = t
        .run(
            &pool,
            RunControl {
                stop: Some(stop),
                on_step: Some(&mut cb),
                checkpoint_every: None,
            },
        )
        .unwrap();
    assert_eq!(status, RunStatus::Stopped);
    drop(t);
    let meta = read_meta(&dir.path().join(META_FILE)).unwrap();
    assert_eq!(meta.config, cfg);
    let pending = meta.resume.as_ref().unwrap().n_step_pending.len();
    assert_eq!(pending, cfg.n_step - 1, "{cfg:?}");
    let pool1 = build_pool(1).unwrap();
    let mut r = Trainer::resume(dir.path(), |_| ChainEnv::new(OBS), &pool1).unwrap();
    assert_eq!(
        r.run(&pool1, RunControl::default()).unwrap(),
        RunStatus::Finished
    );
    assert_eq!(r.counters(), full.counters(), "{cfg:?}");
    assert_eq!(r.replay(), full.replay(), "{cfg:?}");
    assert_eq!(
        r.model_bytes().unwrap(),
        full.model_bytes().unwrap(),
        "{cfg:?}"
    );
}

#[test]
fn resume_is_byte_identical_with_n_step_3() {
    for replay in [ReplayKind::PerQ, ReplayKind::Uniform] {
        resume_matches(
            DqnConfig {
                n_step: 3,
                replay,
                ..cfg(4000)
            },
            2000,
        );
    }
}

#[test]
fn resume_is_byte_identical_with_history_2() {
    resume_matches(
        DqnConfig {
            history: 2,
            ..cfg(4000)
        },
        2000,
    );
}

#[test]
fn resume_is_byte_identical_with_every_control_on() {
    resume_matches(
        DqnConfig {
            double_q: true,
            n_step: 3,
            history: 2,
            ..cfg(4000)
        },
        2004,
    );
}

#[test]
fn each_control_changes_the_model_and_the_default_is_off() {
    let d = DqnConfig::default();
    assert!(!d.double_q && d.n_step == 1 && d.history == 0);
    let base = train(cfg(1200), None).model_bytes().unwrap();
    for c in [
        DqnConfig {
            double_q: true,
            ..cfg(1200)
        },
        DqnConfig {
            n_step: 3,
            ..cfg(1200)
        },
        DqnConfig {
            history: 1,
            ..cfg(1200)
        },
    ] {
        assert_ne!(train(c.clone(), None).model_bytes().unwrap(), base, "{c:?}");
    }
    // the history model reads 8 x 3 inputs
    let t = train(
        DqnConfig {
            history: 2,
            ..cfg(400)
        },
        None,
    );
    assert_eq!(t.online().layers()[0].in_dim, OBS * 3);
}

#[test]
fn the_chain_is_learned_with_every_control_on() {
    let t = train(
        DqnConfig {
            double_q: true,
            n_step: 3,
            history: 1,
            gradient_steps: -1,
            ..cfg(3000)
        },
        None,
    );
    // the greedy policy on the stacked input: play the chain with a history of 1
    let net = t.online();
    let mut ok = 0;
    for seed in 0..20u64 {
        let mut env = replan_dqn::HistoryEnv::new(ChainEnv::new(OBS), 1);
        let mut obs = replan_pomdp::Env::reset(&mut env, 1000 + seed);
        loop {
            let s = replan_pomdp::Env::step(&mut env, net.act(&obs));
            obs = s.obs.clone();
            if s.done() {
                ok += usize::from(replan_pomdp::Env::last_success(&env));
                break;
            }
        }
    }
    assert_eq!(ok, 20);
}

#[test]
fn the_controls_are_validated_and_left_out_of_default_configs() {
    for (c, field) in [
        (
            DqnConfig {
                n_step: 0,
                ..DqnConfig::default()
            },
            "n_step",
        ),
        (
            DqnConfig {
                n_step: 101,
                ..DqnConfig::default()
            },
            "n_step",
        ),
        (
            DqnConfig {
                history: MAX_HISTORY + 1,
                ..DqnConfig::default()
            },
            "history",
        ),
    ] {
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(&format!("`{field}`")), "{e}");
    }
    // a default config serialises without them (old files, cache keys and checkpoint.json
    // stay as they were) and an old file without them reads as the default
    let json = serde_json::to_string(&DqnConfig::default()).unwrap();
    for k in ["double_q", "n_step", "history"] {
        assert!(!json.contains(k), "{json}");
    }
    let back: DqnConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, DqnConfig::default());
    let on: DqnConfig =
        serde_json::from_str(r#"{"double_q": true, "n_step": 3, "history": 2}"#).unwrap();
    assert!(on.double_q && on.n_step == 3 && on.history == 2);
    let text = serde_json::to_string(&on).unwrap();
    assert_eq!(serde_json::from_str::<DqnConfig>(&text).unwrap(), on);
}

/// The trainer-level check of `training.rs::host_and_candle_learners_train_the_same_model_bytes`
/// with the controls on: Double DQN's extra forward pass and the n-step discounts keep the host
/// kernel on candle's bits over a whole training.
#[test]
fn host_and_candle_learners_train_the_same_model_bytes_with_the_controls_on() {
    let c = DqnConfig {
        double_q: true,
        n_step: 3,
        history: 1,
        ..cfg(2000)
    };
    let host = train(c.clone(), None);
    assert!(host.counters().n_updates > 400, "{:?}", host.counters());
    let candle = train(
        DqnConfig {
            learner: replan_dqn::LearnerKind::Candle,
            ..c
        },
        None,
    );
    assert_eq!(host.model_bytes().unwrap(), candle.model_bytes().unwrap());
}
