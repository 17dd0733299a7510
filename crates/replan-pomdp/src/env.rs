//! The replanning POMDP (docs/original-behaviour.md §6.5, 9): reset with the feasibility loop,
//! variable-length steps,
//! the lagged observation, reward and episode bookkeeping.

use std::collections::VecDeque;
use std::sync::Arc;

use nav_agents::{Draw, NumpySampler, Scenario, ScenarioSampler, ScenarioSet};
use nav_global::{Dijkstra, DijkstraConfig, GlobalPlanner, build_global, smoothed_length};
use nav_local::{LocalContext, LocalPlanner, build_local};
use nav_world::numpy::{Generator, LEGACY_SEED_LIMIT};
use nav_world::rng::{self, SimRng, stream};
use nav_world::{Costmap, Pose, StaticLayer, Vec2, downsample_scan, scan_points};

use crate::config::{CONTROL_DT_S, EnvConfig, RngSource};
use crate::env_access::EnvAccess;
use crate::env_api::{Action, Env, OBS_DIM, Step};
use crate::error::{EnvError, RejectRule, Rejections};
use crate::observation::{TRAJECTORY_WINDOW, build_observation};
use crate::outcome::EpisodeEnd;
use crate::policy::{CostmapView, PolicyContext};
use crate::reward::reward;
use crate::sim::{SimObservation, Simulator};
use crate::stuck::{StuckConfig, StuckDetector};
use crate::trace::EpisodeTrace;

/// Everything the metrics need about a finished (or running) episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeInfo {
    pub seed: u64,
    /// Set once the episode is done.
    pub end: Option<EpisodeEnd>,
    pub reached_goal: bool,
    pub collision: bool,
    /// Control steps elapsed (the reset step included), the basis of AT.
    pub control_steps: u32,
    /// Actual time AT = control steps x dt, seconds.
    pub at_s: f64,
    /// Optimal time OT = OL / the local planner's max speed, seconds.
    pub ot_s: f64,
    /// Optimal length OL: the smoothed Dijkstra path at reset, metres.
    pub ol_m: f64,
    /// Travelled length AL, metres.
    pub al_m: f64,
    /// Replans requested by the policy (the reset plan is not counted).
    pub replans: u32,
    /// Of those, the plans that failed (the old path was kept).
    pub failed_plans: u32,
    /// Scenario draws rejected by the feasibility loop.
    pub rejected_draws: u32,
    /// POMDP steps taken after reset.
    pub decisions: u32,
    /// Replan steps whose pre-rollout stopped on a collision flag that the extra control step
    /// then cleared, so the episode went on (docs/original-behaviour.md §12.3; original behaviour
    /// only).
    pub lost_collisions: u32,
}

/// Gymnasium-style result of one POMDP step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutcome {
    pub obs: [f32; OBS_DIM],
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

/// A feasibility loop's progress line comes every this many rejected draws.
const PROGRESS_EVERY: u32 = 1000;

/// The stream the feasibility loop draws its candidates from.
#[allow(clippy::large_enum_variant)] // a local of the feasibility loop, one per reset
enum DrawSource {
    ChaCha(SimRng),
    NumPy(Generator),
}

/// The scenario the feasibility loop accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct Accepted {
    /// Start, goal and obstacles in their initial state.
    pub draw: Draw,
    /// The optimal (Dijkstra) path whose smoothed length is OL.
    pub path: Vec<Vec2>,
    /// OL, m.
    pub length: f64,
    /// Candidates rejected before this one.
    pub rejected: u32,
    /// Those rejections by rule.
    pub rejections: Rejections,
    /// With `rng = "numpy"`: legacy words the rejected candidates' ties consumed.
    pub legacy_words_before: Option<u64>,
}

