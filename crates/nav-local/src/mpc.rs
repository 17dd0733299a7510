//! Randomised (sampling-based) MPC, as the original's `randomized_mpc_planner.py`
//! (docs/original-behaviour.md §7.2).
//!
//! Not MPPI: 300 random input sequences over a 5 s horizon are predicted, those touching a
//! blocked cell are dropped, and the first inputs of the 5 cheapest survivors are averaged.
//! Each sequence is a weighted sum of cos t, cos 2t, sin t, sin 2t over t = linspace(0, 2 pi, 50)
//! (no constant term), clipped to the limits.
//!
//! Random draws (the stream `nav_world::rng::stream_rng(seed, stream::MPC)`, re-created by
//! `reseed`): at every step that is not a goal/no-path shortcut, 3 x 300 x 4 values of
//! `rng::normal`, in the order input dimension (vx, vy, omega), then sample, then basis
//! function (cos t, cos 2t, sin t, sin 2t): the row-major order of three 300 x 4 matrices.
//! The draws happen even when the robot already stands on a blocked cell.
//!
//! Speed without changing results: predictions stop at the first blocked state; a cost lower
//! bound without the path term (every path term is >= 0 and rounded addition is monotone)
//! skips the nearest-point queries of samples that cannot enter the best 5; nearest-point
//! queries start from the previous state's answer and prune by arc length.

use nav_world::math::{norm, sin_cos};
use nav_world::rng::{self, SimRng};
use nav_world::{Twist, Vec2};

use crate::error::{Check, ConfigError};
use crate::lookup::Lookup;
use crate::path_index::{PathIndex, SubGoalRule};
use crate::planner::{LocalContext, LocalOutput, LocalPlanner};

/// Number of basis functions: cos t, cos 2t, sin t, sin 2t.
const BASIS: usize = 4;

/// MPC parameters. `Default` is the original's configuration (hard-coded in the planner).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcConfig {
    /// Input sequences sampled per step (default 300).
    pub samples: usize,
    /// Predicted states per sequence, the current one included (default 50, i.e. 5 s).
    pub horizon_steps: usize,
    /// Prediction step, s (default 0.1).
    pub dt: f64,
    /// Forward velocity limits [min, max], m/s (default [0, 4]).
    pub vx_limits: [f64; 2],
    /// Lateral velocity limits [min, max], m/s (default [-0.1, 0.1]).
    pub vy_limits: [f64; 2],
    /// Yaw-rate limits [min, max], rad/s (default [-2, 2]).
    pub omega_limits: [f64; 2],
    /// Sub-goal look-ahead `gain * vx_current + offset`; gain in s (default 3.0).
    pub sub_goal_gain_s: f64,
    /// Sub-goal look-ahead offset, m (default 1.0).
    pub sub_goal_offset_m: f64,
    /// Weight of |s_t - sub_goal| per state t = 1 .. H-2, 1/m (default 1.0).
    pub sub_goal_weight: f64,
    /// Weight of |s_t - nearest path point| (only when that point is not the first), 1/m
    /// (default 1.0).
    pub path_weight: f64,
    /// Reward for forward speed: minus this times vx_t^2 per state, s^2/m^2 (default 0.1).
    pub speed_weight: f64,
    /// Weight of |s_{H-1} - sub_goal| at the terminal state, 1/m (default 10.0).
    pub terminal_weight: f64,
    /// How many of the cheapest valid samples are averaged (default 5).
    pub top_k: usize,
    /// Yaw rate commanded when no sample is valid, rad/s (default +2.0: rotate in place).
    pub fallback_omega: f64,
    /// Goal tolerance: reached when |pos - goal| < this, m (default 1.0).
    pub goal_tolerance_m: f64,
}

