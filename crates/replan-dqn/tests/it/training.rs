//! Trainer tests on the chain env: learning, determinism across pool sizes, stop + resume.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use replan_dqn::{DqnConfig, LearnerKind, ReplayKind, RunControl, RunStatus, Trainer, build_pool};
use replan_dqn::{META_FILE, ProgressInfo, RunMeta, STATE_DIR_PREFIX, read_meta};

use crate::chain_env::{ChainEnv, LEN, greedy_success};

const OBS: usize = 8;

fn small_cfg(total: u64) -> DqnConfig {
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
        ..DqnConfig::default()
    }
}

fn train(cfg: DqnConfig, threads: usize) -> Trainer<ChainEnv> {
    let pool = build_pool(threads).unwrap();
    let mut t = Trainer::new(cfg, |_| ChainEnv::new(OBS), &pool, RunMeta::default(), None).unwrap();
    assert_eq!(
        t.run(&pool, RunControl::default()).unwrap(),
        RunStatus::Finished
    );
    t
}

#[test]
fn learns_the_optimal_policy_on_the_chain() {
    for replay in [ReplayKind::PerQ, ReplayKind::Uniform] {
        let t = train(
            DqnConfig {
                replay,
                ..small_cfg(3000)
            },
            2,
        );
        let net = t.online();
        // go on green, wait on red, at every non-terminal position
        for pos in 0..LEN {
            for green in [true, false] {
                let mut o = vec![0.0; OBS];
                o[pos] = 1.0;
                o[LEN + 1] = if green { 1.0 } else { -1.0 };
                assert_eq!(
                    net.act(&o),
                    usize::from(green),
                    "{replay:?} pos {pos} green {green}: {:?}",
                    net.q_values(&o)
                );
            }
        }
        assert_eq!(greedy_success(net, OBS, 20), 1.0, "{replay:?}");
        let c = t.counters();
        assert_eq!(c.num_timesteps, 3000);
        // trains after every 2 vector steps once num_timesteps > 200: (3000 - 208) / 8 + 1 calls of 8
        assert_eq!(c.n_updates, ((3000 - 208) / 8 + 1) * 8);
    }
}

#[test]
fn same_seed_same_weight_bytes_for_any_pool_size() {
    for replay in [ReplayKind::PerQ, ReplayKind::PerTd, ReplayKind::Uniform] {
        let cfg = DqnConfig {
            replay,
            gradient_steps: 4,
            ..small_cfg(600)
        };
        let a = train(cfg.clone(), 1).model_bytes().unwrap();
        let b = train(cfg.clone(), 2).model_bytes().unwrap();
        assert_eq!(a, b, "{replay:?}");
        let c = train(DqnConfig { seed: 8, ..cfg }, 2)
            .model_bytes()
            .unwrap();
        assert_ne!(a, c, "{replay:?}");
    }
}

/// 5000 transitions with the paper's network width and batch (8-128-128-2, batch 128; the
/// chain env's 8 inputs) and PER q-error: the default learner (host kernel) gives the same
/// model bytes on 1 and 2 env threads and for two runs of the same seed, and the candle learner
/// gives the very same bytes (the host kernel repeats candle's float operations).
#[test]
fn host_and_candle_learners_train_the_same_model_bytes() {
    let cfg = DqnConfig {
        batch_size: 128,
        net_arch: vec![128, 128],
        gradient_steps: 4,
        ..small_cfg(5000)
    };
    assert_eq!(cfg.learner, LearnerKind::Host);
    let host1 = train(cfg.clone(), 1);
    let a = host1.model_bytes().unwrap();
    assert!(host1.counters().n_updates > 2000, "{:?}", host1.counters());
    assert_eq!(
        a,
        train(cfg.clone(), 2).model_bytes().unwrap(),
        "1 vs 2 threads"
    );
    assert_eq!(
        a,
        train(cfg.clone(), 2).model_bytes().unwrap(),
        "same seed twice"
    );
    let candle = train(
        DqnConfig {
            learner: LearnerKind::Candle,
            ..cfg.clone()
        },
        2,
    );
    assert_eq!(a, candle.model_bytes().unwrap(), "host vs candle learner");
    assert_eq!(host1.counters(), candle.counters());
    assert_ne!(
        a,
        train(DqnConfig { seed: 8, ..cfg }, 2)
            .model_bytes()
            .unwrap()
    );
}

