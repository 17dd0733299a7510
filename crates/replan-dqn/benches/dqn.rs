//! Benches (divan): one gradient step (batch 128, 62-128-128-2) with the host kernel and with
//! the candle reference (single-threaded candle is its intended setting: run with
//! RAYON_NUM_THREADS=1; `examples/learner_ab.rs` alternates the two step by step), one QMlp
//! decision (62 inputs, and a history-3 student's 248), one PER sample of 128, and the replay part of a periodic checkpoint (a full 100k-transition buffer encoded and
//! written atomically). Each bench asserts its output so a broken build cannot report a fast
//! time.

use divan::Bencher;
use nav_world::rng::{stream_rng, uniform};
use replan_dqn::{
    Adam, IsWeights, Learner, LearnerKind, LossConfig, ObsHistory, PerConfig, PerReplay,
    PriorityError, Replay, VecTransition, encode_replay, pytorch_default_init,
};

fn main() {
    divan::main();
}

fn filled_per() -> PerReplay {
    let (slots, envs, d) = (5000, 20, 62);
    let mut r = PerReplay::new(slots, envs, d, PerConfig::default());
    let mut rng = stream_rng(1, 1);
    for _ in 0..slots {
        let obs: Vec<f32> = (0..envs * d)
            .map(|_| uniform(&mut rng, -5.0, 5.0) as f32)
            .collect();
        let actions: Vec<u32> = (0..envs).map(|k| (k % 2) as u32).collect();
        r.add(&VecTransition {
            obs: &obs,
            next_obs: &obs,
            actions: &actions,
            rewards: &vec![0.5; envs],
            dones: &vec![false; envs],
            timeouts: &vec![false; envs],
            discounts: None,
        });
    }
    let mut rng = stream_rng(2, 2);
    for _ in 0..50 {
        let b = r.sample(128, &mut rng);
        let errs: Vec<f64> = (0..128).map(|_| uniform(&mut rng, 0.0, 2.0)).collect();
        r.update_priorities(&b.tree_idx, &errs);
    }
    r
}

fn gradient_step(b: Bencher<'_, '_>, kind: LearnerKind) {
    let m = pytorch_default_init(&[62, 128, 128, 2], 0);
    let adam = Adam::new(1e-4, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
    let mut learner = Learner::with_kind(m.clone(), m, adam, kind).unwrap();
    let mut per = filled_per();
    let mut rng = stream_rng(3, 3);
    let batch = per.sample(128, &mut rng);
    let loss = LossConfig {
        gamma: 0.99,
        max_grad_norm: 10.0,
        is_weights: IsWeights::Scalar,
        double_q: false,
    };
    b.bench_local(|| {
        let r = learner
            .step(&batch, loss, Some(PriorityError::QDiff))
            .unwrap();
        assert!(r.loss.is_finite() && r.priority_errors.len() == 128);
        r
    });
}

/// The default learner (host kernel).
#[divan::bench(sample_count = 200)]
fn gradient_step_batch128(b: Bencher<'_, '_>) {
    gradient_step(b, LearnerKind::Host);
}

/// The candle reference (`learner = "candle"`), same bits.
#[divan::bench(sample_count = 200)]
fn gradient_step_batch128_candle(b: Bencher<'_, '_>) {
    gradient_step(b, LearnerKind::Candle);
}

#[divan::bench(sample_count = 1000)]
fn qmlp_decision(b: Bencher<'_, '_>) {
    let m = pytorch_default_init(&[62, 128, 128, 2], 0);
    let obs: Vec<f32> = (0..62).map(|k| 3.0 * (0.37 * k as f32).sin()).collect();
    let expect = m.act(&obs);
    b.bench_local(|| {
        let a = m.act(divan::black_box(&obs));
        assert_eq!(a, expect);
        a
    });
}

/// A decision of a history-3 student (`replan imitate`'s default, 248-128-128-2): the window's
/// shift and the forward pass, as `DqnPolicy::act` does them.
#[divan::bench(sample_count = 1000)]
fn qmlp_decision_history3(b: Bencher<'_, '_>) {
    let m = pytorch_default_init(&[248, 128, 128, 2], 0);
    let obs: Vec<f32> = (0..62).map(|k| 3.0 * (0.37 * k as f32).sin()).collect();
    let mut h = ObsHistory::new(62, 3);
    let expect = m.act(h.push(&obs));
    b.bench_local(|| {
        let a = m.act(h.push(divan::black_box(&obs)));
        assert_eq!(a, expect);
        a
    });
}

#[divan::bench(sample_count = 500)]
fn per_sample_128(b: Bencher<'_, '_>) {
    let mut per = filled_per();
    let mut rng = stream_rng(4, 4);
    b.bench_local(|| {
        let s = per.sample(128, &mut rng);
        assert_eq!(s.n, 128);
        s
    });
}

/// The replay snapshot of a resumable checkpoint at full capacity (100 000 transitions of 62
/// values, the paper's buffer), encoded and written through a temp file, fsync and rename.
#[divan::bench(sample_count = 10)]
fn checkpoint_replay_100k(b: Bencher<'_, '_>) {
    let replay = Replay::Per(filled_per());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("replay.bin");
    b.bench_local(|| {
        let bytes = encode_replay(&replay);
        assert!(bytes.len() > 100_000 * 62 * 8);
        nav_world::write_atomic(&path, &bytes).unwrap();
        bytes.len()
    });
}
