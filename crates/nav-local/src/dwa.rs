//! Dynamic Window Approach, as the original's `dwa_planner.py` runs it (docs/original-behaviour.md
//! §7.1).
//!
//! Per control step: a dynamic window around the current velocity, 5 x 3 x 8 velocity targets
//! sampled by linspace, a 1 s constant-velocity roll-out per target, and the cost
//! `|sub_goal - p_T| + 1e-4 |heading error to the sub-goal| + |p_T - nearest path point|`
//! at the terminal pose (infinite when any roll-out pose is on a blocked cell). The first
//! minimum wins; when every target is infeasible, index 0 (the window's minimum corner) is
//! commanded anyway (the original's QUIRK).
//!
//! Speed without changing results: the heading sequence of a roll-out depends only on the
//! yaw-rate target, so its sin/cos are computed once per yaw-rate sample (8 instead of 120);
//! roll-outs stop at the first blocked pose; a candidate's cost is finished only while a lower
//! bound of it can still beat the best so far (rounded addition is monotone, and every term
//! is >= 0); nearest-point queries prune by arc length (`path_index.rs`).

use nav_world::math::{norm, sin_cos, wrap_angle};
use nav_world::{Pose, Twist, Vec2};

use crate::error::{Check, ConfigError};
use crate::lookup::Lookup;
use crate::path_index::{PathIndex, SubGoalRule};
use crate::planner::{LocalContext, LocalOutput, LocalPlanner};

/// DWA parameters. `Default` is the original's configuration (`dwa_config` and the numba
/// roll-out's constants).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DwaConfig {
    /// Forward velocity limits [min, max], m/s (default [0, 2]).
    pub vx_limits: [f64; 2],
    /// Lateral velocity limits [min, max], m/s (default [-0.1, 0.1]).
    pub vy_limits: [f64; 2],
    /// Yaw-rate limits [min, max], rad/s (default [-2, 2]).
    pub omega_limits: [f64; 2],
    /// Accelerations (vx, vy in m/s^2, omega in rad/s^2) of the dynamic window and the roll-out
    /// ramp (default [2.5, 2.5, 4.0]).
    pub accel: [f64; 3],
    /// Window interval and roll-out step, s (default 0.1).
    pub dt: f64,
    /// Samples per axis (vx, vy, omega), linspace over each window (default [5, 3, 8]).
    pub samples: [usize; 3],
    /// Roll-out steps of `dt` (default 10, a 1 s horizon).
    pub horizon_steps: usize,
    /// Sub-goal look-ahead: the path length ahead is `gain * vx_current + offset`; gain in s
    /// (default 3.0).
    pub sub_goal_gain_s: f64,
    /// Sub-goal look-ahead offset, m (default 2.0).
    pub sub_goal_offset_m: f64,
    /// Weight of the terminal distance to the sub-goal, 1/m (default 1.0).
    pub sub_goal_distance_bias: f64,
    /// Weight of |heading error to the sub-goal| at the terminal pose, 1/rad (default 0.0001).
    pub sub_goal_angle_bias: f64,
    /// Weight of the terminal distance to the nearest path point, 1/m (default 1.0). The
    /// original's path-angle term has weight 0.0 and is not implemented.
    pub path_distance_bias: f64,
    /// Goal tolerance: reached when |pos - goal| < this, m (default 1.0).
    pub goal_tolerance_m: f64,
}

impl Default for DwaConfig {
    fn default() -> Self {
        Self {
            vx_limits: [0.0, 2.0],
            vy_limits: [-0.1, 0.1],
            omega_limits: [-2.0, 2.0],
            accel: [2.5, 2.5, 4.0],
            dt: nav_world::CONTROL_DT_S,
            samples: [5, 3, 8],
            horizon_steps: 10,
            sub_goal_gain_s: 3.0,
            sub_goal_offset_m: 2.0,
            sub_goal_distance_bias: 1.0,
            sub_goal_angle_bias: 0.0001,
            path_distance_bias: 1.0,
            goal_tolerance_m: 1.0,
        }
    }
}