#[test]
fn interrupted_and_resumed_run_matches_an_uninterrupted_one() {
    // 2 gradient steps per roll-out keeps the test fast; training starts at 208
    let cfg = DqnConfig {
        gradient_steps: 2,
        ..small_cfg(4000)
    };
    let full = train(cfg.clone(), 2);
    assert_eq!(full.counters().n_updates, ((4000 - 208) / 8 + 1) * 2);

    let dir = tempfile::tempdir().unwrap();
    let pool = build_pool(2).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let mut t = Trainer::new(
        cfg.clone(),
        |_| ChainEnv::new(OBS),
        &pool,
        RunMeta {
            map: "chain".into(),
            ..Default::default()
        },
        Some(dir.path()),
    )
    .unwrap();
    let flag = stop.clone();
    let mut cb = move |p: &ProgressInfo| {
        if p.total_timesteps >= 2000 {
            flag.store(true, Ordering::SeqCst);
        }
    };
    let status = t
        .run(
            &pool,
            RunControl {
                stop: Some(stop.clone()),
                on_step: Some(&mut cb),
                checkpoint_every: None,
            },
        )
        .unwrap();
    assert_eq!(status, RunStatus::Stopped);
    assert_eq!(t.counters().num_timesteps, 2000);
    drop(t);
    let meta = read_meta(&dir.path().join(META_FILE)).unwrap();
    assert!(meta.resume.is_some() && !meta.finished);
    assert_eq!(meta.meta.map, "chain");
    // resume with a different pool size
    let pool1 = build_pool(1).unwrap();
    let mut r = Trainer::resume(dir.path(), |_| ChainEnv::new(OBS), &pool1).unwrap();
    assert_eq!(
        r.run(&pool1, RunControl::default()).unwrap(),
        RunStatus::Finished
    );
    assert_eq!(r.counters(), full.counters());
    assert_eq!(r.model_bytes().unwrap(), full.model_bytes().unwrap());
    let meta = read_meta(&dir.path().join(META_FILE)).unwrap();
    assert!(meta.finished && meta.resume.is_none());
    // progress.csv: header + one row per 500 transitions, across both sessions
    let csv = std::fs::read_to_string(dir.path().join("progress.csv")).unwrap();
    let lines: Vec<_> = csv.lines().collect();
    assert!(lines[0].starts_with("rollout/ep_len_mean,rollout/ep_rew_mean"));
    assert_eq!(lines.len(), 1 + 8, "{csv}");
    assert!(lines[8].contains(",4000,"), "{}", lines[8]);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.path().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn without_fps(csv: &str) -> Vec<String> {
    csv.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(5); // time/fps: wall clock
            f.join(",")
        })
        .collect()
}

