//! The lookahead rungs' information boundaries: rung 3 (`belief=tracked`) decides the same on a
//! world whose hidden obstacle state is scrambled after observation, rung 2 (`belief=visible`)
//! is rung 1 (`belief=truth`) in a world without the unseen obstacles, and the tracker's
//! estimates follow the true obstacles.

use std::sync::Arc;

use nav_agents::{MotionModel, Obstacle, Scenario};
use nav_world::rng::{SimRng, rng_from_u64, uniform};
use nav_world::{StaticLayer, Vec2, pillar_map};
use replan_pomdp::{Action, EnvConfig, PolicyContext, ReplanEnv, ReplanPolicy};
use replan_strategies::StrategySpec;
use replan_strategies::lookahead::{Belief, Lookahead, LookaheadSpec, Tracker, TrackerConfig};

fn env16() -> ReplanEnv {
    let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
    let scenario = Scenario::builtin_for_pillars(16).unwrap();
    ReplanEnv::new(EnvConfig::default(), &scenario, layer).unwrap()
}

fn lookahead(name: &str) -> Lookahead {
    let spec = LookaheadSpec::parse(name).unwrap().unwrap();
    let p = replan_strategies::build_rule(&spec.continuation).unwrap();
    Lookahead::new(spec, p).unwrap()
}

/// Every obstacle moved, turned and re-modelled at random: a world the scan no longer shows.
fn scrambled(obstacles: &[Obstacle], rng: &mut SimRng) -> Vec<Obstacle> {
    obstacles
        .iter()
        .map(|o| Obstacle {
            pos: Vec2::new(uniform(rng, 1.0, 24.0), uniform(rng, 1.0, 24.0)),
            yaw: uniform(rng, -3.0, 3.0),
            target_vel: Vec2::new(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)),
            vel: Vec2::new(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)),
            omega: uniform(rng, -1.0, 1.0),
            radius: o.radius,
            model: MotionModel::ALL[(rng_word(rng) % 3) as usize],
        })
        .collect()
}

fn rng_word(rng: &mut SimRng) -> u64 {
    use rand::RngCore;
    rng.next_u64()
}

/// Plays `seed` for at most `max_decisions` decisions; at each, `decide` gets the real policy
/// context and one of a fork whose obstacles are scrambled (the scan it sees is the true one)
/// and returns the action to take, or `None` to stop. Returns the decisions taken.
fn play_scrambled(
    seed: u64,
    max_decisions: u32,
    mut decide: impl FnMut(&PolicyContext<'_>, &PolicyContext<'_>) -> Option<Action>,
) -> u32 {
    let mut env = env16();
    env.try_reset(seed).unwrap();
    let mut rng = rng_from_u64(seed ^ 0x5C4A_4B1E);
    let mut n = 0;
    while !env.is_done() && n < max_decisions {
        let ctx = env.policy_context();
        let fake = ctx
            .env
            .unwrap()
            .believing(&scrambled(env.simulator().obstacles(), &mut rng));
        let Some(a) = decide(&env.policy_context(), &fake.policy_context()) else {
            break;
        };
        env.step_action(a);
        n += 1;
    }
    n
}

/// Plays `seed` with `name`, and at every decision asks a twin of the strategy on a scrambled
/// fork. Returns the decisions where the twin's action or scores differ (the play stops at the
/// first), and the decisions taken.
fn scrambled_twin(name: &str, seed: u64, max_decisions: u32) -> (u32, u32) {
    let mut real = lookahead(name);
    let mut twin = lookahead(name);
    real.reset(seed);
    twin.reset(seed);
    let mut differ = 0;
    let n = play_scrambled(seed, max_decisions, |ctx, fake| {
        let a = real.act(ctx);
        let b = twin.act(fake);
        let (ra, rb) = (real.last_decision().copied(), twin.last_decision().copied());
        if a != b || ra.map(|d| d.scores) != rb.map(|d| d.scores) {
            differ += 1;
            return None;
        }
        Some(a)
    });
    (differ, n)
}