impl Default for MpcConfig {
    fn default() -> Self {
        Self {
            samples: 300,
            horizon_steps: 50,
            dt: nav_world::CONTROL_DT_S,
            vx_limits: [0.0, 4.0],
            vy_limits: [-0.1, 0.1],
            omega_limits: [-2.0, 2.0],
            sub_goal_gain_s: 3.0,
            sub_goal_offset_m: 1.0,
            sub_goal_weight: 1.0,
            path_weight: 1.0,
            speed_weight: 0.1,
            terminal_weight: 10.0,
            top_k: 5,
            fallback_omega: 2.0,
            goal_tolerance_m: 1.0,
        }
    }
}

impl MpcConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = Check { planner: "mpc" };
        c.at_least("samples", self.samples, 1)?;
        c.at_least("horizon_steps", self.horizon_steps, 2)?;
        c.positive("dt", self.dt)?;
        c.limits("vx_limits", self.vx_limits)?;
        c.limits("vy_limits", self.vy_limits)?;
        c.limits("omega_limits", self.omega_limits)?;
        c.non_negative("sub_goal_gain_s", self.sub_goal_gain_s)?;
        if !self.sub_goal_offset_m.is_finite() {
            return Err(c.err("sub_goal_offset_m", "expected a finite length"));
        }
        // The lower-bound pruning relies on a non-negative path weight.
        c.non_negative("path_weight", self.path_weight)?;
        for (field, v) in [
            ("sub_goal_weight", self.sub_goal_weight),
            ("speed_weight", self.speed_weight),
            ("terminal_weight", self.terminal_weight),
            ("fallback_omega", self.fallback_omega),
        ] {
            if !v.is_finite() {
                return Err(c.err(field, format!("expected a finite value, got {v}")));
            }
        }
        c.at_least("top_k", self.top_k, 1)?;
        c.non_negative("goal_tolerance_m", self.goal_tolerance_m)?;
        Ok(())
    }

    fn limits(&self) -> [[f64; 2]; 3] {
        [self.vx_limits, self.vy_limits, self.omega_limits]
    }
}

/// `a < b`, false when either is NaN (a NaN cost never enters the best list).
#[inline]
fn below(a: f64, b: f64) -> bool {
    a < b
}

/// NumPy's clip: min(max(v, lo), hi).
#[inline]
fn clip(v: f64, lim: [f64; 2]) -> f64 {
    v.max(lim[0]).min(lim[1])
}

/// The sampling-based MPC local planner. Owns a seeded random stream that continues across
/// steps; `reseed` restarts it. Scratch buffers are allocated once, so `step` does not
/// allocate (except to copy a new path).
#[derive(Debug, Clone)]
pub struct Mpc {
    cfg: MpcConfig,
    rng: SimRng,
    path: PathIndex,
    /// `basis[t * 4 + b]`: cos t, cos 2t, sin t, sin 2t at theta_t = linspace(0, 2 pi, H).
    basis: Vec<f64>,
    /// `weights[(dim * samples + s) * 4 + b]`, redrawn each step.
    weights: Vec<f64>,
    /// Inputs of the current sample: `inputs[t]` = (vx, vy, omega), t = 0 .. H-2.
    inputs: Vec<[f64; 3]>,
    /// Predicted positions of the current sample, t = 0 .. H-1.
    states: Vec<Vec2>,
    /// |s_t - sub_goal| of the current sample.
    d_sub: Vec<f64>,
    /// Best samples so far, ascending (cost, sample index), with their first input.
    top: Vec<(f64, usize, [f64; 3])>,
}

