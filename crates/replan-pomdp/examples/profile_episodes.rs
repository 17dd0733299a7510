//! The episode bench's workload without the harness, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/profile_episodes time-based 20`.
//! Prints the control steps; with a third argument `digest`, also a digest of every decision's
//! observation, pose and path, so an optimisation can be checked to leave the episodes
//! bit-identical (hashing costs instructions: leave it off when counting).

use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_pomdp::{EnvConfig, ReplanEnv};
use replan_strategies::build_rule;

fn main() {
    let mut args = std::env::args().skip(1);
    let strategy = args.next().unwrap_or_else(|| "time-based".into());
    let n: u64 = args
        .next()
        .map_or(20, |s| s.parse().expect("episode count"));
    let with_digest = args.next().as_deref() == Some("digest");
    let layer = Arc::new(StaticLayer::new(pillar_map(16).expect("16-pillar map")));
    let mut env = ReplanEnv::new(
        EnvConfig::default(),
        &Scenario::builtin_for_pillars(16).expect("16-pillar scenario"),
        layer,
    )
    .expect("env");
    let mut policy = build_rule(&strategy).expect("strategy");
    let mut steps = 0u64;
    // FNV-1a over the bits of everything a decision sees
    let mut digest = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |bits: u64| {
        for b in bits.to_le_bytes() {
            digest = (digest ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for seed in 0..n {
        policy.reset(seed);
        env.try_reset(seed).expect("reset");
        while !env.is_done() {
            let ctx = env.policy_context();
            if !with_digest {
                let a = policy.act(&ctx);
                env.step_action(a);
                continue;
            }
            ctx.obs.iter().for_each(|v| eat(v.to_bits() as u64));
            for v in [ctx.pose.x, ctx.pose.y, ctx.pose.yaw] {
                eat(v.to_bits());
            }
            ctx.path.iter().for_each(|p| {
                eat(p.x.to_bits());
                eat(p.y.to_bits());
            });
            let a = policy.act(&ctx);
            env.step_action(a);
        }
        steps += env.info().control_steps as u64;
    }
    println!("{strategy}: {steps} control steps in {n} episodes, digest {digest:016x}");
}
