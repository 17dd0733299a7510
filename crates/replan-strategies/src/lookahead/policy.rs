//! The lookahead strategy (docs/metrics.md §6): at a decision it builds the predicted world of
//! its belief, plays keep and replan in it (each followed by the continuation P) and takes the
//! action whose branch scores better; ties, and decisions between two lookaheads (`every`), go
//! to P. P runs beside the episode as the oracle's does, so its state in a branch is the state
//! it would have had if asked all along.
//!
//! A branch's score: to the episode's end (`horizon=end`) it is the POMDP's return, as the
//! oracle's; with a horizon, a collision scores -10 (plus the share of the horizon survived), a
//! success 10 + its SGT, and anything else the speed towards the goal over the branch as a share
//! of the robot's top speed, in [-1, 1], so branches of different lengths compare fairly.

use nav_agents::Obstacle;
use nav_world::rng::{SimRng, mix, rng_from_u64};
use nav_world::{CONTROL_DT_S, Vec2};
use replan_pomdp::{
    Action, BranchEnd, BranchValue, EnvAccess, PolicyContext, ReplanEnv, ReplanPolicy, play_branch,
    play_branch_until,
};

use super::belief::{Sightings, lend_truth, restated, sampled_world, seen_by_scan, tracked_world};
use super::spec::{Belief, DEFAULT_MODEL, LookaheadSpec, Risk, TrackModel};
use super::tracker::{Tracker, TrackerConfig};

/// The random stream of the sampled futures (`nav_world::rng::stream` numbers are taken up to
/// 11; this one is the lookahead's own).
pub const LOOKAHEAD_STREAM: u64 = 12;

/// One lookahead decision: both actions' scores and the choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookaheadDecision {
    pub action: Action,
    /// The continuation's own choice (taken on ties).
    pub continuation_action: Action,
    /// Scores indexed by `Action::index` (keep, replan).
    pub scores: [f64; 2],
}

/// The lookahead strategy.
pub struct Lookahead {
    spec: LookaheadSpec,
    name: String,
    shadow: Box<dyn ReplanPolicy>,
    tracker: Tracker,
    sightings: Sightings,
    seed: u64,
    last_look: Option<u32>,
    last: Option<LookaheadDecision>,
}

impl Lookahead {
    /// A lookahead continuing with `continuation`, which must be copyable.
    pub fn new(spec: LookaheadSpec, continuation: Box<dyn ReplanPolicy>) -> Option<Lookahead> {
        drop(continuation.box_clone()?);
        let tracker = Tracker::new(TrackerConfig {
            memory_s: spec.memory_s,
            merge_m: spec.merge_m,
            join_m: spec.join_m,
            fuse_m: spec.fuse_m,
            still_m: spec.still_m,
            turn_rate: spec.turn_rate,
            ..TrackerConfig::default()
        });
        Some(Lookahead {
            name: spec.name(),
            spec,
            shadow: continuation,
            tracker,
            sightings: Sightings::default(),
            seed: 0,
            last_look: None,
            last: None,
        })
    }

    /// The last lookahead decision (`None` before the first, or when P decided).
    pub fn last_decision(&self) -> Option<&LookaheadDecision> {
        self.last.as_ref()
    }

    /// The tracker (rung 3's estimates).
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// Takes in the decision's scan: the tracker's (rung 3) or the sightings of the true
    /// obstacles (rung 2).
    fn observe(&mut self, ctx: &PolicyContext<'_>, access: &EnvAccess<'_>) {
        let map = &ctx.costmap.layer.grid;
        match self.spec.belief {
            Belief::Truth | Belief::None => {}
            Belief::Visible => {
                let radius_px = map.geom.metres_to_pixels(nav_world::OBSTACLE_RADIUS_M);
                let seen = seen_by_scan(access.true_obstacles(), ctx.costmap.hits, map, radius_px);
                self.sightings.update(ctx.time_s, &seen);
            }
            Belief::Tracked => {
                if self.spec.every_scan {
                    // The lidar runs every control step; a replan's steps pass without a
                    // decision, and the tracker should not be blind for them.
                    for s in access.scans_since_decision() {
                        self.tracker.update(s.time_s, s.pose.pos(), &s.hits, map);
                    }
                }
                self.tracker
                    .update(ctx.time_s, ctx.pose.pos(), ctx.costmap.hits, map)
            }
        }
    }

    /// The predicted worlds of this decision: `None` is the true world. A `given=` diagnostic
    /// lends each tracked world's obstacles what it names of their true obstacles.
    fn worlds(
        &self,
        ctx: &PolicyContext<'_>,
        access: &EnvAccess<'_>,
    ) -> Vec<Option<Vec<Obstacle>>> {
        let mut worlds = self.own_worlds(ctx, access);
        if let (Belief::Tracked, Some(given)) = (self.spec.belief, self.spec.given) {
            let geom = ctx.costmap.layer.grid.geom;
            for w in worlds.iter_mut().flatten() {
                lend_truth(
                    w,
                    self.tracker.tracks(),
                    ctx.time_s,
                    access.true_obstacles(),
                    geom,
                    given,
                    self.tracker.config().static_speed,
                );
            }
        }
        worlds
    }

