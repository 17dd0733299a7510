use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_pomdp::{EnvConfig, ReplanEnv, ReplanPolicy};

pub fn layer(n: u32) -> Arc<StaticLayer> {
    Arc::new(StaticLayer::new(pillar_map(n).unwrap()))
}

pub fn env(n: u32, cfg: EnvConfig) -> ReplanEnv {
    let sc = Scenario::builtin_for_pillars(n).unwrap();
    ReplanEnv::new(cfg, &sc, layer(n)).unwrap()
}

pub fn run(env: &mut ReplanEnv, policy: &mut dyn ReplanPolicy, seed: u64) {
    policy.reset(seed);
    env.try_reset(seed).unwrap();
    while !env.is_done() {
        let a = policy.act(&env.policy_context());
        env.step_action(a);
    }
}