/// A kill (SIGKILL: no chance to save) right after step 2600 leaves the periodic checkpoint of
/// 2000 and progress rows up to 2500; resuming from it drops those rows, redoes them, and ends
/// with the uninterrupted run's weights and counters.
#[test]
fn resume_from_a_periodic_checkpoint_after_a_kill_matches_an_uninterrupted_run() {
    let cfg = DqnConfig {
        gradient_steps: 2,
        ..small_cfg(4000)
    };
    let work = tempfile::tempdir().unwrap();
    let (full_dir, killed) = (work.path().join("full"), work.path().join("killed"));
    let pool = build_pool(2).unwrap();
    let mut full = Trainer::new(
        cfg.clone(),
        |_| ChainEnv::new(OBS),
        &pool,
        RunMeta::default(),
        Some(&full_dir),
    )
    .unwrap();
    let (src, dst) = (full_dir.clone(), killed.clone());
    let mut snapshot = move |p: &ProgressInfo| {
        if p.total_timesteps == 2600 {
            copy_dir(&src, &dst);
        }
    };
    let status = full
        .run(
            &pool,
            RunControl {
                stop: None,
                on_step: Some(&mut snapshot),
                checkpoint_every: Some(1000),
            },
        )
        .unwrap();
    assert_eq!(status, RunStatus::Finished);
    // the finished run keeps no state folder
    let states = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter(|e| {
                let n = e.as_ref().unwrap().file_name();
                n.to_string_lossy().starts_with(STATE_DIR_PREFIX)
            })
            .count()
    };
    assert_eq!(states(&full_dir), 0);
    let meta = read_meta(&killed.join(META_FILE)).unwrap();
    assert_eq!(meta.counters.num_timesteps, 2000);
    assert_eq!(states(&killed), 1);
    let rows = |d: &Path| std::fs::read_to_string(d.join("progress.csv")).unwrap();
    assert_eq!(rows(&killed).lines().count(), 1 + 5); // 500 .. 2500
    let mut r = Trainer::resume(&killed, |_| ChainEnv::new(OBS), &pool).unwrap();
    assert_eq!(
        r.run(&pool, RunControl::default()).unwrap(),
        RunStatus::Finished
    );
    assert_eq!(r.counters(), full.counters());
    assert_eq!(r.model_bytes().unwrap(), full.model_bytes().unwrap());
    assert_eq!(without_fps(&rows(&killed)), without_fps(&rows(&full_dir)));
    assert_eq!(rows(&killed).lines().count(), 1 + 8);
}

#[test]
fn resume_detects_a_nondeterministic_env() {
    let dir = tempfile::tempdir().unwrap();
    let pool = build_pool(1).unwrap();
    let stop = Arc::new(AtomicBool::new(true));
    let mut t = Trainer::new(
        small_cfg(400),
        |_| ChainEnv::new(OBS),
        &pool,
        RunMeta::default(),
        Some(dir.path()),
    )
    .unwrap();
    assert_eq!(
        t.run(
            &pool,
            RunControl {
                stop: Some(stop),
                on_step: None,
                checkpoint_every: None,
            }
        )
        .unwrap(),
        RunStatus::Stopped
    );
    // tamper with a saved observation
    let p = dir.path().join(META_FILE);
    let mut meta = read_meta(&p).unwrap();
    let rs = meta.resume.as_mut().unwrap();
    rs.envs[2].obs[0] += 1.0;
    std::fs::write(&p, serde_json::to_vec(&meta).unwrap()).unwrap();
    let err = Trainer::resume(dir.path(), |_| ChainEnv::new(OBS), &pool)
        .err()
        .unwrap();
    assert!(err.to_string().contains("env 2"), "{err}");
}

#[test]
fn config_uses_kebab_names_and_rejects_unknown_fields() {
    let c: DqnConfig =
        toml_like(r#"{"replay": "per-td", "is_weights": "per-sample", "buffer_size": 800000}"#);
    assert_eq!(c.replay, ReplayKind::PerTd);
    assert_eq!(c.buffer_size, 800_000);
    assert_eq!(c.n_envs, 20);
    let e = serde_json::from_str::<DqnConfig>(r#"{"bufer_size": 1}"#).unwrap_err();
    assert!(e.to_string().contains("bufer_size"), "{e}");
    assert_eq!(ReplayKind::from_cli_name("per-q"), Some(ReplayKind::PerQ));
    assert_eq!(ReplayKind::Uniform.cli_name(), "uniform");
    let bad = DqnConfig {
        n_envs: 0,
        ..DqnConfig::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("n_envs"));
}

fn toml_like(s: &str) -> DqnConfig {
    serde_json::from_str(s).unwrap()
}
