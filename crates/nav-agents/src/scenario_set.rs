//! A fixed list of accepted scenarios, one per episode seed (`replan scenarios` writes it,
//! `replan eval --scenario-set` reads it). TOML; floats are written in Rust's shortest
//! round-trip form, so every value reads back bit for bit.
//!
//! ```toml
//! map = 16
//! rng = "numpy"
//! [[episodes]]
//! seed = 0
//! start = [1.0, 1.0, -0.75]
//! goal = [1.0, 24.0]
//! [[episodes.obstacles]]
//! model = "social-force"
//! x = 1.3233589584249725
//! # y, yaw, vx, vy, omega, radius_m
//! ```

use std::path::{Path, PathBuf};

use crate::error::ScenarioError;
use crate::map_ref::MapRef;
use crate::obstacle::{MotionModel, Obstacle};
use crate::sampler::Draw;
use nav_world::{Pose, Vec2};

/// A scenario set file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSet {
    /// The map the scenarios were drawn on (required).
    pub map: MapRef,
    /// The random source they were drawn with, `chacha` or `numpy` (default: `chacha`); the
    /// evaluation's default random source for the episodes' own draws (Dijkstra ties).
    #[serde(default = "default_rng")]
    pub rng: String,
    /// One accepted scenario per episode, in evaluation order (required, at least one).
    pub episodes: Vec<SetEpisode>,
}

fn default_rng() -> String {
    "chacha".to_owned()
}

/// One accepted scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetEpisode {
    /// The episode seed (unique within the file).
    pub seed: u64,
    /// Start pose `[x (m), y (m), yaw (rad)]`.
    pub start: [f64; 3],
    /// Goal `[x (m), y (m)]`.
    pub goal: [f64; 2],
    /// Candidates the feasibility loop rejected before this one (information only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rejected: Option<u32>,
    /// Legacy NumPy words the rejected candidates' Dijkstra ties consumed; skipped before the
    /// episode's own searches so that `rng = "numpy"` replays its ties exactly (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub legacy_words_before: Option<u64>,
    /// Optimal length the drawing run found, m (information only; evaluation recomputes it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ol_m: Option<f64>,
    /// The obstacles in their initial state.
    #[serde(default)]
    pub obstacles: Vec<SetObstacle>,
}

/// One obstacle in its initial state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetObstacle {
    /// `point-mass`, `social-force` or `reactive-stop`.
    pub model: MotionModel,
    /// Centre, m.
    pub x: f64,
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
    /// Body-frame velocity, m/s (zero for the point-mass obstacles of the paper's scenarios).
    pub vx: f64,
    pub vy: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// Radius, m.
    pub radius_m: f64,
}

impl SetEpisode {
    /// The entry of a feasibility loop's accepted draw.
    pub fn from_draw(seed: u64, draw: &Draw) -> Self {
        Self {
            seed,
            start: [draw.start.x, draw.start.y, draw.start.yaw],
            goal: [draw.goal.x, draw.goal.y],
            rejected: None,
            legacy_words_before: None,
            ol_m: None,
            obstacles: draw
                .obstacles
                .iter()
                .map(|o| SetObstacle {
                    model: o.model,
                    x: o.pos.x,
                    y: o.pos.y,
                    yaw: o.yaw,
                    vx: o.target_vel.x,
                    vy: o.target_vel.y,
                    omega: o.omega,
                    radius_m: o.radius,
                })
                .collect(),
        }
    }

    /// The draw to start the episode from.
    pub fn draw(&self) -> Draw {
        let [x, y, yaw] = self.start;
        Draw {
            start: Pose::new(x, y, yaw),
            goal: Vec2::new(self.goal[0], self.goal[1]),
            obstacles: self
                .obstacles
                .iter()
                .map(|o| {
                    Obstacle::new(
                        Vec2::new(o.x, o.y),
                        o.yaw,
                        Vec2::new(o.vx, o.vy),
                        o.omega,
                        o.radius_m,
                        o.model,
                    )
                })
                .collect(),
        }
    }
}