#[test]
fn the_tracked_rung_never_reads_the_hidden_state() {
    for seed in [3, 11] {
        let (differ, n) = scrambled_twin("lookahead:belief=tracked:horizon=2", seed, 60);
        assert!(n >= 20, "seed {seed}: only {n} decisions");
        assert_eq!(
            differ, 0,
            "seed {seed}: rung 3 changed its mind on a scrambled world"
        );
        let (differ, _) = scrambled_twin(
            "lookahead:belief=tracked:model=ctrv:samples=3:horizon=2",
            seed,
            30,
        );
        assert_eq!(
            differ, 0,
            "seed {seed}: sampled rung 3 read the hidden state"
        );
        // Every control step's scan, the tracker options, a margin: still the robot's own data.
        let (differ, _) = scrambled_twin(
            "lookahead:belief=tracked:scans=all:join=1.5:fuse=2:still=0.05:margin=0.3:edge=0.05:horizon=2",
            seed,
            30,
        );
        assert_eq!(differ, 0, "seed {seed}: scans=all read the hidden state");
        // No obstacle at all: only the paths, which are the robot's own.
        let (differ, n) = scrambled_twin("lookahead:belief=none:horizon=2", seed, 60);
        assert!(n >= 20, "seed {seed}: only {n} decisions");
        assert_eq!(differ, 0, "seed {seed}: belief=none read the hidden state");
    }
}

#[test]
fn the_screened_preview_never_reads_the_hidden_state() {
    // The preview asks the robot's own planner on its own scan, and the screen moves the
    // robot's own tracks: a world scrambled behind the scan changes no decision.
    let build = || {
        "preview:screen=8,base=1"
            .parse::<StrategySpec>()
            .unwrap()
            .build()
            .unwrap()
    };
    let mut refused = 0;
    for seed in [3, 11] {
        let (mut real, mut twin) = (build(), build());
        real.reset(seed);
        twin.reset(seed);
        let n = play_scrambled(seed, 80, |ctx, fake| {
            let a = real.act(ctx);
            assert_eq!(
                a,
                twin.act(fake),
                "seed {seed}: the screened preview read the hidden state"
            );
            refused += u32::from(a == Action::Keep);
            Some(a)
        });
        assert!(n >= 20, "seed {seed}: only {n} decisions");
    }
    // On the time base every keep is the screen refusing a path: the check saw it act.
    assert!(refused > 0, "the screen never refused a path");
}

#[test]
fn the_scramble_is_seen_by_the_rungs_that_may_read_the_truth() {
    // The negative control: the same check fails for the rungs that read the true state, so a
    // pass above is evidence, not an accident of the scramble.
    for name in [
        "lookahead:belief=truth:horizon=2",
        "lookahead:belief=visible:horizon=2",
        // The diagnostics that borrow the truth for the tracks (docs/metrics.md §6.1, given=).
        "lookahead:belief=tracked:given=kind:horizon=2",
        "lookahead:belief=tracked:given=velocity:horizon=2",
        "lookahead:belief=tracked:given=motion:horizon=2",
        "lookahead:belief=tracked:given=state:horizon=2",
        "lookahead:belief=tracked:given=exact:horizon=2",
        "lookahead:belief=tracked:given=real:horizon=2",
    ] {
        let found = [3u64, 11, 19]
            .iter()
            .any(|&seed| scrambled_twin(name, seed, 200).0 > 0);
        assert!(found, "{name} did not notice a scrambled world");
    }
}

#[test]
fn visible_truth_is_truth_without_the_unseen_obstacles() {
    let mut env = env16();
    let seed = 5;
    env.try_reset(seed).unwrap();
    let (mut checked, mut differed) = (0, 0);
    let mut visible = lookahead("lookahead:belief=visible:memory=0:horizon=3");
    visible.reset(seed);
    let mut keep_going = replan_strategies::build_rule("time-based").unwrap();
    keep_going.reset(seed);
    while !env.is_done() && checked < 40 {
        let ctx = env.policy_context();
        let access = ctx.env.unwrap();
        let radius = env.simulator().merged().radius_px();
        let seen = replan_strategies::lookahead::seen_by_scan(
            access.true_obstacles(),
            ctx.costmap.hits,
            &ctx.costmap.layer.grid,
            radius,
        );
        let in_view: Vec<Obstacle> = access
            .true_obstacles()
            .iter()
            .zip(&seen)
            .filter(|(_, s)| **s)
            .map(|(o, _)| *o)
            .collect();
        // Truth on the world of the visible obstacles only = the visible rung on the real one.
        let only_seen = access.believing(&in_view);
        let mut truth = lookahead("lookahead:belief=truth:horizon=3");
        let mut full = lookahead("lookahead:belief=truth:horizon=3");
        let mut v = lookahead("lookahead:belief=visible:memory=0:horizon=3");
        for p in [&mut truth, &mut full, &mut v] {
            p.reset(seed);
        }
        truth.act(&only_seen.policy_context());
        full.act(&ctx);
        v.act(&ctx);
        let s_truth = truth.last_decision().unwrap().scores;
        let s_visible = v.last_decision().unwrap().scores;
        let s_full = full.last_decision().unwrap().scores;
        assert_eq!(s_truth, s_visible, "decision {checked}");
        if in_view.len() < access.true_obstacles().len() && s_full != s_visible {
            differed += 1;
        }
        let a = visible.act(&ctx);
        let _ = keep_going.act(&ctx);
        env.step_action(a);
        checked += 1;
    }
    assert!(checked >= 20);
    assert!(
        differed > 0,
        "no decision where a hidden obstacle changed the truth rung's scores"
    );
}

