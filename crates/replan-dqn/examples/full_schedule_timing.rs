//! Runs the trainer with the paper's settings (100 000 transitions, 20 envs, PER q-error,
//! batch 128, 96 000 gradient steps) on a trivial 62-value environment, prints the counters
//! and the wall time, and asserts the SB3 schedule end to end. Measures the training cost
//! without the navigation simulator. Run single-threaded candle:
//! `RAYON_NUM_THREADS=1 cargo run --release -p replan-dqn --example full_schedule_timing`

use std::time::Instant;

use nav_world::rng::{SimRng, rng_from_u64, uniform};
use replan_dqn::RunMeta;
use replan_dqn::{DqnConfig, RunControl, RunStatus, Trainer, build_pool};
use replan_pomdp::{Env, Step};

/// 62 random values per step; episodes of 50 steps; reward 1 at the end if the last action was 1.
struct Noise {
    rng: SimRng,
    t: u32,
}

impl Noise {
    fn obs(&mut self) -> Vec<f32> {
        (0..62)
            .map(|_| uniform(&mut self.rng, -5.0, 5.0) as f32)
            .collect()
    }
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
        self.obs()
    }
    fn step(&mut self, action: usize) -> Step {
        self.t += 1;
        let end = self.t >= 50;
        Step {
            obs: self.obs(),
            reward: if end && action == 1 { 1.0 } else { 0.0 },
            terminated: end,
            truncated: false,
        }
    }
}

fn main() {
    let pool = build_pool(2).expect("pool");
    let cfg = DqnConfig::default();
    let mut t = Trainer::new(
        cfg,
        |_| Noise {
            rng: rng_from_u64(0),
            t: 0,
        },
        &pool,
        RunMeta::default(),
        None,
    )
    .expect("trainer");
    let start = Instant::now();
    let status = t.run(&pool, RunControl::default()).expect("run");
    let secs = start.elapsed().as_secs_f64();
    let c = t.counters();
    println!(
        "{c:?} epsilon {} in {secs:.1} s ({:.0} us per gradient step incl. env)",
        t.epsilon(),
        secs * 1e6 / c.n_updates as f64
    );
    assert_eq!(status, RunStatus::Finished);
    assert_eq!(c.num_timesteps, 100_000);
    assert_eq!(c.vector_steps, 5000);
    assert_eq!(c.n_updates, 96_000);
    assert_eq!(c.episodes, 2000);
    assert_eq!(t.epsilon(), 0.05);
}
