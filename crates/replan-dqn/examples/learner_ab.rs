//! Old vs new gradient step, interleaved: one candle step, one host step, repeated, on the
//! bench's batch (128, 62-128-128-2, PER q-error priorities), so that the load of a shared
//! machine hits both alike. Prints each kernel's median and quartiles and the ratio of the
//! medians, and checks that both learners stay bit-identical throughout. On Linux it also
//! measures on-CPU time (`/proc/thread-self/schedstat`, time this thread actually ran, so
//! waiting for a core shared with other jobs is left out) over alternating blocks of 25 steps.
//! `RAYON_NUM_THREADS=1 cargo run --release -p replan-dqn --example learner_ab -- [steps]`

use std::time::Instant;

use nav_world::rng::{stream_rng, uniform};
use replan_dqn::{
    Adam, Batch, IsWeights, Learner, LearnerKind, LossConfig, PerConfig, PerReplay, PriorityError,
    VecTransition, pytorch_default_init,
};

fn batches() -> Vec<Batch> {
    let (slots, envs, d) = (500, 20, 62);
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
    let mut rng = stream_rng(3, 3);
    (0..16).map(|_| r.sample(128, &mut rng)).collect()
}

fn quartiles(mut v: Vec<f64>) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    [at(0.25), at(0.5), at(0.75)]
}

/// Nanoseconds this thread has run on a CPU (Linux), if readable.
fn on_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let m = pytorch_default_init(&[62, 128, 128, 2], 0);
    let adam = Adam::new(1e-4, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
    let mut host =
        Learner::with_kind(m.clone(), m.clone(), adam.clone(), LearnerKind::Host).unwrap();
    let mut cand = Learner::with_kind(m.clone(), m, adam, LearnerKind::Candle).unwrap();
    let loss = LossConfig {
        gamma: 0.99,
        max_grad_norm: 10.0,
        is_weights: IsWeights::Scalar,
        double_q: false,
    };
    let prio = Some(PriorityError::QDiff);
    let bs = batches();
    let (mut th, mut tc) = (Vec::new(), Vec::new());
    for i in 0..steps + 20 {
        let b = &bs[i % bs.len()];
        let t0 = Instant::now();
        let c = cand.step(b, loss, prio).unwrap();
        let t1 = Instant::now();
        let h = host.step(b, loss, prio).unwrap();
        let t2 = Instant::now();
        assert_eq!(c, h, "step {i}: host and candle differ");
        if i % 150 == 149 {
            host.copy_target().unwrap();
            cand.copy_target().unwrap();
        }
        if i >= 20 {
            tc.push((t1 - t0).as_secs_f64() * 1e6);
            th.push((t2 - t1).as_secs_f64() * 1e6);
        }
    }
    assert!(host.online_host == cand.online_host, "parameters differ");
    let block = 25;
    let (mut cc, mut ch) = (Vec::new(), Vec::new());
    if on_cpu_ns().is_some() {
        for r in 0..(steps / block).max(4) {
            for (learner, out) in [(&mut cand, &mut cc), (&mut host, &mut ch)] {
                let t0 = on_cpu_ns().unwrap_or(0);
                for i in 0..block {
                    learner
                        .step(&bs[(r * block + i) % bs.len()], loss, prio)
                        .unwrap();
                }
                let t1 = on_cpu_ns().unwrap_or(0);
                out.push((t1 - t0) as f64 / 1e3 / block as f64);
            }
        }
    }
    let (qc, qh) = (quartiles(tc), quartiles(th));
    println!("{steps} interleaved steps (after 20 warm-up), microseconds [q25 median q75]");
    println!("candle: {:.0} {:.0} {:.0}", qc[0], qc[1], qc[2]);
    println!("host:   {:.0} {:.0} {:.0}", qh[0], qh[1], qh[2]);
    println!("ratio of medians candle / host: {:.2}", qc[1] / qh[1]);
    println!("bit-identical: loss, priorities and parameters at every step");
    if !cc.is_empty() {
        let (qc, qh) = (quartiles(cc), quartiles(ch));
        println!(
            "on-CPU time per step, {block}-step blocks alternating, microseconds [q25 median q75]"
        );
        println!("candle: {:.0} {:.0} {:.0}", qc[0], qc[1], qc[2]);
        println!("host:   {:.0} {:.0} {:.0}", qh[0], qh[1], qh[2]);
        println!("ratio of medians candle / host: {:.2}", qc[1] / qh[1]);
    }
}
