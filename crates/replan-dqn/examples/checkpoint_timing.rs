//! The cost of periodic checkpoints on the paper's 100 000-transition run (20 envs, 100 000
//! replay capacity, 62 values per observation): collects the transitions on a trivial env
//! without training, once with `checkpoint_every` = 10 000 and once with no periodic
//! checkpoint, and prints both wall times, the difference, the number of checkpoints and the
//! size of the last state folder. The difference is what checkpointing adds to a real run.
//! `cargo run --release -p replan-dqn --example checkpoint_timing [-- EVERY]`

use std::path::Path;
use std::time::Instant;

use nav_world::rng::{SimRng, rng_from_u64, uniform};
use replan_dqn::checkpoint::RunMeta;
use replan_dqn::progress::ProgressInfo;
use replan_dqn::{DqnConfig, RunControl, RunStatus, Trainer, build_pool};
use replan_pomdp::{Env, Step};

/// 62 random values per step, episodes of 50 steps.
struct Noise {
    rng: SimRng,
    t: u32,
}

impl Env for Noise {
    fn obs_dim(&self) -> usize {
        62
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: u64) -> Vec<f32> {
        self.rng = rng_from_u64(seed);
        self.t = 0;
        (0..62)
            .map(|_| uniform(&mut self.rng, -5.0, 5.0) as f32)
            .collect()
    }
    fn step(&mut self, _action: usize) -> Step {
        self.t += 1;
        Step {
            obs: (0..62)
                .map(|_| uniform(&mut self.rng, -5.0, 5.0) as f32)
                .collect(),
            reward: 0.0,
            terminated: self.t >= 50,
            truncated: false,
        }
    }
}

fn dir_bytes(p: &Path) -> u64 {
    std::fs::read_dir(p).map_or(0, |d| {
        d.map(|e| {
            let e = e.expect("entry");
            if e.path().is_dir() {
                dir_bytes(&e.path())
            } else {
                e.metadata().map_or(0, |m| m.len())
            }
        })
        .sum()
    })
}

/// Wall seconds of the run, checkpoints written, bytes of the largest state folder seen.
fn run(every: Option<u64>) -> (f64, u64, u64) {
    let pool = build_pool(2).expect("pool");
    let dir = tempfile::tempdir().expect("tempdir");
    let cfg = DqnConfig {
        learning_starts: 200_000, // no gradient steps: only collection and checkpoints
        ..DqnConfig::default()
    };
    let mut t = Trainer::new(
        cfg,
        |_| Noise {
            rng: rng_from_u64(0),
            t: 0,
        },
        &pool,
        RunMeta::default(),
        Some(dir.path()),
    )
    .expect("trainer");
    let (mut written, mut largest, mut last_at) = (0u64, 0u64, None);
    let out = dir.path().to_path_buf();
    let n = every.unwrap_or(0);
    let mut watch = |p: &ProgressInfo| {
        // the checkpoint of step t is on disk at the next step's callback (20 envs)
        let after = p.total_timesteps.saturating_sub(20);
        if n == 0 || after == 0 || !after.is_multiple_of(n) {
            return;
        }
        if let Ok(meta) = replan_dqn::checkpoint::read_meta(&out.join("checkpoint.json"))
            && let Some(rs) = meta.resume
            && last_at != Some(meta.counters.num_timesteps)
        {
            last_at = Some(meta.counters.num_timesteps);
            written += 1;
            let state = out.join(rs.dir.unwrap_or_default());
            largest = largest.max(dir_bytes(&state));
        }
    };
    let start = Instant::now();
    let status = t
        .run(
            &pool,
            RunControl {
                stop: None,
                on_step: Some(&mut watch),
                checkpoint_every: every,
            },
        )
        .expect("run");
    let secs = start.elapsed().as_secs_f64();
    assert_eq!(status, RunStatus::Finished);
    assert_eq!(t.counters().num_timesteps, 100_000);
    (secs, written, largest)
}

fn main() {
    let every = std::env::args().nth(1).map_or(10_000, |s| {
        s.parse().expect("EVERY: a number of transitions")
    });
    let (base, _, _) = run(None);
    let (with, n, bytes) = run(Some(every));
    println!(
        "100k transitions: {base:.2} s without periodic checkpoints, {with:.2} s with one every \
         {every} ({n} written, largest state folder {:.1} MB): +{:.2} s, {:.2} s per checkpoint",
        bytes as f64 / 1e6,
        with - base,
        (with - base) / n.max(1) as f64
    );
}