/// The tracker tests' driver: keep mostly, replan every 15th decision, so scans come 0.1 s and
/// 1 s apart.
fn probe_action(n: u32) -> Action {
    if n % 15 == 14 {
        Action::Replan
    } else {
        Action::Keep
    }
}

#[test]
fn the_tracker_follows_the_true_obstacles() {
    // On the scans of six episodes (keep, with a replan every 15 decisions): the track nearest
    // each obstacle the scan sees, against the true state.
    let mut env = env16();
    let mut pos_err = Vec::new();
    let mut vel_err = Vec::new();
    let mut omega_err = Vec::new();
    let mut well_seen = Vec::new();
    let mut kinds = std::collections::BTreeMap::new();
    for seed in 0..6u64 {
        env.try_reset(seed).unwrap();
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut n = 0;
        while !env.is_done() && n < 150 {
            let ctx = env.policy_context();
            let map = &ctx.costmap.layer.grid;
            tracker.update(ctx.time_s, ctx.pose.pos(), ctx.costmap.hits, map);
            let radius = env.simulator().merged().radius_px();
            let obstacles = env.simulator().obstacles();
            let seen = replan_strategies::lookahead::seen_by_scan(
                obstacles,
                ctx.costmap.hits,
                map,
                radius,
            );
            for (o, s) in obstacles.iter().zip(seen) {
                if !s {
                    continue;
                }
                let best = tracker
                    .tracks()
                    .iter()
                    .filter(|t| t.last_seen == ctx.time_s)
                    .min_by(|a, b| {
                        (a.pos - o.pos)
                            .length()
                            .total_cmp(&(b.pos - o.pos).length())
                    });
                let Some(t) = best else {
                    panic!("seed {seed}: a seen obstacle has no track");
                };
                pos_err.push((t.pos - o.pos).length());
                if let Some(k) = t.kind {
                    *kinds
                        .entry((format!("{:?}", o.model), format!("{k:?}")))
                        .or_insert(0u32) += 1;
                }
                let c = env.simulator().merged().geom().world_to_cell(o.pos);
                let r2 = (radius * radius) as i64;
                let own_hits = ctx
                    .costmap
                    .hits
                    .iter()
                    .filter(|h| {
                        let (di, dj) = (h.i as i64 - c.i as i64, h.j as i64 - c.j as i64);
                        di * di + dj * dj < r2 && map.get(**h) == nav_world::occ::FREE
                    })
                    .count();
                if own_hits >= 4 {
                    well_seen.push((t.pos - o.pos).length());
                }
                if t.detections() >= 5 {
                    let true_vel = true_velocity(o);
                    vel_err.push((t.vel - true_vel).length());
                    // A moving obstacle's turn rate (a frozen reactive-stop one has none).
                    if true_vel.length() > 0.3 {
                        omega_err.push((t.omega - o.omega).abs());
                    }
                }
            }
            env.step_action(probe_action(n));
            n += 1;
        }
    }
    // model=auto's identification: of the sightings of identified tracks, the share whose read
    // model is the obstacle's true one.
    let identified: u32 = kinds.values().sum();
    let right: u32 = kinds
        .iter()
        .filter(|((t, r), _)| t == r)
        .map(|(_, n)| *n)
        .sum();
    eprintln!("identified (true, read): {kinds:?}");
    assert!(
        identified >= 50 && right * 10 >= identified * 9,
        "{kinds:?}"
    );
    pos_err.sort_by(f64::total_cmp);
    vel_err.sort_by(f64::total_cmp);
    omega_err.sort_by(f64::total_cmp);
    well_seen.sort_by(f64::total_cmp);
    assert!(
        pos_err.len() > 100 && vel_err.len() > 50,
        "{} {}",
        pos_err.len(),
        vel_err.len()
    );
    let q = |v: &[f64], f: f64| v[((v.len() as f64 * f) as usize).min(v.len() - 1)];
    eprintln!(
        "tracker: {} position pairs, error p50 {:.3} p90 {:.3} p99 {:.3} m; {} of them with >= 4 hits: p50 {:.3} p90 {:.3} m; {} velocity pairs, error p50 {:.3} p80 {:.3} p90 {:.3} m/s; {} turn-rate pairs, error p50 {:.3} p90 {:.3} rad/s",
        pos_err.len(),
        q(&pos_err, 0.5),
        q(&pos_err, 0.9),
        q(&pos_err, 0.99),
        well_seen.len(),
        q(&well_seen, 0.5),
        q(&well_seen, 0.9),
        vel_err.len(),
        q(&vel_err, 0.5),
        q(&vel_err, 0.8),
        q(&vel_err, 0.9),
        omega_err.len(),
        q(&omega_err, 0.5),
        q(&omega_err, 0.9)
    );
    // Bounds a little above the measured (docs/metrics.md §6.2), so a regression fails.
    assert!(
        q(&pos_err, 0.5) < 0.1,
        "position error p50 {}",
        q(&pos_err, 0.5)
    );
    assert!(
        q(&well_seen, 0.9) < 0.25,
        "well-seen position error p90 {}",
        q(&well_seen, 0.9)
    );
    assert!(
        q(&vel_err, 0.5) < 0.25,
        "velocity error p50 {}",
        q(&vel_err, 0.5)
    );
}

