//! Scripted checks of the POMDP's timing rules (docs/original-behaviour.md §6.5, 9.2, 12.3, 12.4).

use nav_agents::Scenario;
use replan_pomdp::{Action, EnvConfig, Fidelity, ReplanEnv};

use crate::common::layer;

fn bare(cfg: EnvConfig) -> ReplanEnv {
    let mut sc = Scenario::builtin_for_pillars(16).unwrap();
    sc.obstacles.count = 0;
    ReplanEnv::new(cfg, &sc, layer(16)).unwrap()
}

#[test]
fn reset_costs_one_control_step_and_replans_cost_ten() {
    let mut env = bare(EnvConfig::default());
    env.try_reset(3).unwrap();
    assert_eq!(env.info().control_steps, 1);
    assert_eq!(env.info().replans, 0, "the reset plan is not counted");
    env.step_action(Action::Keep);
    assert_eq!(env.info().control_steps, 2);
    env.step_action(Action::Replan);
    assert_eq!(env.info().control_steps, 12);
    assert_eq!(env.info().replans, 1);
}

/// A replan started one step before the limit runs all its K control steps
/// (docs/original-behaviour.md §12.4): with
/// the original's 500-step limit, a replan at 499 ends at 509. Scaled to a 100-step limit here.
#[test]
fn replan_overruns_the_step_limit() {
    let mut env = bare(EnvConfig {
        max_steps: 100,
        ..EnvConfig::default()
    });
    env.try_reset(3).unwrap();
    while env.info().control_steps < 99 {
        let o = env.step_action(Action::Keep);
        assert!(!o.terminated && !o.truncated);
    }
    let o = env.step_action(Action::Replan);
    assert_eq!(env.info().control_steps, 109);
    assert!(o.truncated && env.is_done());
    assert_eq!(env.info().at_s, 10.9);
}

fn goal_in_robot_frame(pose: nav_world::Pose, goal: nav_world::Vec2) -> [f32; 2] {
    let g = nav_world::math::to_robot_frame(goal - pose.pos(), pose.yaw);
    [g.x as f32, g.y as f32]
}

/// With the lag (original) the observation describes the state one control step old; without
/// it, the current state.
#[test]
fn observation_lag_on_and_off() {
    for (lag, back) in [(true, 1usize), (false, 0)] {
        let fidelity = Fidelity {
            observation_lag: lag,
            ..Fidelity::original()
        };
        let mut env = bare(EnvConfig {
            fidelity,
            ..EnvConfig::default()
        });
        env.enable_trace(true);
        env.try_reset(5).unwrap();
        for _ in 0..20 {
            env.step_action(Action::Keep);
        }
        let tr = env.trace().unwrap();
        let n = tr.robot.len() - 1;
        let obs = env.observation();
        let want = goal_in_robot_frame(tr.robot[n - back], env.goal());
        assert_eq!([obs[0], obs[1]], want, "lag {lag}");
        let other = goal_in_robot_frame(tr.robot[n - (1 - back)], env.goal());
        assert_ne!([obs[0], obs[1]], other, "lag {lag}");
    }
}