impl DwaConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = Check { planner: "dwa" };
        c.limits("vx_limits", self.vx_limits)?;
        c.limits("vy_limits", self.vy_limits)?;
        c.limits("omega_limits", self.omega_limits)?;
        for a in self.accel {
            c.non_negative("accel", a)?;
        }
        c.positive("dt", self.dt)?;
        for n in self.samples {
            c.at_least("samples", n, 1)?;
        }
        c.at_least("horizon_steps", self.horizon_steps, 1)?;
        c.non_negative("sub_goal_gain_s", self.sub_goal_gain_s)?;
        if !self.sub_goal_offset_m.is_finite() {
            return Err(c.err("sub_goal_offset_m", "expected a finite length"));
        }
        // The pruning of the argmin relies on non-negative weights.
        c.non_negative("sub_goal_distance_bias", self.sub_goal_distance_bias)?;
        c.non_negative("sub_goal_angle_bias", self.sub_goal_angle_bias)?;
        c.non_negative("path_distance_bias", self.path_distance_bias)?;
        c.non_negative("goal_tolerance_m", self.goal_tolerance_m)?;
        Ok(())
    }
}

/// The dynamic window of one control step: [min, max] per axis (vx, vy, omega).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicWindow {
    pub vx: [f64; 2],
    pub vy: [f64; 2],
    pub omega: [f64; 2],
}

impl DynamicWindow {
    /// Per axis: [max(limit_min, v - a dt), min(limit_max, v + a dt)].
    pub fn new(cfg: &DwaConfig, v: Twist) -> Self {
        let axis = |lim: [f64; 2], cur: f64, a: f64| {
            let d = a * cfg.dt;
            [lim[0].max(cur - d), lim[1].min(cur + d)]
        };
        Self {
            vx: axis(cfg.vx_limits, v.vx, cfg.accel[0]),
            vy: axis(cfg.vy_limits, v.vy, cfg.accel[1]),
            omega: axis(cfg.omega_limits, v.omega, cfg.accel[2]),
        }
    }
}

/// NumPy's `linspace(lo, hi, n)`: `lo + i * step`, with the last value set to `hi` exactly.
fn linspace_into(out: &mut [f64], lo: f64, hi: f64) {
    let n = out.len();
    if n == 1 {
        out[0] = lo;
        return;
    }
    let step = (hi - lo) / (n - 1) as f64;
    for (i, v) in out.iter_mut().enumerate() {
        *v = i as f64 * step + lo;
    }
    out[n - 1] = hi;
}

/// One step of the roll-out's velocity ramp: toward `target` by at most `max_change`.
fn ramp(v: f64, target: f64, max_change: f64) -> f64 {
    if target > v {
        (v + max_change).min(target)
    } else {
        (v - max_change).max(target)
    }
}

/// The DWA local planner. Deterministic; owns its scratch buffers, so `step` does not allocate
/// (except the first time it meets a new path, to copy it).
#[derive(Debug, Clone)]
pub struct Dwa {
    cfg: DwaConfig,
    path: PathIndex,
    /// Sampled targets per axis of the current window.
    vx_s: Vec<f64>,
    vy_s: Vec<f64>,
    om_s: Vec<f64>,
    /// Ramped velocities per target and roll-out step: `[i * H + k]` is the velocity of step k+1.
    vx_ramp: Vec<f64>,
    vy_ramp: Vec<f64>,
    /// Per yaw-rate target: sin/cos of the heading *before* step k+1 at `[i * H + k]`.
    heading_sc: Vec<(f64, f64)>,
    /// Per yaw-rate target: the heading after the last step.
    yaw_end: Vec<f64>,
    last_best: Option<usize>,
}

impl Dwa {
    /// A DWA planner with `cfg` (checked).
    pub fn new(cfg: DwaConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let [nvx, nvy, nom] = cfg.samples;
        let h = cfg.horizon_steps;
        Ok(Self {
            path: PathIndex::default(),
            vx_s: vec![0.0; nvx],
            vy_s: vec![0.0; nvy],
            om_s: vec![0.0; nom],
            vx_ramp: vec![0.0; nvx * h],
            vy_ramp: vec![0.0; nvy * h],
            heading_sc: vec![(0.0, 1.0); nom * h],
            yaw_end: vec![0.0; nom],
            last_best: None,
            cfg,
        })
    }

