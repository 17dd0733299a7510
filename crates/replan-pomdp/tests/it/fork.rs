//! Forking: a cloned `ReplanEnv` has the same future as its parent under the same actions, and
//! running the fork never changes the parent's future (its random streams are its own).

use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use nav_world::rng::{self, uniform01};
use replan_pomdp::{Action, EnvConfig, ReplanEnv, StepOutcome};

use crate::common::env;

/// Everything a step exposes, as bits: observation, reward, flags, the bookkeeping and the path.
fn fingerprint(e: &ReplanEnv, o: &StepOutcome) -> Vec<u64> {
    let mut v: Vec<u64> = o.obs.iter().map(|x| u64::from(x.to_bits())).collect();
    v.push(o.reward.to_bits());
    v.push(u64::from(o.terminated));
    v.push(u64::from(o.truncated));
    let i = e.info();
    v.extend([
        u64::from(i.control_steps),
        i.al_m.to_bits(),
        i.at_s.to_bits(),
        u64::from(i.replans),
        u64::from(i.failed_plans),
        u64::from(i.decisions),
        u64::from(i.lost_collisions),
        u64::from(i.reached_goal),
        u64::from(i.collision),
    ]);
    v.extend(e.path().iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]));
    let ctx = e.policy_context();
    v.extend([
        ctx.stuck_time.to_bits(),
        ctx.dist_to_goal.to_bits(),
        u64::from(ctx.step_count),
    ]);
    v
}

/// A fixed pseudo-random action sequence (a replan about every `1 / p_replan` steps).
fn actions(seed: u64, n: usize, p_replan: f64) -> Vec<Action> {
    let mut r = rng::stream_rng(seed, 1000);
    (0..n)
        .map(|_| {
            if uniform01(&mut r) < p_replan {
                Action::Replan
            } else {
                Action::Keep
            }
        })
        .collect()
}

/// Runs `acts` from the current state until done; the fingerprints of every step.
fn drive(e: &mut ReplanEnv, acts: &[Action]) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    for &a in acts {
        if e.is_done() {
            break;
        }
        let o = e.step_action(a);
        out.push(fingerprint(e, &o));
    }
    out
}

fn check(cfg: EnvConfig, pillars: u32, seed: u64, fork_at: &[usize], n: usize, p_replan: f64) {
    let acts = actions(seed, n, p_replan);
    // The reference episode, never forked.
    let mut reference = env(pillars, cfg.clone());
    reference.try_reset(seed).unwrap();
    let expected = drive(&mut reference, &acts);
    assert!(expected.len() > *fork_at.iter().max().unwrap());
    for &k in fork_at {
        let mut parent = env(pillars, cfg.clone());
        parent.try_reset(seed).unwrap();
        let before = drive(&mut parent, &acts[..k]);
        assert_eq!(before, expected[..k]);
        let mut child = parent.clone();
        let mut untraced = parent.fork();
        // The fork runs to its end first: the parent must not notice.
        let child_future = drive(&mut child, &acts[k..]);
        let parent_future = drive(&mut parent, &acts[k..]);
        let fork_future = drive(&mut untraced, &acts[k..]);
        assert_eq!(parent_future, expected[k..], "parent after a fork at {k}");
        assert_eq!(child_future, expected[k..], "clone forked at {k}");
        assert_eq!(fork_future, expected[k..], "fork() at {k}");
        assert_eq!(child.info(), reference.info());
        assert_eq!(child.is_done(), reference.is_done());
    }
}

#[test]
fn fork_dijkstra_dwa_has_the_parents_future() {
    check(EnvConfig::default(), 16, 3, &[0, 1, 17, 60], 500, 0.2);
}

#[test]
fn fork_keeps_the_mpc_and_rrt_star_streams() {
    let cfg = EnvConfig {
        global: GlobalPlannerKind::RrtStar,
        local: LocalPlannerKind::Mpc,
        ..EnvConfig::default()
    };
    check(cfg, 9, 11, &[0, 9], 40, 0.3);
}

#[test]
fn fork_keeps_the_prm_stream() {
    let cfg = EnvConfig {
        global: GlobalPlannerKind::Prm,
        local: LocalPlannerKind::Mpc,
        ..EnvConfig::default()
    };
    check(cfg, 9, 2, &[4], 24, 0.5);
}