/// The world-frame velocity an obstacle moves with now.
fn true_velocity(o: &Obstacle) -> Vec2 {
    match o.model {
        MotionModel::SocialForce => o.vel,
        _ => nav_world::math::rotate(o.target_vel, o.yaw),
    }
}

#[test]
fn truth_to_the_end_is_the_oracle() {
    // belief=truth with no horizon plays the oracle's branches: every decision's scores are
    // the oracle's branch values, so its episodes are the oracle's (checked in replan-eval's
    // tests against the oracle itself); here: the scores are returns in [0, 1].
    let mut env = env16();
    let mut l = lookahead("lookahead:belief=truth:horizon=end");
    l.reset(2);
    env.try_reset(2).unwrap();
    for _ in 0..5 {
        let a = l.act(&env.policy_context());
        let d = l.last_decision().unwrap();
        assert!(
            d.scores.iter().all(|s| (0.0..=1.0).contains(s)),
            "{:?}",
            d.scores
        );
        env.step_action(a);
    }
}

#[test]
fn ties_take_the_named_action_and_nothing_else_changes() {
    // Exact ties (both branches collide at the same step, or end with the same progress) go
    // to the continuation by default (no-replan: keep); ties=replan replans there and decides
    // every other decision the same. Both see the same scans, so their tracks agree.
    let mut env = env16();
    let (mut ties, mut others) = (0, 0);
    for seed in 0..4 {
        let mut keep = lookahead("lookahead:belief=tracked:horizon=2");
        let mut replan = lookahead("lookahead:belief=tracked:horizon=2:ties=replan");
        keep.reset(seed);
        replan.reset(seed);
        env.try_reset(seed).unwrap();
        for _ in 0..60 {
            if env.is_done() {
                break;
            }
            let a = keep.act(&env.policy_context());
            let b = replan.act(&env.policy_context());
            let (da, db) = (
                *keep.last_decision().unwrap(),
                *replan.last_decision().unwrap(),
            );
            assert_eq!(da.scores, db.scores);
            if da.scores[0] == da.scores[1] {
                ties += 1;
                assert_eq!((a, b), (Action::Keep, Action::Replan));
            } else {
                others += 1;
                assert_eq!(a, b);
            }
            env.step_action(a);
        }
    }
    assert!(ties > 0 && others > 0, "ties {ties}, others {others}");
}

#[test]
fn lookahead_names_build_through_the_strategy_parser() {
    let s: StrategySpec = "lookahead:belief=tracked:model=cv:continue=stuck-based:stuck_time=5.0"
        .parse()
        .unwrap();
    assert_eq!(
        s.to_string(),
        "lookahead:belief=tracked:model=cv:continue=stuck-based:stuck_time=5"
    );
    let p = s.build().unwrap();
    assert_eq!(p.name(), s.to_string());
    assert!(p.box_clone().is_some());
    for bad in [
        "lookahead:belief=tracked:continue=nav2-rate",
        "lookahead:belief=tracked:continue=wat",
        "lookahead:belief=tracked:continue=lookahead",
    ] {
        assert!(bad.parse::<StrategySpec>().is_err(), "{bad}");
    }
    let _ = Belief::ALL;
}

