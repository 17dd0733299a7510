//! A tiny deterministic test environment: a "traffic light" chain.
//!
//! Positions 0..=LEN; the goal is LEN. Each step a light is green or red (drawn from the
//! env's own RNG, seeded by `reset`). Action 1 (go) on green advances one cell, on red it
//! crashes (terminated, reward 0); action 0 (wait) stays. Reaching the goal gives reward 1.
//! Episodes are truncated after MAX_STEPS. The optimal policy goes iff the light is green,
//! so a learner must read the observation. Observation: one-hot position (LEN+1) + light bit
//! + padding up to `obs_dim`.

use nav_world::rng::{SimRng, below, rng_from_u64};
use replan_pomdp::{Env, Step};

pub const LEN: usize = 3;
pub const MAX_STEPS: u32 = 12;

pub struct ChainEnv {
    obs_dim: usize,
    pos: usize,
    green: bool,
    steps: u32,
    rng: SimRng,
    success: bool,
}

impl ChainEnv {
    pub fn new(obs_dim: usize) -> Self {
        assert!(obs_dim > LEN + 1);
        ChainEnv {
            obs_dim,
            pos: 0,
            green: false,
            steps: 0,
            rng: rng_from_u64(0),
            success: false,
        }
    }

    fn obs(&self) -> Vec<f32> {
        let mut o = vec![0.0; self.obs_dim];
        o[self.pos] = 1.0;
        o[LEN + 1] = if self.green { 1.0 } else { -1.0 };
        o
    }

    fn draw_light(&mut self) {
        self.green = below(&mut self.rng, 2) == 1;
    }
}

impl Env for ChainEnv {
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: u64) -> Vec<f32> {
        self.rng = rng_from_u64(seed);
        self.pos = 0;
        self.steps = 0;
        self.draw_light();
        self.obs()
    }
    fn step(&mut self, action: usize) -> Step {
        self.steps += 1;
        let (mut reward, mut terminated) = (0.0, false);
        if action == 1 {
            if self.green {
                self.pos += 1;
                if self.pos == LEN {
                    reward = 1.0;
                    terminated = true;
                }
            } else {
                terminated = true;
            }
        }
        self.success = terminated && reward > 0.0;
        let truncated = self.steps >= MAX_STEPS;
        self.draw_light();
        Step {
            obs: self.obs(),
            reward,
            terminated,
            truncated,
        }
    }
    fn last_success(&self) -> bool {
        self.success
    }
}

/// Greedy success rate of a Q-network over `n` seeded episodes.
pub fn greedy_success(net: &replan_dqn::QMlp, obs_dim: usize, n: u64) -> f64 {
    let mut ok = 0;
    for seed in 0..n {
        let mut env = ChainEnv::new(obs_dim);
        let mut obs = env.reset(1000 + seed);
        loop {
            let s = env.step(net.act(&obs));
            obs = s.obs.clone();
            if s.done() {
                ok += usize::from(env.last_success());
                break;
            }
        }
    }
    ok as f64 / n as f64
}