impl ScenarioSet {
    /// Reads, parses and validates a scenario set.
    ///
    /// # Errors
    /// One-line [`ScenarioError`]s naming the file (and the field).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates TOML held in memory (errors name `<string>`).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, Path::new("<string>"))
    }

    fn parse(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let s: ScenarioSet = toml::from_str(text)
            .map_err(|e| ScenarioError::from_toml(path.to_path_buf(), text, &e))?;
        s.validate(path)?;
        Ok(s)
    }

    /// The file's text.
    pub fn to_toml_string(&self) -> String {
        // Every field is a plain value or table: serialisation cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// The episode seeds, in file order.
    pub fn seeds(&self) -> Vec<u64> {
        self.episodes.iter().map(|e| e.seed).collect()
    }

    /// The entry of `seed`.
    pub fn episode(&self, seed: u64) -> Option<&SetEpisode> {
        self.episodes.iter().find(|e| e.seed == seed)
    }

    fn validate(&self, path: &Path) -> Result<(), ScenarioError> {
        let bad = |field: String, problem: String| ScenarioError::Invalid {
            path: PathBuf::from(path),
            field,
            problem,
        };
        if !matches!(self.rng.as_str(), "chacha" | "numpy") {
            return Err(bad(
                "rng".into(),
                format!("{:?}: expected \"chacha\" or \"numpy\"", self.rng),
            ));
        }
        if self.episodes.is_empty() {
            return Err(bad("episodes".into(), "needs at least one episode".into()));
        }
        for (k, e) in self.episodes.iter().enumerate() {
            let field = |f: &str| format!("episodes[{k}].{f}");
            if let Some(j) = self.episodes[..k].iter().position(|o| o.seed == e.seed) {
                return Err(bad(
                    field("seed"),
                    format!("seed {} is also episodes[{j}]'s", e.seed),
                ));
            }
            if e.start.iter().chain(&e.goal).any(|v| !v.is_finite()) {
                return Err(bad(field("start/goal"), "must be finite".into()));
            }
            for (n, o) in e.obstacles.iter().enumerate() {
                let vals = [o.x, o.y, o.yaw, o.vx, o.vy, o.omega, o.radius_m];
                if vals.iter().any(|v| !v.is_finite()) {
                    return Err(bad(
                        field(&format!("obstacles[{n}]")),
                        "must be finite".into(),
                    ));
                }
                if o.radius_m <= 0.0 {
                    return Err(bad(
                        field(&format!("obstacles[{n}].radius_m")),
                        format!("{} must be > 0 (m)", o.radius_m),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ScenarioSet {
        ScenarioSet {
            map: MapRef::Pillars(16),
            rng: "numpy".into(),
            episodes: vec![SetEpisode {
                seed: 3,
                start: [1.0, 24.0, -0.75],
                goal: [21.0, 21.0],
                rejected: Some(2),
                legacy_words_before: Some(17),
                ol_m: Some(28.48310122170467),
                obstacles: vec![SetObstacle {
                    model: MotionModel::SocialForce,
                    x: 1.3233589584249725,
                    y: 0.1 + 0.2,
                    yaw: -2.1276149085702274,
                    vx: -0.0,
                    vy: 5e-324,
                    omega: f64::MAX,
                    radius_m: 1.5,
                }],
            }],
        }
    }

    #[test]
    fn floats_round_trip_bit_for_bit() {
        let s = sample();
        let back = ScenarioSet::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(back, s);
        let (a, b) = (&s.episodes[0].obstacles[0], &back.episodes[0].obstacles[0]);
        for (x, y) in [(a.y, b.y), (a.vx, b.vx), (a.vy, b.vy), (a.omega, b.omega)] {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        let d = back.episodes[0].draw();
        assert_eq!(
            SetEpisode::from_draw(3, &d).obstacles,
            s.episodes[0].obstacles
        );
    }

    #[test]
    fn bad_files_get_one_line_errors() {
        let ok = sample().to_toml_string();
        for (text, want) in [
            (ok.replace("seed = 3", "seed = -3"), "line"),
            (ok.replace("\"numpy\"", "\"pcg\""), "field `rng`"),
            (ok.replace("radius_m = 1.5", "radius_m = 0.0"), "radius_m"),
            (ok.replace("social-force", "ghost"), "ghost"),
            (
                "map = 16\nepisodes = []\n".to_owned(),
                "at least one episode",
            ),
            (
                format!(
                    "{ok}\n[[episodes]]\nseed = 3\nstart = [1.0, 1.0, 0.0]\ngoal = [2.0, 2.0]\n"
                ),
                "also episodes[0]",
            ),
        ] {
            let e = ScenarioSet::from_toml_str(&text).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
