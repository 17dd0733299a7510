//! The scenario format (docs/original-behaviour.md §2.1): where the robot may start, where its goal
//! may be, and how the
//! unforeseen obstacles are drawn. TOML, SI units, unknown fields rejected.
//!
//! A scenario is an experiment-level choice, so it has no `Default`; the fields that have the
//! paper's value as a natural default (documented per field) may be left out of a file.

use crate::error::ScenarioError;
use crate::map_ref::MapRef;
use crate::obstacle::MotionModel;
use nav_world::PILLAR_COUNTS;
use std::path::{Path, PathBuf};

/// Most obstacles a scenario may ask for.
pub const MAX_OBSTACLES: u32 = 100;

/// One scenario file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name, used in result files (required).
    pub name: String,
    /// The map: a built-in pillar count (`16`) or a path to a ROS map YAML (required).
    pub map: MapRef,
    /// Start poses `[x (m), y (m), yaw (rad)]`; one is drawn uniformly per episode (required,
    /// at least one).
    pub start_candidates: Vec<[f64; 3]>,
    /// Goal positions `[x (m), y (m)]`; one is drawn uniformly per episode, independently of
    /// the start (required, at least one). The goal yaw never matters (docs/original-behaviour.md
    /// §4.5).
    pub goal_candidates: Vec<[f64; 2]>,
    /// A draw is feasible only if its optimal (smoothed Dijkstra) path is at least this ratio
    /// times the map width in metres long (dimensionless, default: 1.0, i.e. 25 m on the
    /// 25 m floor; docs/original-behaviour.md §2.4).
    #[serde(default = "default_min_path_length_ratio")]
    pub min_path_length_ratio: f64,
    /// How the unforeseen obstacles are drawn (default: [`ObstacleSpec::paper`]).
    #[serde(default = "ObstacleSpec::paper")]
    pub obstacles: ObstacleSpec,
}

fn default_min_path_length_ratio() -> f64 {
    1.0
}

/// The obstacle template (docs/original-behaviour.md §2.1 "constraints"). Each range is `[lo, hi]`
/// and is sampled
/// uniformly in `[lo, hi)`; `lo == hi` gives a constant.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Number of obstacles, at most 100 (default: 10).
    #[serde(default = "d_count")]
    pub count: u32,
    /// Radius of every obstacle, m (default: 1.5, drawn as 14 px at 0.1 m).
    #[serde(default = "d_radius")]
    pub radius_m: f64,
    /// Centre x range, m (default: [1.0, 24.0]).
    #[serde(default = "d_pos")]
    pub x: [f64; 2],
    /// Centre y range, m (default: [1.0, 24.0]).
    #[serde(default = "d_pos")]
    pub y: [f64; 2],
    /// Initial yaw range, rad (default: [-3.14, 3.14]).
    #[serde(default = "d_yaw")]
    pub yaw: [f64; 2],
    /// Body-frame forward velocity range, m/s (default: [-1.0, 1.0]).
    #[serde(default = "d_unit")]
    pub vx: [f64; 2],
    /// Body-frame lateral velocity range, m/s (default: [-1.0, 1.0]).
    #[serde(default = "d_unit")]
    pub vy: [f64; 2],
    /// Yaw-rate range, rad/s (default: [-1.0, 1.0]).
    #[serde(default = "d_unit")]
    pub omega: [f64; 2],
    /// Models to draw from, uniformly by index (duplicates weight a model): `point-mass`
    /// (velocities zeroed: an unforeseen static obstacle), `social-force`, `reactive-stop`
    /// (default: all three).
    #[serde(default = "d_models")]
    pub models: Vec<MotionModel>,
}

fn d_count() -> u32 {
    10
}
fn d_radius() -> f64 {
    1.5
}
fn d_pos() -> [f64; 2] {
    [1.0, 24.0]
}
// The original's literal 3.14, not pi: a yaw in (3.14, pi] is never drawn.
#[allow(clippy::approx_constant)]
fn d_yaw() -> [f64; 2] {
    [-3.14, 3.14]
}
fn d_unit() -> [f64; 2] {
    [-1.0, 1.0]
}
fn d_models() -> Vec<MotionModel> {
    MotionModel::ALL.to_vec()
}

impl ObstacleSpec {
    /// The paper's template: 10 obstacles of 1.5 m, x, y in [1, 24] m, yaw in [-3.14, 3.14],
    /// vx, vy in [-1, 1] m/s, omega in [-1, 1] rad/s, all three models.
    pub fn paper() -> Self {
        Self {
            count: d_count(),
            radius_m: d_radius(),
            x: d_pos(),
            y: d_pos(),
            yaw: d_yaw(),
            vx: d_unit(),
            vy: d_unit(),
            omega: d_unit(),
            models: d_models(),
        }
    }
}

/// The label used for scenarios that do not come from a file.
const IN_MEMORY: &str = "<string>";