    pub fn config(&self) -> &DwaConfig {
        &self.cfg
    }

    /// Number of velocity targets per step (120 by default).
    pub fn candidate_count(&self) -> usize {
        self.cfg.samples.iter().product()
    }

    /// The dynamic window around the current velocity `v`.
    pub fn window(&self, v: Twist) -> DynamicWindow {
        DynamicWindow::new(&self.cfg, v)
    }

    /// Sample indices (i_vx, i_vy, i_omega) of candidate `index`:
    /// `index = i_omega * (n_vx * n_vy) + i_vx * n_vy + i_vy` (omega slowest, vy fastest).
    pub fn decode(&self, index: usize) -> (usize, usize, usize) {
        let [nvx, nvy, _] = self.cfg.samples;
        (index / nvy % nvx, index % nvy, index / (nvx * nvy))
    }

    /// The velocity targets for current velocity `v`, in candidate-index order. A helper for
    /// inspection and tests; `step` enumerates the same order without allocating.
    pub fn candidates(&mut self, v: Twist) -> Vec<Twist> {
        self.sample_targets(v);
        let mut out = Vec::with_capacity(self.candidate_count());
        for &om in &self.om_s {
            for &vx in &self.vx_s {
                for &vy in &self.vy_s {
                    out.push(Twist::new(vx, vy, om));
                }
            }
        }
        out
    }

    /// Index of the candidate chosen by the last `step` (`None` after a goal/no-path shortcut).
    /// `Some(0)` with `feasible == false` is the all-infeasible fallback.
    pub fn last_best_index(&self) -> Option<usize> {
        self.last_best
    }

    fn sample_targets(&mut self, v: Twist) {
        let w = self.window(v);
        linspace_into(&mut self.vx_s, w.vx[0], w.vx[1]);
        linspace_into(&mut self.vy_s, w.vy[0], w.vy[1]);
        linspace_into(&mut self.om_s, w.omega[0], w.omega[1]);
    }

    /// Velocity ramps and heading sequences shared by all candidates with the same sample.
    fn prepare_rollouts(&mut self, pose: Pose, v: Twist) {
        let h = self.cfg.horizon_steps;
        let dt = self.cfg.dt;
        let [ax, ay, aw] = self.cfg.accel;
        let fill = |ramped: &mut [f64], targets: &[f64], cur: f64, a: f64| {
            for (i, &t) in targets.iter().enumerate() {
                let mut vel = cur;
                for k in 0..h {
                    vel = ramp(vel, t, a * dt);
                    ramped[i * h + k] = vel;
                }
            }
        };
        fill(&mut self.vx_ramp, &self.vx_s, v.vx, ax);
        fill(&mut self.vy_ramp, &self.vy_s, v.vy, ay);
        let sc0 = sin_cos(pose.yaw);
        for (i, &t) in self.om_s.iter().enumerate() {
            let (mut om, mut yaw, mut sc) = (v.omega, pose.yaw, sc0);
            for k in 0..h {
                self.heading_sc[i * h + k] = sc;
                om = ramp(om, t, aw * dt);
                let a = yaw + om * dt;
                let (s, c) = sin_cos(a);
                yaw = libm::atan2(s, c); // wrap_angle(a), keeping sin/cos for reuse
                // sin/cos of the wrapped heading are the ones of `a` when wrapping changed nothing.
                sc = if yaw == a { (s, c) } else { sin_cos(yaw) };
            }
            self.yaw_end[i] = yaw;
        }
    }