impl Mpc {
    /// An MPC planner with `cfg` (checked) and the random stream of `seed`.
    pub fn new(cfg: MpcConfig, seed: u64) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let h = cfg.horizon_steps;
        let mut basis = vec![0.0; h * BASIS];
        // theta = linspace(0, 2 pi, H), NumPy style (last value exactly 2 pi).
        let step = 2.0 * std::f64::consts::PI / (h - 1) as f64;
        for t in 0..h {
            let th = if t == h - 1 {
                2.0 * std::f64::consts::PI
            } else {
                t as f64 * step
            };
            basis[t * BASIS..(t + 1) * BASIS].copy_from_slice(&[
                libm::cos(th),
                libm::cos(2.0 * th),
                libm::sin(th),
                libm::sin(2.0 * th),
            ]);
        }
        Ok(Self {
            rng: rng::stream_rng(seed, rng::stream::MPC),
            path: PathIndex::default(),
            basis,
            weights: vec![0.0; 3 * cfg.samples * BASIS],
            inputs: vec![[0.0; 3]; h - 1],
            states: vec![Vec2::ZERO; h],
            d_sub: vec![0.0; h],
            top: Vec::with_capacity(cfg.top_k + 1),
            cfg,
        })
    }

    pub fn config(&self) -> &MpcConfig {
        &self.cfg
    }

    fn draw_weights(&mut self) {
        let n = self.cfg.samples;
        for (dim, lim) in self.cfg.limits().into_iter().enumerate() {
            let (mean, sd) = ((lim[1] + lim[0]) / 2.0, (lim[1] - lim[0]) / 4.0);
            for w in &mut self.weights[dim * n * BASIS..(dim + 1) * n * BASIS] {
                *w = rng::normal(&mut self.rng, mean, sd);
            }
        }
    }

    /// Input at step t of sample s, per dimension: clip(weights . basis_t).
    #[inline]
    fn input(&self, s: usize, t: usize, lims: &[[f64; 2]; 3]) -> [f64; 3] {
        let n = self.cfg.samples;
        let b = &self.basis[t * BASIS..(t + 1) * BASIS];
        let mut u = [0.0; 3];
        for (dim, ud) in u.iter_mut().enumerate() {
            let w = &self.weights[(dim * n + s) * BASIS..(dim * n + s + 1) * BASIS];
            *ud = clip(
                w[0] * b[0] + w[1] * b[1] + w[2] * b[2] + w[3] * b[3],
                lims[dim],
            );
        }
        u
    }

    /// Predicts sample s from `pose` into `states`; false at the first blocked state.
    fn predict(&mut self, map: &Lookup<'_>, pose: nav_world::Pose, s: usize) -> bool {
        let h = self.cfg.horizon_steps;
        let dt = self.cfg.dt;
        let lims = self.cfg.limits();
        let (mut x, mut y, mut yaw) = (pose.x, pose.y, pose.yaw);
        let (mut sn, mut cs) = sin_cos(yaw);
        self.states[0] = pose.pos();
        for t in 0..h - 1 {
            let u = self.input(s, t, &lims);
            self.inputs[t] = u;
            x += (cs * u[0] - sn * u[1]) * dt;
            y += (sn * u[0] + cs * u[1]) * dt;
            if map.blocked(x, y) {
                return false;
            }
            self.states[t + 1] = Vec2::new(x, y);
            if t + 2 < h {
                // The heading is needed only for a further state.
                let a = yaw + u[2] * dt;
                let (s1, c1) = sin_cos(a);
                yaw = libm::atan2(s1, c1); // wrap_angle(a)
                (sn, cs) = if yaw == a { (s1, c1) } else { sin_cos(yaw) };
            }
        }
        true
    }

    /// Lower bound of `cost` (the path terms left out); fills `d_sub`.
    fn cost_lower_bound(&mut self, sub: Vec2) -> f64 {
        let h = self.cfg.horizon_steps;
        let (ws, wv) = (self.cfg.sub_goal_weight, self.cfg.speed_weight);
        let mut lb = 0.0;
        for t in 1..h {
            self.d_sub[t] = norm(self.states[t] - sub);
        }
        for t in 1..h - 1 {
            let vx = self.inputs[t][0];
            lb += ws * self.d_sub[t] - wv * vx * vx;
        }
        lb + self.cfg.terminal_weight * self.d_sub[h - 1]
    }

    /// The sample's cost: sum over t = 1 .. H-2 of (ws |s_t - g| + path_t) - wv vx_t^2, then
    /// + wT |s_{H-1} - g|, with path_t = wp |s_t - path[n_t]| if the first nearest index n_t > 0.
    fn cost(&self, hint0: usize) -> f64 {
        let h = self.cfg.horizon_steps;
        let (ws, wp, wv) = (
            self.cfg.sub_goal_weight,
            self.cfg.path_weight,
            self.cfg.speed_weight,
        );
        let mut hint = hint0;
        let mut cost = 0.0;
        for t in 1..h - 1 {
            let (near, d) = self.path.nearest(self.states[t], hint);
            hint = near;
            let path_term = if near > 0 { wp * d } else { 0.0 };
            let vx = self.inputs[t][0];
            cost += (ws * self.d_sub[t] + path_term) - wv * vx * vx;
        }
        cost + self.cfg.terminal_weight * self.d_sub[h - 1]
    }

    /// Inserts into the ascending top-k list; ties keep the lower sample index first.
    fn offer(&mut self, cost: f64, s: usize, u0: [f64; 3]) {
        let k = self.cfg.top_k;
        if self.top.len() == k && !below(cost, self.top[k - 1].0) {
            return;
        }
        let at = self.top.partition_point(|e| e.0 <= cost);
        self.top.insert(at, (cost, s, u0));
        self.top.truncate(k);
    }
}

