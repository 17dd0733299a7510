//! Golden observation: the 62 values after reset and 30 keep steps of seed 5 on 16 pillars
//! (40 scan hits on obstacles).
//! It pins the whole chain (scenario draw, obstacles, lidar, scan filter and down-sampling,
//! trajectory and path blocks, frames). When it changes, the commit must say why.

use replan_pomdp::{Action, EnvConfig};

use crate::common::env;

const SEED: u64 = 5;
const STEPS: usize = 30;

pub fn golden_state() -> [f32; 62] {
    let mut e = env(16, EnvConfig::default());
    e.try_reset(SEED).unwrap();
    for _ in 0..STEPS {
        e.step_action(Action::Keep);
    }
    *e.observation()
}

const GOLDEN: [f32; 62] = [
    28.0003_f32,
    -10.153083_f32,
    -1.6646993_f32,
    -2.0217915_f32,
    -1.1440567_f32,
    -1.7235779_f32,
    -0.8837354_f32,
    -1.5744711_f32,
    -0.6234141_f32,
    -1.4253644_f32,
    -0.27631906_f32,
    -1.2265553_f32,
    -0.015997771_f32,
    -1.0774486_f32,
    0.1701805_f32,
    -1.2012938_f32,
    0.36898953_f32,
    -1.5483888_f32,
    0.8163098_f32,
    -2.3293529_f32,
    2.978768_f32,
    -6.5071244_f32,
    4.1826115_f32,
    -7.200494_f32,
    7.7908587_f32,
    -6.0557003_f32,
    4.6991506_f32,
    -2.8711534_f32,
    4.438009_f32,
    -2.2140348_f32,
    4.549223_f32,
    -1.8046067_f32,
    4.7472115_f32,
    -1.3454763_f32,
    5.3546276_f32,
    -0.99756056_f32,
    3.3816304_f32,
    -0.16853583_f32,
    3.2325237_f32,
    0.09178547_f32,
    3.0337148_f32,
    0.43888053_f32,
    0.2_f32,
    6.938894e-16_f32,
    -0.87553775_f32,
    -0.2938591_f32,
    -1.863045_f32,
    -0.90539336_f32,
    -2.587843_f32,
    -1.417788_f32,
    -2.902211_f32,
    -1.6261705_f32,
    0.0758603_f32,
    0.06996687_f32,
    1.937643_f32,
    -1.1684859_f32,
    3.9477117_f32,
    -1.8610346_f32,
    6.2172813_f32,
    -1.5982512_f32,
    8.264421_f32,
    -2.1543238_f32,
];

#[test]
fn golden_observation_of_a_seeded_state_with_obstacles() {
    let o = golden_state();
    for (k, (a, b)) in o.iter().zip(GOLDEN.iter()).enumerate() {
        assert_eq!(
            a.to_bits(),
            b.to_bits(),
            "observation[{k}] = {a}, golden {b}"
        );
    }
    // the state has obstacle hits in its scan block
    assert!(o[2..42].iter().all(|v| *v != 0.0));
}
