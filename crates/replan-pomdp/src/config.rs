//! Environment configuration: timing, radii, planners and the fidelity switches.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use nav_agents::ScenarioSet;
use nav_global::{GlobalConfig, GlobalPlannerKind};
use nav_local::LocalPlannerKind;
use serde::{Deserialize, Serialize};

/// Where an episode's random draws come from (docs/fidelity.md, deviation 1).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RngSource {
    /// Named ChaCha8 streams keyed by (episode seed, stream id): the default.
    #[default]
    ChaCha,
    /// The original's NumPy streams: the scenario from `default_rng(seed)` (PCG64) and
    /// Dijkstra's tie-breaks from `np.random.seed(seed)` (MT19937), so episode seed s is the
    /// original's scenario s. PRM, RRT* and MPC keep their ChaCha streams. Seeds below 2^32.
    NumPy,
}

impl RngSource {
    /// The config / CLI name: `chacha` or `numpy`.
    pub fn name(self) -> &'static str {
        match self {
            Self::ChaCha => "chacha",
            Self::NumPy => "numpy",
        }
    }

    /// Whether this is the default (`chacha`).
    pub fn is_chacha(&self) -> bool {
        *self == Self::ChaCha
    }
}

impl fmt::Display for RngSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// An unknown random-source name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown random source {name:?}; expected chacha or numpy")]
pub struct UnknownRngSource {
    pub name: String,
}

impl FromStr for RngSource {
    type Err = UnknownRngSource;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "chacha" => Ok(Self::ChaCha),
            "numpy" => Ok(Self::NumPy),
            _ => Err(UnknownRngSource { name: s.to_owned() }),
        }
    }
}

/// Switches for the original's quirks. `true` everywhere is the original's behaviour (the
/// default, preset `original`); [`Fidelity::fixed`] turns every one the other way.
/// docs/fidelity.md lists each with the test that pins it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fidelity {
    /// The observation, its collision flag and the goal flag describe the state one control step
    /// before the simulator's (docs/original-behaviour.md §9.2). Default: true.
    pub observation_lag: bool,
    /// Scan points in the rear sector of width |yaw| are dropped (unwrapped bearing filter,
    /// docs/original-behaviour.md §5.3). Default: true.
    pub scan_blind_sector: bool,
    /// Dijkstra's path descent never resets its diagonal-blocking flags (docs/original-behaviour.md
    /// §6.1). Default: true.
    pub dijkstra_sticky_flags: bool,
    /// PRM samples a fresh roadmap at every plan (docs/original-behaviour.md §6.2). Default: true.
    pub prm_resample_each_plan: bool,
    /// RRT* rewiring never happens (docs/original-behaviour.md §6.3). Default: true.
    pub rrt_star_noop_rewire: bool,
    /// RRT* path reconstruction skips the last vertex, repeats the start and returns a path to
    /// the vertex nearest the goal when the goal was never reached (docs/original-behaviour.md
    /// §6.3). Default: true.
    pub rrt_star_reconstruction_quirk: bool,
    /// A collision during a replan's 9 old-path steps does not end the episode when the extra
    /// control step leaves the collision zone (docs/original-behaviour.md §12.3). Default: true.
    pub replan_collision_lost: bool,
}

impl Default for Fidelity {
    fn default() -> Self {
        Self::original()
    }
}

impl Fidelity {
    pub const fn original() -> Self {
        Self {
            observation_lag: true,
            scan_blind_sector: true,
            dijkstra_sticky_flags: true,
            prm_resample_each_plan: true,
            rrt_star_noop_rewire: true,
            rrt_star_reconstruction_quirk: true,
            replan_collision_lost: true,
        }
    }

    pub const fn fixed() -> Self {
        Self {
            observation_lag: false,
            scan_blind_sector: false,
            dijkstra_sticky_flags: false,
            prm_resample_each_plan: false,
            rrt_star_noop_rewire: false,
            rrt_star_reconstruction_quirk: false,
            replan_collision_lost: false,
        }
    }

    /// `original` or `fixed`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "original" => Some(Self::original()),
            "fixed" => Some(Self::fixed()),
            _ => None,
        }
    }

    pub fn global_options(&self) -> GlobalConfig {
        GlobalConfig {
            sticky_flags: self.dijkstra_sticky_flags,
            prm_keep_roadmap: !self.prm_resample_each_plan,
            rrt_real_rewire: !self.rrt_star_noop_rewire,
            rrt_fix_reconstruction: !self.rrt_star_reconstruction_quirk,
        }
    }
}

pub use nav_world::CONTROL_DT_S;

/// The POMDP's constants and planner choice. Defaults are the original's. The control interval
/// is not a field: it is [`CONTROL_DT_S`], the one dt of the simulator, the stuck detector, the
/// local planners and the metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Episode limit in control steps (default 500). A replan started before the limit runs to
    /// its end, so episodes can last up to `max_steps + replan_steps - 1`.
    pub max_steps: u32,
    /// Control steps of a replan POMDP step, K (default 10): K - 1 on the old path, 1 on the new.
    pub replan_steps: u32,
    /// Robot radius for the collision test, metres (default 1.0).
    pub robot_radius_m: f64,
    /// Extra clearance of start and goal at spawn, metres (default 0.3: tested at 1.3 m).
    pub spawn_margin_m: f64,
    /// Goal test distance for the lag-free goal flag, metres (default 1.0, the local planners' own
    /// tolerance).
    pub goal_tolerance_m: f64,
    /// Most scenario draws tried by the feasibility loop before reset gives up with an error
    /// naming the rules that rejected them (default 10 000; the paper's scenarios need at most
    /// a few dozen).
    pub max_reset_attempts: u32,
    /// Global planner (default dijkstra).
    pub global: GlobalPlannerKind,
    /// Local planner (default dwa).
    pub local: LocalPlannerKind,
    /// The original's quirks (default: all reproduced).
    pub fidelity: Fidelity,
    /// Random source of the episodes, `chacha` (default) or `numpy`.
    pub rng: RngSource,
    /// A fixed list of scenarios: episode seed s starts from the set's entry of s instead of
    /// the sampler (`replan eval --scenario-set`). Not a config-file field.
    #[serde(skip)]
    pub scenario_set: Option<Arc<ScenarioSet>>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            max_steps: 500,
            replan_steps: 10,
            robot_radius_m: 1.0,
            spawn_margin_m: 0.3,
            goal_tolerance_m: 1.0,
            max_reset_attempts: 10_000,
            global: GlobalPlannerKind::default(),
            local: LocalPlannerKind::default(),
            fidelity: Fidelity::original(),
            rng: RngSource::ChaCha,
            scenario_set: None,
        }
    }
}