impl LocalPlanner for Mpc {
    fn step(&mut self, ctx: &LocalContext<'_>) -> LocalOutput {
        let pos = ctx.pose.pos();
        if ctx.path.is_empty() || norm(pos - ctx.goal) < self.cfg.goal_tolerance_m {
            return LocalOutput {
                command: Twist::default(),
                goal_reached: true,
                sub_goal_index: 0,
                feasible: true,
            };
        }
        self.draw_weights();
        self.path.update(ctx.path);
        let (n0, _) = self.path.nearest(pos, 0);
        let ahead = ctx.velocity.vx * self.cfg.sub_goal_gain_s + self.cfg.sub_goal_offset_m;
        let sub_idx = self.path.sub_goal(n0, ahead, SubGoalRule::Start);
        let sub = self.path.points()[sub_idx];

        self.top.clear();
        let k = self.cfg.top_k;
        // State 0 is part of every prediction: if it is blocked, no sample is valid.
        let map = Lookup::new(ctx.map);
        if !map.blocked(pos.x, pos.y) {
            for s in 0..self.cfg.samples {
                if !self.predict(&map, ctx.pose, s) {
                    continue;
                }
                let lb = self.cost_lower_bound(sub);
                if self.top.len() == k && !below(lb, self.top[k - 1].0) {
                    continue; // cost >= lb >= the k-th best: cannot enter
                }
                let cost = self.cost(n0);
                let u0 = self.inputs[0];
                self.offer(cost, s, u0);
            }
        }
        if self.top.is_empty() {
            return LocalOutput {
                command: Twist::new(0.0, 0.0, self.cfg.fallback_omega),
                goal_reached: false,
                sub_goal_index: sub_idx,
                feasible: false,
            };
        }
        let mut sum = [0.0; 3];
        for (_, _, u0) in &self.top {
            for d in 0..3 {
                sum[d] += u0[d];
            }
        }
        let n = self.top.len() as f64;
        LocalOutput {
            command: Twist::new(sum[0] / n, sum[1] / n, sum[2] / n),
            goal_reached: false,
            sub_goal_index: sub_idx,
            feasible: true,
        }
    }

    fn reseed(&mut self, seed: u64) {
        self.rng = rng::stream_rng(seed, rng::stream::MPC);
    }

    fn max_speed(&self) -> f64 {
        let (vx, vy) = (self.cfg.vx_limits[1], self.cfg.vy_limits[1]);
        libm::sqrt(vx * vx + vy * vy)
    }

    fn name(&self) -> &'static str {
        "mpc"
    }
}