    /// Terminal position of candidate (iom, ivx, ivy), or `None` if a pose is blocked.
    #[inline]
    fn rollout(
        &self,
        map: &Lookup<'_>,
        start: Vec2,
        iom: usize,
        ivx: usize,
        ivy: usize,
    ) -> Option<Vec2> {
        let h = self.cfg.horizon_steps;
        let dt = self.cfg.dt;
        let sc = &self.heading_sc[iom * h..(iom + 1) * h];
        let vxs = &self.vx_ramp[ivx * h..(ivx + 1) * h];
        let vys = &self.vy_ramp[ivy * h..(ivy + 1) * h];
        let (mut x, mut y) = (start.x, start.y);
        for k in 0..h {
            let (s, c) = sc[k];
            let (vx, vy) = (vxs[k], vys[k]);
            x += (c * vx - s * vy) * dt;
            y += (s * vx + c * vy) * dt;
            if map.blocked(x, y) {
                return None;
            }
        }
        Some(Vec2::new(x, y))
    }
}

impl Default for Dwa {
    /// The original's DWA.
    fn default() -> Self {
        Self::new(DwaConfig::default()).expect("the default DWA config is valid")
    }
}

impl LocalPlanner for Dwa {
    fn step(&mut self, ctx: &LocalContext<'_>) -> LocalOutput {
        let pos = ctx.pose.pos();
        // The original's None-path shortcut and goal test (docs/original-behaviour.md §4.5, 7.1).
        if ctx.path.is_empty() || norm(pos - ctx.goal) < self.cfg.goal_tolerance_m {
            self.last_best = None;
            return LocalOutput {
                command: Twist::default(),
                goal_reached: true,
                sub_goal_index: 0,
                feasible: true,
            };
        }
        self.path.update(ctx.path);
        let (n0, _) = self.path.nearest(pos, 0);
        let ahead = ctx.velocity.vx * self.cfg.sub_goal_gain_s + self.cfg.sub_goal_offset_m;
        let sub_idx = self.path.sub_goal(n0, ahead, SubGoalRule::Next);
        let sub = self.path.points()[sub_idx];

        self.sample_targets(ctx.velocity);
        self.prepare_rollouts(ctx.pose, ctx.velocity);

        let [nvx, nvy, nom] = self.cfg.samples;
        let (wsd, wsa, wpd) = (
            self.cfg.sub_goal_distance_bias,
            self.cfg.sub_goal_angle_bias,
            self.cfg.path_distance_bias,
        );
        let map = Lookup::new(ctx.map);
        let mut best = (0usize, f64::INFINITY);
        let mut hint = n0;
        let mut idx = 0;
        for iom in 0..nom {
            let yaw_t = self.yaw_end[iom];
            for ivx in 0..nvx {
                for ivy in 0..nvy {
                    let this = idx;
                    idx += 1;
                    let Some(p) = self.rollout(&map, pos, iom, ivx, ivy) else {
                        continue;
                    };
                    // cost = (wsd*d_sub + wsa*angle) + wpd*d_path; each partial sum below is a
                    // lower bound of it, so a candidate is dropped only when it cannot win.
                    let to_sub = sub - p;
                    let a = wsd * norm(to_sub);
                    if a > best.1 {
                        continue;
                    }
                    let (near, d_path) = self.path.nearest(p, hint);
                    hint = near;
                    let b = wpd * d_path;
                    if a + b > best.1 {
                        continue;
                    }
                    let angle = wrap_angle(libm::atan2(to_sub.y, to_sub.x) - yaw_t).abs();
                    let cost = (a + wsa * angle) + b;
                    if cost < best.1 {
                        best = (this, cost);
                    }
                }
            }
        }
        // All infeasible: argmin of all-inf costs is index 0, the window's minimum corner (QUIRK).
        let feasible = best.1 < f64::INFINITY;
        let (ivx, ivy, iom) = self.decode(best.0);
        self.last_best = Some(best.0);
        LocalOutput {
            command: Twist::new(self.vx_s[ivx], self.vy_s[ivy], self.om_s[iom]),
            goal_reached: false,
            sub_goal_index: sub_idx,
            feasible,
        }
    }

    fn reseed(&mut self, _seed: u64) {}

    fn max_speed(&self) -> f64 {
        let (vx, vy) = (self.cfg.vx_limits[1], self.cfg.vy_limits[1]);
        libm::sqrt(vx * vx + vy * vy)
    }

    fn name(&self) -> &'static str {
        "dwa"
    }
}