/// What the tracks of six episodes (as above) hold, for one tracker configuration.
#[derive(Debug, Default)]
struct Agreement {
    /// Obstacle-decisions the visible rung remembers (seen within its 2 s memory), and how many
    /// of them a track is taken for.
    remembered: u32,
    held: u32,
    /// Track-decisions, and how many are taken for no obstacle (ghosts).
    tracks: u32,
    ghosts: u32,
    /// Track-decisions of matched standing obstacles, and how many of them move at 0.1 m/s or
    /// more in the track.
    standing: u32,
    standing_moving: u32,
}

fn visible_set_agreement(cfg: TrackerConfig) -> Agreement {
    use replan_strategies::lookahead::{Sightings, match_truth, seen_by_scan};
    let mut env = env16();
    let mut a = Agreement::default();
    for seed in 0..6u64 {
        env.try_reset(seed).unwrap();
        let mut tracker = Tracker::new(cfg);
        let mut sightings = Sightings::default();
        let mut n = 0;
        while !env.is_done() && n < 150 {
            let ctx = env.policy_context();
            let map = &ctx.costmap.layer.grid;
            tracker.update(ctx.time_s, ctx.pose.pos(), ctx.costmap.hits, map);
            let obstacles = env.simulator().obstacles();
            let radius = env.simulator().merged().radius_px();
            sightings.update(
                ctx.time_s,
                &seen_by_scan(obstacles, ctx.costmap.hits, map, radius),
            );
            let of_track = match_truth(tracker.tracks(), ctx.time_s, obstacles, map.geom);
            for o in sightings.remembered(ctx.time_s, 2.0, obstacles) {
                a.remembered += 1;
                let j = obstacles.iter().position(|x| *x == o).unwrap();
                a.held += u32::from(of_track.contains(&Some(j)));
            }
            a.tracks += of_track.len() as u32;
            a.ghosts += of_track.iter().filter(|m| m.is_none()).count() as u32;
            for (tr, m) in tracker.tracks().iter().zip(&of_track) {
                if let Some(j) = m
                    && true_velocity(&obstacles[*j]).length() < 0.1
                {
                    a.standing += 1;
                    a.standing_moving += u32::from(tr.vel.length() >= 0.1);
                }
            }
            env.step_action(probe_action(n));
            n += 1;
        }
    }
    a
}

#[test]
fn the_tracks_hold_most_of_the_visible_rungs_obstacles() {
    // What separates `given=state` from `belief=visible` (docs/findings.md, "Where the tracked
    // rung loses"): remembered obstacles no track is taken for, and ghosts, mostly a second
    // track beside a real obstacle. `merge` drops the stale ones among them, `fuse` folds
    // twins, `join` fits split arcs as one, and `still` holds standing obstacles still
    // (docs/metrics.md §6.1).
    let d = TrackerConfig::default();
    let configs = [
        ("default", d),
        ("merge=2", TrackerConfig { merge_m: 2.0, ..d }),
        ("merge=2.5", TrackerConfig { merge_m: 2.5, ..d }),
        ("merge=3", TrackerConfig { merge_m: 3.0, ..d }),
        ("fuse=2", TrackerConfig { fuse_m: 2.0, ..d }),
        (
            "join=1.5:fuse=2.5",
            TrackerConfig {
                join_m: 1.5,
                fuse_m: 2.5,
                ..d
            },
        ),
        ("still=0.05", TrackerConfig { still_m: 0.05, ..d }),
    ];
    let mut ghost_share = Vec::new();
    let mut moving_share = Vec::new();
    for (name, cfg) in configs {
        let a = visible_set_agreement(cfg);
        let share = f64::from(a.ghosts) / f64::from(a.tracks);
        let moving = f64::from(a.standing_moving) / f64::from(a.standing);
        eprintln!(
            "{name}: {} remembered obstacle-decisions, {} held by a track ({:.1} %); {} track-decisions, {} ghosts ({:.1} %); standing obstacles' tracks moving {} of {} ({:.1} %)",
            a.remembered,
            a.held,
            100.0 * f64::from(a.held) / f64::from(a.remembered),
            a.tracks,
            a.ghosts,
            100.0 * share,
            a.standing_moving,
            a.standing,
            100.0 * moving
        );
        assert!(a.remembered > 500 && a.standing > 100, "{a:?}");
        assert!(a.held * 10 >= a.remembered * 8, "{name}: {a:?}");
        ghost_share.push(share);
        moving_share.push(moving);
    }
    assert!(ghost_share[2] < 0.75 * ghost_share[0], "{ghost_share:?}");
    assert!(ghost_share[4] < 0.5 * ghost_share[0], "{ghost_share:?}");
    assert!(ghost_share[5] < ghost_share[4], "{ghost_share:?}");
    assert!(moving_share[6] < 0.8 * moving_share[0], "{moving_share:?}");
}