    /// The predicted worlds of the belief itself.
    fn own_worlds(
        &self,
        ctx: &PolicyContext<'_>,
        access: &EnvAccess<'_>,
    ) -> Vec<Option<Vec<Obstacle>>> {
        let t = ctx.time_s;
        let cfg = self.tracker.config();
        match self.spec.belief {
            Belief::Truth => vec![None],
            Belief::None => vec![Some(Vec::new())],
            Belief::Visible => {
                let seen =
                    self.sightings
                        .remembered(t, self.spec.memory_s, access.true_obstacles());
                vec![Some(match self.spec.model {
                    None => seen,
                    Some(m) => seen
                        .iter()
                        .map(|o| restated(o, m, cfg.static_speed))
                        .collect(),
                })]
            }
            Belief::Tracked
                if self.spec.samples == 1 && self.spec.model != Some(TrackModel::Mixed) =>
            {
                vec![Some(tracked_world(
                    self.tracker.tracks(),
                    t,
                    self.spec.model.unwrap_or(DEFAULT_MODEL),
                    cfg.radius_m,
                    cfg.static_speed,
                ))]
            }
            Belief::Tracked => {
                let mut rng: SimRng = rng_from_u64(mix(
                    self.seed,
                    &[LOOKAHEAD_STREAM, u64::from(ctx.step_count)],
                ));
                (0..self.spec.samples)
                    .map(|_| {
                        Some(sampled_world(
                            self.tracker.tracks(),
                            t,
                            self.spec.model.unwrap_or(DEFAULT_MODEL),
                            cfg.radius_m,
                            cfg.static_speed,
                            self.spec.samples > 1,
                            &mut rng,
                        ))
                    })
                    .collect()
            }
        }
    }

    /// The score of `first` then P in `world`.
    fn branch(&self, ctx: &PolicyContext<'_>, world: &mut ReplanEnv, first: Action) -> f64 {
        let mut p = self
            .shadow
            .box_clone()
            .expect("checked copyable at construction");
        match self.spec.horizon_s {
            None => play_branch(world, first, p.as_mut(), None).value,
            Some(h) => {
                let steps = (h / CONTROL_DT_S).round().max(1.0) as u32;
                let until = ctx.step_count.saturating_add(steps);
                let v = play_branch_until(world, first, p.as_mut(), until);
                horizon_score(&v, ctx, h, world.goal(), world.max_speed())
            }
        }
    }
}

/// A horizon branch's score (see the module docs).
fn horizon_score(v: &BranchValue, ctx: &PolicyContext<'_>, h: f64, goal: Vec2, vmax: f64) -> f64 {
    let elapsed = f64::from(v.end_control_step.saturating_sub(ctx.step_count)) * CONTROL_DT_S;
    match v.end {
        BranchEnd::Collision => -10.0 + (elapsed / h).min(1.0),
        BranchEnd::Success => 10.0 + v.value,
        BranchEnd::Timeout | BranchEnd::Horizon => {
            let d0 = (ctx.pose.pos() - goal).length();
            if elapsed <= 0.0 || vmax <= 0.0 {
                return 0.0;
            }
            ((d0 - v.togo_m) / elapsed / vmax).clamp(-1.0, 1.0)
        }
    }
}

fn aggregate(scores: &[f64], risk: Risk) -> f64 {
    match risk {
        Risk::Mean => scores.iter().sum::<f64>() / scores.len() as f64,
        Risk::Worst => scores.iter().copied().fold(f64::INFINITY, f64::min),
    }
}

impl ReplanPolicy for Lookahead {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn reset(&mut self, seed: u64) {
        self.shadow.reset(seed);
        self.tracker.reset();
        self.sightings.reset();
        self.seed = seed;
        self.last_look = None;
        self.last = None;
    }

    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let p = self.shadow.act(ctx);
        self.last = None;
        let Some(access) = ctx.env else {
            return p;
        };
        self.observe(ctx, &access);
        let due = self
            .last_look
            .is_none_or(|s| ctx.step_count >= s.saturating_add(self.spec.every));
        if !due {
            return p;
        }
        self.last_look = Some(ctx.step_count);
        let worlds = self.worlds(ctx, &access);
        let mut scores = [Vec::new(), Vec::new()];
        for world in &worlds {
            for a in [Action::Keep, Action::Replan] {
                let mut env = match world {
                    None => access.truth(),
                    Some(obstacles) => access.believing_with_margin(obstacles, self.spec.margin_m),
                };
                scores[a.index()].push(self.branch(ctx, &mut env, a));
            }
        }
        let s = [
            aggregate(&scores[0], self.spec.risk),
            aggregate(&scores[1], self.spec.risk),
        ];
        let other = match p {
            Action::Keep => Action::Replan,
            Action::Replan => Action::Keep,
        };
        let action = match self.spec.ties {
            // An exact tie (both branches collide at the same step, or end with the same
            // progress): the named action, not the continuation's.
            Some(t) if s[0] == s[1] => t.action(),
            _ if s[other.index()] > s[p.index()] + self.spec.edge => other,
            _ => p,
        };
        self.last = Some(LookaheadDecision {
            action,
            continuation_action: p,
            scores: s,
        });
        action
    }

    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(Lookahead {
            spec: self.spec.clone(),
            name: self.name.clone(),
            shadow: self.shadow.box_clone()?,
            tracker: self.tracker.clone(),
            sightings: self.sightings.clone(),
            seed: self.seed,
            last_look: self.last_look,
            last: self.last,
        }))
    }

    fn branch_values(&self) -> Option<[f64; 2]> {
        self.last.map(|d| d.scores)
    }
}