/// The navigation POMDP of the paper.
///
/// `Clone` forks an episode at any POMDP step: the copy owns its simulator, maps, planners and
/// every random stream (planners', obstacles'), so under the same actions its future is
/// identical to the parent's, and stepping either never touches the other.
#[derive(Clone)]
pub struct ReplanEnv {
    cfg: EnvConfig,
    sampler: ScenarioSampler,
    numpy_sampler: NumpySampler,
    required_length_m: f64,
    sim: Simulator,
    global: Box<dyn GlobalPlanner>,
    /// The optimal-length planner when the configured one is not Dijkstra.
    reference: Option<Dijkstra>,
    local: Box<dyn LocalPlanner>,
    local_map: Costmap,
    global_map: Costmap,
    goal: Vec2,
    path: Vec<Vec2>,
    ol_path: Vec<Vec2>,
    o_prev: SimObservation,
    last_goal_reached: bool,
    trajectory: VecDeque<Vec2>,
    stuck: StuckDetector,
    obs: [f32; OBS_DIM],
    info: EpisodeInfo,
    done: bool,
    trace: Option<EpisodeTrace>,
    /// The observations of the control steps of the last POMDP step (the first `scans_len` of
    /// `scans`; the buffers are reused).
    scans: Vec<TimedScan>,
    scans_len: usize,
    /// Wall time spent in the global planner this episode (reporting only, never in results).
    plan_wall: std::time::Duration,
}

/// One control step's scan: the robot's own lidar hits and pose at a time (what a robot's
/// trigger node would receive at 10 Hz, between its decisions).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimedScan {
    pub time_s: f64,
    pub pose: nav_world::Pose,
    pub hits: Vec<nav_world::Cell>,
}