impl Scenario {
    /// Parses and validates scenario TOML held in memory (errors name the file `<string>`).
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        Self::parse(text, Path::new(IN_MEMORY))
    }

    /// Reads, parses and validates a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] if unreadable, [`ScenarioError::Parse`] for bad TOML, unknown
    /// fields or wrong types (with line, column and the offending line), and
    /// [`ScenarioError::Invalid`] for values out of range; every message names the file.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let s: Scenario = toml::from_str(text)
            .map_err(|e| ScenarioError::from_toml(path.to_path_buf(), text, &e))?;
        s.validate().map_err(|e| e.with_path(path.to_path_buf()))?;
        Ok(s)
    }

    /// The start candidates as poses, in file order.
    pub fn start_poses(&self) -> Vec<nav_world::Pose> {
        self.start_candidates
            .iter()
            .map(|&[x, y, yaw]| nav_world::Pose::new(x, y, yaw))
            .collect()
    }

    /// The goal candidates as points, in file order.
    pub fn goal_points(&self) -> Vec<nav_world::Vec2> {
        self.goal_candidates
            .iter()
            .map(|&[x, y]| nav_world::Vec2::new(x, y))
            .collect()
    }

    /// Checks every value: a known pillar count or a non-empty path, at least one start and one
    /// goal, finite coordinates, `lo <= hi` for every range, `count <= 100`, a positive radius,
    /// a non-negative ratio and at least one model. Errors name the field.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| ScenarioError::Invalid {
            path: PathBuf::from(IN_MEMORY),
            field: field.to_owned(),
            problem,
        };
        if self.name.trim().is_empty() {
            return Err(bad("name", "must not be empty".into()));
        }
        match &self.map {
            MapRef::Pillars(n) if !PILLAR_COUNTS.contains(n) => {
                return Err(bad(
                    "map",
                    format!(
                        "no built-in map with {n} pillars, expected one of {PILLAR_COUNTS:?} or a path to a ROS map YAML"
                    ),
                ));
            }
            MapRef::Path(p) if p.trim().is_empty() => {
                return Err(bad(
                    "map",
                    "empty path, expected a pillar count or a path to a ROS map YAML".into(),
                ));
            }
            _ => {}
        }
        if self.start_candidates.is_empty() {
            return Err(bad(
                "start_candidates",
                "needs at least one [x, y, yaw]".into(),
            ));
        }
        for (k, c) in self.start_candidates.iter().enumerate() {
            if c.iter().any(|v| !v.is_finite()) {
                return Err(bad(
                    &format!("start_candidates[{k}]"),
                    format!("{c:?} is not finite"),
                ));
            }
        }
        if self.goal_candidates.is_empty() {
            return Err(bad("goal_candidates", "needs at least one [x, y]".into()));
        }
        for (k, c) in self.goal_candidates.iter().enumerate() {
            if c.iter().any(|v| !v.is_finite()) {
                return Err(bad(
                    &format!("goal_candidates[{k}]"),
                    format!("{c:?} is not finite"),
                ));
            }
        }
        if !(self.min_path_length_ratio.is_finite() && self.min_path_length_ratio >= 0.0) {
            return Err(bad(
                "min_path_length_ratio",
                format!(
                    "{} must be a finite number >= 0",
                    self.min_path_length_ratio
                ),
            ));
        }
        let o = &self.obstacles;
        if o.count > MAX_OBSTACLES {
            return Err(bad(
                "obstacles.count",
                format!("{} is more than {MAX_OBSTACLES}", o.count),
            ));
        }
        if !(o.radius_m.is_finite() && o.radius_m > 0.0) {
            return Err(bad(
                "obstacles.radius_m",
                format!("{} must be a finite number > 0 (m)", o.radius_m),
            ));
        }
        for (field, [lo, hi]) in [
            ("x", o.x),
            ("y", o.y),
            ("yaw", o.yaw),
            ("vx", o.vx),
            ("vy", o.vy),
            ("omega", o.omega),
        ] {
            let field = format!("obstacles.{field}");
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(bad(&field, format!("[{lo}, {hi}] must be finite")));
            }
            if lo > hi {
                return Err(bad(
                    &field,
                    format!("[{lo}, {hi}] has lo > hi, expected [lo, hi] with lo <= hi"),
                ));
            }
        }
        if o.models.is_empty() {
            return Err(bad(
                "obstacles.models",
                "needs at least one of \"point-mass\", \"social-force\", \"reactive-stop\"".into(),
            ));
        }
        Ok(())
    }

    /// The shortest acceptable optimal path for a map `map_width_m` metres wide, in m:
    /// `min_path_length_ratio * map_width_m` (docs/original-behaviour.md §2.4; 25.0 m on the
    /// paper's floor).
    pub fn required_path_length_m(&self, map_width_m: f64) -> f64 {
        self.min_path_length_ratio * map_width_m
    }
}