/// A fork of a fork, and forks stepped with different actions, stay independent.
#[test]
fn forks_with_different_actions_do_not_interfere() {
    let mut base = env(16, EnvConfig::default());
    base.try_reset(8).unwrap();
    let warm = actions(8, 12, 0.3);
    drive(&mut base, &warm);
    let keep = vec![Action::Keep; 40];
    let replan = vec![Action::Replan; 40];
    let mut a = base.clone();
    let mut b = base.clone();
    let mut c = b.clone();
    let fa = drive(&mut a, &keep);
    let fb = drive(&mut b, &replan);
    let fc = drive(&mut c, &replan);
    assert_ne!(fa, fb);
    assert_eq!(fb, fc);
    assert_eq!(drive(&mut base, &keep), fa);
}

/// A predicted world with a collision margin ends in a collision no later than the same world
/// without one, and sooner where the robot passes an obstacle closer than the margin; a zero
/// margin is the plain predicted world.
#[test]
fn a_collision_margin_ends_near_misses() {
    let mut earlier = 0;
    for seed in 0..6 {
        let mut base = env(16, EnvConfig::default());
        base.try_reset(seed).unwrap();
        let keep = vec![Action::Keep; 120];
        let ctx = base.policy_context();
        let access = ctx.env.expect("a live episode gives access");
        let obstacles = access.true_obstacles().to_vec();
        let plain = drive(&mut access.believing(&obstacles), &keep);
        let zero = drive(&mut access.believing_with_margin(&obstacles, 0.0), &keep);
        assert_eq!(plain, zero, "seed {seed}");
        let mut wide = access.believing_with_margin(&obstacles, 1.0);
        let margin = drive(&mut wide, &keep);
        assert!(margin.len() <= plain.len(), "seed {seed}");
        if margin.len() < plain.len() {
            assert!(
                wide.info().collision,
                "seed {seed}: ended early without a collision"
            );
            earlier += 1;
        }
    }
    assert!(
        earlier > 0,
        "no episode came within 1 m of an obstacle's reach"
    );
}

/// The scans between decisions: one per control step of the last POMDP step, consecutive in
/// time, the last the current observation's.
#[test]
fn the_scans_since_a_decision_are_every_control_step_of_it() {
    let mut e = env(16, EnvConfig::default());
    e.try_reset(4).unwrap();
    for a in [Action::Keep, Action::Replan, Action::Keep, Action::Replan] {
        let before = e.policy_context().time_s;
        e.step_action(a);
        let ctx = e.policy_context();
        let scans = ctx.env.unwrap().scans_since_decision();
        let want = match a {
            Action::Keep => 1,
            Action::Replan => e.config().replan_steps as usize,
        };
        assert_eq!(scans.len(), want, "{a:?}");
        for (k, s) in scans.iter().enumerate() {
            let t = before + (k + 1) as f64 * replan_pomdp::CONTROL_DT_S;
            assert!(
                (s.time_s - t).abs() < 1e-9,
                "{a:?} scan {k}: {} vs {t}",
                s.time_s
            );
        }
        let last = scans.last().unwrap();
        assert_eq!(last.time_s, ctx.time_s);
        assert_eq!(last.pose, ctx.pose);
        assert_eq!(last.hits, ctx.costmap.hits);
        // The scans of a replan are the robot's own views along its way: they change.
        if a == Action::Replan {
            assert_ne!(scans[0].pose, last.pose);
        }
    }
}

#[test]
fn a_previewed_plan_is_the_path_the_replan_takes() {
    // The preview copies the planner and its stream, so it changes nothing and a replan at the
    // same decision plans the very path shown, with each global planner (PRM and RRT* draw).
    for global in [
        GlobalPlannerKind::Dijkstra,
        GlobalPlannerKind::Prm,
        GlobalPlannerKind::RrtStar,
    ] {
        let cfg = EnvConfig {
            global,
            ..EnvConfig::default()
        };
        let mut e = env(16, cfg);
        e.try_reset(7).unwrap();
        let mut previews = 0;
        for (k, a) in actions(7, 60, 0.3).into_iter().enumerate() {
            if e.is_done() {
                break;
            }
            let mut twin = e.fork();
            let shown = e.preview_plan();
            assert_eq!(
                e.preview_plan(),
                shown,
                "{global:?}: a preview changed the planner"
            );
            if a == Action::Replan {
                let plans_before = e.info().failed_plans;
                e.step_action(Action::Replan);
                if let Some(p) = &shown {
                    assert_eq!(e.path(), p.as_slice(), "{global:?} step {k}");
                    previews += 1;
                } else {
                    assert_eq!(
                        e.info().failed_plans,
                        plans_before + 1,
                        "{global:?} step {k}"
                    );
                }
            } else {
                e.step_action(a);
            }
            // And the twin that never previewed lives the same episode.
            twin.step_action(a);
            assert_eq!(twin.path(), e.path(), "{global:?} step {k}");
        }
        assert!(
            previews >= 5,
            "{global:?}: only {previews} replans previewed"
        );
    }
}