impl ReplanEnv {
    /// Builds an environment on a static map shared by all environments of a run.
    ///
    /// # Errors
    /// When the scenario does not validate or does not fit the map.
    pub fn new(
        cfg: EnvConfig,
        scenario: &Scenario,
        layer: Arc<StaticLayer>,
    ) -> Result<Self, EnvError> {
        let sampler = ScenarioSampler::new(scenario).map_err(EnvError::Scenario)?;
        let numpy_sampler = NumpySampler::new(scenario).map_err(EnvError::Scenario)?;
        let width_m = layer.grid.geom.extent_m().x;
        let opts = cfg.fidelity.global_options();
        let global = build_global(cfg.global, &opts, 0);
        let reference = (global.name() != "dijkstra").then(|| {
            Dijkstra::new(
                DijkstraConfig {
                    sticky_flags: opts.sticky_flags,
                },
                0,
            )
        });
        Ok(Self {
            required_length_m: scenario.required_path_length_m(width_m),
            sampler,
            numpy_sampler,
            sim: Simulator::new(layer.clone(), cfg.robot_radius_m),
            global,
            reference,
            local: build_local(cfg.local, 0),
            local_map: Costmap::new(layer.clone()),
            global_map: Costmap::new(layer),
            goal: Vec2::ZERO,
            path: Vec::new(),
            ol_path: Vec::new(),
            o_prev: SimObservation::default(),
            last_goal_reached: false,
            trajectory: VecDeque::with_capacity(TRAJECTORY_WINDOW + 1),
            stuck: StuckDetector::new(StuckConfig::default()),
            obs: [0.0; OBS_DIM],
            info: empty_info(0),
            done: true,
            trace: None,
            scans: Vec::new(),
            scans_len: 0,
            plan_wall: std::time::Duration::ZERO,
            cfg,
        })
    }

    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }

    /// Records every control step of the following episodes (for figures).
    pub fn enable_trace(&mut self, on: bool) {
        self.trace = on.then(EpisodeTrace::default);
    }

    pub fn trace(&self) -> Option<&EpisodeTrace> {
        self.trace.as_ref()
    }

    /// Starts the episode of `seed`: feasibility loop (docs/original-behaviour.md §2.4), then the
    /// reset plan and its
    /// control step (docs/original-behaviour.md §9.1). With a scenario set, the set's entry of
    /// `seed` replaces the
    /// loop (it must still pass the feasibility tests).
    ///
    /// # Errors
    /// When no feasible scenario is found within `max_reset_attempts` draws
    /// ([`EnvError::Infeasible`]), a NumPy seed is out of range, or a scenario set has no
    /// feasible entry for `seed`.
    pub fn try_reset(&mut self, seed: u64) -> Result<[f32; OBS_DIM], EnvError> {
        let found = match self.cfg.scenario_set.clone() {
            None => self.find_scenario(seed)?,
            Some(set) => self.fixed_scenario(&set, seed)?,
        };
        Ok(self.begin(seed, found))
    }

    /// The feasibility loop of episode `seed` alone: the accepted draw, leaving the simulator
    /// at that draw and every stream where the reset step continues it (`replan scenarios`).
    ///
    /// # Errors
    /// As [`ReplanEnv::try_reset`].
    pub fn find_scenario(&mut self, seed: u64) -> Result<Accepted, EnvError> {
        self.reseed(seed)?;
        let mut source = match self.cfg.rng {
            RngSource::ChaCha => DrawSource::ChaCha(rng::stream_rng(seed, stream::SCENARIO)),
            RngSource::NumPy => DrawSource::NumPy(self.numpy_sampler.episode_stream(seed)),
        };
        let mut counts = Rejections::default();
        loop {
            let rejected = counts.total();
            if rejected >= self.cfg.max_reset_attempts {
                return Err(EnvError::Infeasible {
                    seed,
                    attempts: rejected,
                    rejections: counts,
                    required_m: self.required_length_m,
                });
            }
            // progress of a long search, not a warning: an infeasible scenario ends in one
            // error line (shown with REPLAN_LOG=info)
            if rejected > 0 && rejected % PROGRESS_EVERY == 0 {
                tracing::info!(
                    "seed {seed}: {rejected} scenario draws rejected so far ({counts}); giving up at {}",
                    self.cfg.max_reset_attempts
                );
            }
            let draw = match &mut source {
                DrawSource::ChaCha(r) => self.sampler.sample(r),
                DrawSource::NumPy(g) => self.numpy_sampler.sample(g),
            };
            let words_before = self.tie_words();
            match self.check(&draw) {
                Ok((path, length)) => {
                    return Ok(Accepted {
                        draw,
                        path,
                        length,
                        rejected,
                        rejections: counts,
                        legacy_words_before: words_before,
                    });
                }
                Err(rule) => counts.add(rule),
            }
        }
    }

    /// The scenario set's entry of `seed`, checked like a feasibility candidate.
    fn fixed_scenario(&mut self, set: &ScenarioSet, seed: u64) -> Result<Accepted, EnvError> {
        let entry = set.episode(seed).ok_or(EnvError::NotInSet { seed })?;
        self.reseed(seed)?;
        let words = entry.legacy_words_before.unwrap_or(0);
        match self.reference.as_mut() {
            Some(d) => d.skip_numpy_ties(words),
            None => self.global.skip_numpy_ties(words),
        }
        let draw = entry.draw();
        let words_before = self.tie_words();
        let (path, length) = self
            .check(&draw)
            .map_err(|rule| EnvError::SetInfeasible { seed, rule })?;
        Ok(Accepted {
            draw,
            path,
            length,
            rejected: entry.rejected.unwrap_or(0),
            rejections: Rejections::default(),
            legacy_words_before: words_before,
        })
    }

    /// Restarts the planners' streams for episode `seed`.
    fn reseed(&mut self, seed: u64) -> Result<(), EnvError> {
        match self.cfg.rng {
            RngSource::ChaCha => {
                self.global.reseed(seed);
                if let Some(d) = self.reference.as_mut() {
                    d.reseed(seed);
                }
            }
            RngSource::NumPy => {
                if seed >= LEGACY_SEED_LIMIT {
                    return Err(EnvError::NumpySeed { seed });
                }
                self.global.reseed_numpy(seed);
                if let Some(d) = self.reference.as_mut() {
                    d.reseed_numpy(seed);
                }
            }
        }
        self.local.reseed(seed);
        Ok(())
    }

    /// With `rng = "numpy"`: legacy NumPy words drawn this episode by the Dijkstra of the
    /// feasibility loop (the configured planner, or the reference one for PRM / RRT*).
    pub fn numpy_tie_words(&self) -> Option<u64> {
        self.tie_words()
    }

    fn tie_words(&self) -> Option<u64> {
        match self.reference.as_ref() {
            Some(d) => d.numpy_tie_words(),
            None => self.global.numpy_tie_words(),
        }
    }

    /// The feasibility tests of one candidate, in the original's order: start clearance, goal
    /// clearance, a plan, the optimal (Dijkstra) length. Leaves the simulator at the draw.
    fn check(&mut self, draw: &Draw) -> Result<(Vec<Vec2>, f64), RejectRule> {
        let clearance = self.cfg.robot_radius_m + self.cfg.spawn_margin_m;
        self.sim.reset(draw.start, &draw.obstacles);
        let merged = self.sim.merged();
        if merged.collision(draw.start.pos(), clearance) {
            return Err(RejectRule::StartBlocked);
        }
        if merged.collision(draw.goal, clearance) {
            return Err(RejectRule::GoalBlocked);
        }
        self.global_map.update(&self.sim.observation().hits);
        let plan = self
            .global
            .plan(self.global_map.grid(), draw.start.pos(), draw.goal);
        if !plan.success() {
            return Err(RejectRule::NoPath);
        }
        let reference = match self.reference.as_mut() {
            None => plan.path,
            Some(d) => {
                d.plan(self.global_map.grid(), draw.start.pos(), draw.goal)
                    .path
            }
        };
        let length = if reference.len() >= 2 {
            smoothed_length(&reference)
        } else {
            0.0
        };
        if length < self.required_length_m {
            return Err(RejectRule::TooShort);
        }
        Ok((reference, length))
    }

    /// Starts the episode on an accepted draw (the simulator is already at it).
    fn begin(&mut self, seed: u64, found: Accepted) -> [f32; OBS_DIM] {
        let Accepted {
            draw,
            path,
            length,
            rejected,
            ..
        } = found;
        let (start, goal) = (draw.start, draw.goal);
        self.goal = goal;
        self.ol_path.clone_from(&path);
        self.path = path;
        self.info = empty_info(seed);
        self.plan_wall = std::time::Duration::ZERO;
        self.info.rejected_draws = rejected;
        self.info.ol_m = length;
        self.info.ot_s = length / self.local.max_speed();
        self.o_prev = self.sim.observation().clone();
        self.last_goal_reached = false;
        self.trajectory.clear();
        self.trajectory.push_back(start.pos());
        self.stuck = StuckDetector::new(StuckConfig::default());
        self.done = false;
        if let Some(t) = self.trace.as_mut() {
            t.begin(
                start,
                goal,
                self.sim.obstacles(),
                self.sim.observation(),
                &self.path,
            );
        }
        let out = self.advance(Action::Replan);
        // The reset plan is not a decision of the policy.
        self.info.replans = 0;
        self.info.failed_plans = 0;
        self.info.decisions = 0;
        if let Some(t) = self.trace.as_mut() {
            t.restart_paths(&self.path);
        }
        out.obs
    }

    /// One POMDP step with `action`.
    pub fn step_action(&mut self, action: Action) -> StepOutcome {
        let out = self.advance(action);
        self.info.decisions += 1;
        out
    }

    fn advance(&mut self, action: Action) -> StepOutcome {
        debug_assert!(!self.done, "step after the episode ended");
        self.scans_len = 0;
        let mut lost_guard = false;
        let mut prerollout_collision = false;
        match action {
            Action::Keep => {
                self.rollout(1);
            }
            Action::Replan => {
                let o_k = self.sim.observation().clone();
                if self.info.control_steps > 0 {
                    let (collided, _) = self.rollout(self.cfg.replan_steps.saturating_sub(1));
                    prerollout_collision = collided;
                    lost_guard = collided && !self.cfg.fidelity.replan_collision_lost;
                }
                if !lost_guard {
                    let t0 = std::time::Instant::now();
                    self.global_map.update(&o_k.hits);
                    let plan = self
                        .global
                        .plan(self.global_map.grid(), o_k.pose.pos(), self.goal);
                    self.plan_wall += t0.elapsed();
                    self.info.replans += 1;
                    let ok = plan.success();
                    if ok {
                        self.path = plan.path;
                    } else {
                        self.info.failed_plans += 1;
                    }
                    if let Some(t) = self.trace.as_mut() {
                        t.replan(o_k.pose.pos(), self.info.control_steps, ok, &self.path);
                    }
                    self.rollout(1);
                }
            }
        };
        let out = self.finish_step(lost_guard);
        if prerollout_collision && !self.info.collision {
            self.info.lost_collisions += 1;
        }
        out
    }

    /// Runs up to `n` control steps; stops early on the collision or goal flag of the
    /// pre-step observation. Returns those two flags of the last step.
    fn rollout(&mut self, n: u32) -> (bool, bool) {
        let mut flags = (false, false);
        for _ in 0..n {
            flags = self.control_step();
            if flags.0 || flags.1 {
                break;
            }
        }
        flags
    }

    fn control_step(&mut self) -> (bool, bool) {
        self.info.control_steps += 1;
        self.o_prev.clone_from(self.sim.observation());
        self.local_map.update(&self.o_prev.hits);
        let ctx = LocalContext {
            map: self.local_map.grid(),
            pose: self.o_prev.pose,
            velocity: self.o_prev.velocity,
            goal: self.goal,
            path: &self.path,
        };
        let out = self.local.step(&ctx);
        let p_prev = self.sim.robot().pose.pos();
        self.sim.step(out.command);
        let p_new = self.sim.robot().pose.pos();
        self.info.al_m += nav_world::math::norm(p_new - p_prev);
        if self.trajectory.len() == TRAJECTORY_WINDOW {
            self.trajectory.pop_front();
        }
        self.trajectory.push_back(p_new);
        self.record_scan();
        self.stuck.update(self.o_prev.pose.pos());
        self.last_goal_reached = out.goal_reached;
        if let Some(t) = self.trace.as_mut() {
            t.control_step(
                self.sim.robot().pose,
                self.sim.obstacles(),
                self.sim.observation(),
            );
        }
        (self.o_prev.collision, out.goal_reached)
    }

    fn finish_step(&mut self, collided_in_prerollout: bool) -> StepOutcome {
        let lag = self.cfg.fidelity.observation_lag;
        let (pose, collision, goal_reached) = if lag {
            (
                self.o_prev.pose,
                self.o_prev.collision,
                self.last_goal_reached,
            )
        } else {
            let cur = self.sim.observation();
            let reached =
                nav_world::math::norm(cur.pose.pos() - self.goal) < self.cfg.goal_tolerance_m;
            (cur.pose, cur.collision || collided_in_prerollout, reached)
        };
        let truncated = self.info.control_steps >= self.cfg.max_steps;
        let terminated = goal_reached || collision;
        let done = terminated || truncated;
        let at_s = self.info.control_steps as f64 * CONTROL_DT_S;
        self.info.at_s = at_s;
        let r = reward(done, goal_reached, collision, at_s, self.info.ot_s);
        if done {
            self.done = true;
            self.info.reached_goal = goal_reached;
            self.info.collision = collision;
            self.info.end = Some(EpisodeEnd::from_flags(goal_reached, collision));
        }
        self.obs = self.observe(&pose, lag);
        StepOutcome {
            obs: self.obs,
            reward: r,
            terminated,
            truncated,
        }
    }

    fn observe(&self, pose: &Pose, lag: bool) -> [f32; OBS_DIM] {
        let hits = if lag {
            &self.o_prev.hits
        } else {
            &self.sim.observation().hits
        };
        let mut pts = Vec::with_capacity(hits.len());
        scan_points(
            self.sim.merged().geom(),
            hits,
            *pose,
            self.cfg.fidelity.scan_blind_sector,
            &mut pts,
        );
        let scan = downsample_scan(&pts, pose.yaw);
        let (a, b) = self.trajectory.as_slices();
        let traj: Vec<Vec2> = a.iter().chain(b).copied().collect();
        build_observation(pose, self.goal, &scan, &traj, &self.path)
    }

    /// The context a replanning policy decides on.
    fn record_scan(&mut self) {
        if self.scans_len == self.scans.len() {
            self.scans.push(TimedScan::default());
        }
        let o = self.sim.observation();
        let r = &mut self.scans[self.scans_len];
        r.time_s = f64::from(self.info.control_steps) * CONTROL_DT_S;
        r.pose = o.pose;
        r.hits.clone_from(&o.hits);
        self.scans_len += 1;
    }

    /// The scans of every control step of the last POMDP step, oldest first; the last is the
    /// current observation's. A keep has one, a replan `replan_steps`.
    pub fn scans_since_decision(&self) -> &[TimedScan] {
        &self.scans[..self.scans_len]
    }

    pub fn policy_context(&self) -> PolicyContext<'_> {
        PolicyContext {
            obs: &self.obs,
            step_count: self.info.control_steps,
            stuck_time: self.stuck.stuck_time(),
            travelled: self.info.al_m,
            dist_to_goal: nav_world::math::norm(self.sim.robot().pose.pos() - self.goal),
            time_s: self.info.control_steps as f64 * CONTROL_DT_S,
            pose: self.sim.robot().pose,
            velocity: self.sim.robot().velocity,
            path: &self.path,
            plans: self.info.replans - self.info.failed_plans + 1,
            replans: self.info.replans,
            costmap: CostmapView {
                layer: self.global_map.layer(),
                hits: &self.sim.observation().hits,
                robot_radius_m: self.cfg.robot_radius_m,
            },
            env: Some(EnvAccess::new(self)),
        }
    }

    /// Wall time of this episode's replans (the reset plan included); for timings only.
    pub fn plan_wall_time(&self) -> std::time::Duration {
        self.plan_wall
    }

    pub fn info(&self) -> &EpisodeInfo {
        &self.info
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    pub fn observation(&self) -> &[f32; OBS_DIM] {
        &self.obs
    }

    /// The optimal (Dijkstra) path of the feasibility check, whose smoothed length is OL.
    pub fn reset_path(&self) -> &[Vec2] {
        &self.ol_path
    }

    pub fn path(&self) -> &[Vec2] {
        &self.path
    }

    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The path a replan decided now would follow: the robot's own global planner, with its
    /// random stream as it stands, on the global costmap updated with the current scan, from
    /// the current pose to the goal (what [`Action::Replan`] plans). Changes nothing: the
    /// planner and map are copies, so the real replan, if taken, plans the same path. `None`
    /// when the plan fails.
    pub fn preview_plan(&self) -> Option<Vec<Vec2>> {
        let o = self.sim.observation();
        let mut map = self.global_map.clone();
        map.update(&o.hits);
        let mut planner = self.global.clone();
        let plan = planner.plan(map.grid(), o.pose.pos(), self.goal);
        plan.success().then_some(plan.path)
    }

    /// A fork that records no trace (branches that are only scored need none).
    pub fn fork(&self) -> ReplanEnv {
        let mut e = self.clone();
        e.trace = None;
        e
    }

    /// Puts `obstacles` in the world in place of the current ones; the current observation
    /// (what the robot has already seen) stays. For predicted worlds ([`EnvAccess::believing`]).
    pub(crate) fn replace_obstacles(&mut self, obstacles: &[nav_agents::Obstacle]) {
        self.sim.replace_obstacles(obstacles);
    }

    /// Counts coming within `margin_m` beyond an obstacle's collision reach as a collision
    /// from the next step on (a predicted world's safety margin, [`EnvAccess::believing_with_margin`]).
    pub(crate) fn set_obstacle_margin(&mut self, margin_m: f64) {
        self.sim.set_obstacle_margin(margin_m);
    }

    /// The local planner's maximum speed, m/s (OT = OL / this).
    pub fn max_speed(&self) -> f64 {
        self.local.max_speed()
    }
}

fn empty_info(seed: u64) -> EpisodeInfo {
    EpisodeInfo {
        seed,
        end: None,
        reached_goal: false,
        collision: false,
        control_steps: 0,
        at_s: 0.0,
        ot_s: 0.0,
        ol_m: 0.0,
        al_m: 0.0,
        replans: 0,
        failed_plans: 0,
        rejected_draws: 0,
        decisions: 0,
        lost_collisions: 0,
    }
}

impl Env for ReplanEnv {
    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    fn num_actions(&self) -> usize {
        2
    }

    /// # Panics
    /// When no feasible scenario exists; `ReplanEnv::new` callers probe with `try_reset` first.
    fn reset(&mut self, seed: u64) -> Vec<f32> {
        match self.try_reset(seed) {
            Ok(o) => o.to_vec(),
            Err(e) => panic!("{e}"),
        }
    }

    fn step(&mut self, action: usize) -> Step {
        let o = self.step_action(Action::from_index(action));
        Step {
            obs: o.obs.to_vec(),
            reward: o.reward,
            terminated: o.terminated,
            truncated: o.truncated,
        }
    }

    fn last_success(&self) -> bool {
        self.info.reached_goal
    }
}
