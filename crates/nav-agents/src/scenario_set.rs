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

use std::io::Read as _;
use std::path::{Path, PathBuf};

use crate::error::ScenarioError;
use crate::map_ref::MapRef;
use crate::obstacle::{MotionModel, Obstacle};
use crate::sampler::Draw;
use crate::scenario::MAX_OBSTACLES;
use nav_world::{OccupancyGrid, Pose, Vec2};

/// Most episodes a scenario set holds (`replan scenarios --episodes` too). docs/limits.md.
pub const MAX_SET_EPISODES: usize = 10_000;

/// Largest scenario set file read, bytes (32 MiB; 10,000 episodes of the paper's 10 obstacles
/// take 22 MB). Parsing takes about 22 times the file's size in memory (measured: 490 MB for
/// 22 MB), so this bounds a set's parse below 1 GB. A larger file is refused unread.
/// docs/limits.md.
pub const MAX_SET_BYTES: u64 = 32 << 20;

/// The fingerprint of a map's occupancy grid as a set stores it (`map_fingerprint`): FNV-1a
/// (64 bit) over the grid's size, resolution, origin and cells, as `fnv1a64:<16 hex digits>`.
/// Not a cryptographic hash: it tells a set drawn on another map (or an edited map file) from
/// its own map, nothing more.
pub fn map_fingerprint(grid: &OccupancyGrid) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let g = &grid.geom;
    let mut h = OFFSET;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(PRIME);
        }
    };
    eat(&(g.width as u64).to_le_bytes());
    eat(&(g.height as u64).to_le_bytes());
    eat(&g.resolution.to_bits().to_le_bytes());
    eat(&g.origin.x.to_bits().to_le_bytes());
    eat(&g.origin.y.to_bits().to_le_bytes());
    eat(&grid.cells);
    format!("fnv1a64:{h:016x}")
}

/// The rectangle a map covers, metres (`x0 <= x <= x1`, `y0 <= y <= y1`), and its label for
/// messages: what [`ScenarioSet::check_map`] checks a set against.
#[derive(Debug, Clone, PartialEq)]
pub struct MapBounds {
    /// The map's label in tables (`16`, or the YAML's stem).
    pub label: String,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl MapBounds {
    /// The bounds of `grid`, labelled `label`.
    pub fn of(grid: &OccupancyGrid, label: &str) -> Self {
        let g = &grid.geom;
        let ext = g.extent_m();
        Self {
            label: label.to_owned(),
            x0: g.origin.x,
            x1: g.origin.x + ext.x,
            y0: g.origin.y,
            y1: g.origin.y + ext.y,
        }
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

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
    /// [`map_fingerprint`] of the map the scenarios were drawn on (written by `replan
    /// scenarios`; optional, older sets lack it). When present, evaluating the set on a map
    /// with another fingerprint is an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_fingerprint: Option<String>,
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

/// Counts the `[[episodes]]` and `[[episodes.obstacles]]` headers before the file is parsed,
/// so that a set past the caps is refused without building its document in memory (parsed
/// TOML takes many times the text's size). Sets written another way (inline tables) are
/// caught by [`ScenarioSet::validate`] after parsing.
fn precount(text: &str, path: &Path) -> Result<(), ScenarioError> {
    let bad = |field: String, problem: String| ScenarioError::Invalid {
        path: PathBuf::from(path),
        field,
        problem,
    };
    let (mut episodes, mut obstacles) = (0usize, 0usize);
    for line in text.lines() {
        match line.trim() {
            "[[episodes]]" => {
                episodes += 1;
                obstacles = 0;
                if episodes > MAX_SET_EPISODES {
                    return Err(bad(
                        "episodes".into(),
                        format!(
                            "more than {MAX_SET_EPISODES} episodes: a scenario set holds at most {MAX_SET_EPISODES}"
                        ),
                    ));
                }
            }
            "[[episodes.obstacles]]" => {
                obstacles += 1;
                if obstacles > MAX_OBSTACLES as usize {
                    return Err(bad(
                        format!("episodes[{}].obstacles", episodes.saturating_sub(1)),
                        format!(
                            "more than {MAX_OBSTACLES} obstacles: at most {MAX_OBSTACLES} per episode (as a scenario file's obstacles.count)"
                        ),
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

impl ScenarioSet {
    /// Reads, parses and validates a scenario set.
    ///
    /// # Errors
    /// One-line [`ScenarioError`]s naming the file (and the field).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let io = |source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        };
        // A huge file is refused by its size, unread; a device or pipe (no size) is read at
        // most one byte past the limit.
        let file = std::fs::File::open(path).map_err(io)?;
        let size = file.metadata().map_err(io)?.len();
        let mut text = String::new();
        if size <= MAX_SET_BYTES {
            file.take(MAX_SET_BYTES + 1)
                .read_to_string(&mut text)
                .map_err(io)?;
        }
        if size > MAX_SET_BYTES || text.len() as u64 > MAX_SET_BYTES {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                field: "(file)".into(),
                problem: format!(
                    "larger than {MAX_SET_BYTES} bytes (32 MiB), the limit of a scenario set"
                ),
            });
        }
        Self::parse(&text, path)
    }

    /// Parses and validates TOML held in memory (errors name `<string>`).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, Path::new("<string>"))
    }

    fn parse(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        precount(text, path)?;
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
        if self.episodes.len() > MAX_SET_EPISODES {
            return Err(bad(
                "episodes".into(),
                format!(
                    "{} episodes: a scenario set holds at most {MAX_SET_EPISODES}",
                    self.episodes.len()
                ),
            ));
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
            if e.obstacles.len() > MAX_OBSTACLES as usize {
                return Err(bad(
                    field("obstacles"),
                    format!(
                        "{} obstacles: at most {MAX_OBSTACLES} per episode (as a scenario file's obstacles.count)",
                        e.obstacles.len()
                    ),
                ));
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

    /// Checks the set against the map it is evaluated on: the stored fingerprint (when the file
    /// has one) is the map's, and every start, goal and obstacle centre lies on the map.
    /// `path` is the file named in the errors.
    ///
    /// # Errors
    /// One-line [`ScenarioError::Invalid`]s naming the file, the episode index and the field.
    pub fn check_map(
        &self,
        path: &Path,
        bounds: &MapBounds,
        fingerprint: &str,
    ) -> Result<(), ScenarioError> {
        let bad = |field: String, problem: String| ScenarioError::Invalid {
            path: PathBuf::from(path),
            field,
            problem,
        };
        if let Some(f) = self
            .map_fingerprint
            .as_deref()
            .filter(|f| *f != fingerprint)
        {
            return Err(bad(
                "map_fingerprint".into(),
                format!(
                    "{f} is not the fingerprint of map {} ({fingerprint}): the set was drawn on another map",
                    bounds.label
                ),
            ));
        }
        let b = bounds;
        let outside = |field: String, [x, y]: [f64; 2]| {
            bad(
                field,
                format!(
                    "[{x}, {y}] lies outside map {} (x in [{}, {}], y in [{}, {}] m)",
                    b.label, b.x0, b.x1, b.y0, b.y1
                ),
            )
        };
        for (k, e) in self.episodes.iter().enumerate() {
            if !b.contains(e.start[0], e.start[1]) {
                return Err(outside(
                    format!("episodes[{k}].start"),
                    [e.start[0], e.start[1]],
                ));
            }
            if !b.contains(e.goal[0], e.goal[1]) {
                return Err(outside(format!("episodes[{k}].goal"), e.goal));
            }
            if let Some((n, o)) = e
                .obstacles
                .iter()
                .enumerate()
                .find(|(_, o)| !b.contains(o.x, o.y))
            {
                return Err(outside(format!("episodes[{k}].obstacles[{n}]"), [o.x, o.y]));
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
            map_fingerprint: Some(map_fingerprint(&nav_world::pillar_map(16).unwrap())),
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

    #[test]
    fn obstacle_and_episode_counts_are_capped() {
        let mut s = sample();
        let o = s.episodes[0].obstacles[0];
        s.episodes[0].obstacles = vec![o; MAX_OBSTACLES as usize];
        s.validate(Path::new("s.toml")).unwrap();
        s.episodes[0].obstacles.push(o);
        let e = s.validate(Path::new("s.toml")).unwrap_err().to_string();
        assert_eq!(
            e,
            "scenario file s.toml: field `episodes[0].obstacles`: 101 obstacles: at most 100 per episode (as a scenario file's obstacles.count)"
        );
        let mut s = sample();
        let one = s.episodes[0].clone();
        s.episodes = (0..=MAX_SET_EPISODES as u64)
            .map(|seed| SetEpisode {
                seed,
                obstacles: Vec::new(),
                ..one.clone()
            })
            .collect();
        let e = s.validate(Path::new("s.toml")).unwrap_err().to_string();
        assert!(
            e.contains("10001 episodes: a scenario set holds at most 10000"),
            "{e}"
        );
    }

    #[test]
    fn counts_past_the_caps_are_refused_before_parsing() {
        let ok = sample().to_toml_string();
        let obstacle = &ok[ok.find("[[episodes.obstacles]]").unwrap()..];
        let crowd = format!("{ok}{}", obstacle.repeat(MAX_OBSTACLES as usize));
        let e = ScenarioSet::from_toml_str(&crowd).unwrap_err().to_string();
        assert!(
            e.contains("field `episodes[0].obstacles`: more than 100 obstacles"),
            "{e}"
        );
        let one = "[[episodes]]\nseed = 1\nstart = [1.0, 1.0, 0.0]\ngoal = [2.0, 2.0]\n";
        let long = format!("map = 16\n{}", one.repeat(MAX_SET_EPISODES + 1));
        let e = ScenarioSet::from_toml_str(&long).unwrap_err().to_string();
        assert!(e.contains("more than 10000 episodes"), "{e}");
    }

    #[test]
    fn a_file_over_the_size_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("huge.toml");
        // sparse: no disk space used, and the reader must not read it
        std::fs::File::create(&p)
            .unwrap()
            .set_len(MAX_SET_BYTES + 1)
            .unwrap();
        let e = ScenarioSet::from_toml_file(&p).unwrap_err().to_string();
        assert!(
            e.contains("huge.toml") && e.contains("larger than 33554432 bytes"),
            "{e}"
        );
    }

    #[test]
    fn a_set_is_checked_against_the_map_it_runs_on() {
        let sixteen = nav_world::pillar_map(16).unwrap();
        let nine = nav_world::pillar_map(9).unwrap();
        let (fp16, fp9) = (map_fingerprint(&sixteen), map_fingerprint(&nine));
        assert_ne!(fp16, fp9);
        assert!(fp16.starts_with("fnv1a64:") && fp16.len() == 24, "{fp16}");
        let b16 = MapBounds::of(&sixteen, "16");
        let p = Path::new("set.toml");
        let s = sample();
        s.check_map(p, &b16, &fp16).unwrap();
        let e = s.check_map(p, &b16, &fp9).unwrap_err().to_string();
        assert!(
            e.starts_with("scenario file set.toml: field `map_fingerprint`: ")
                && e.contains("the set was drawn on another map"),
            "{e}"
        );
        // without a stored fingerprint only the bounds are checked
        let mut old = sample();
        old.map_fingerprint = None;
        old.check_map(p, &b16, &fp9).unwrap();
        let mut off = sample();
        off.episodes[0].goal = [100.0, -50.0];
        let e = off.check_map(p, &b16, &fp16).unwrap_err().to_string();
        // (the float32 resolution makes the floor 25.00000037 m wide)
        assert!(
            e.starts_with(
                "scenario file set.toml: field `episodes[0].goal`: [100, -50] lies outside map 16 (x in [0, 25.0000"
            ),
            "{e}"
        );
        let mut off = sample();
        off.episodes[0].start[1] = 25.5;
        assert!(
            off.check_map(p, &b16, &fp16)
                .unwrap_err()
                .to_string()
                .contains("episodes[0].start")
        );
        let mut off = sample();
        off.episodes[0].obstacles[0].x = -1e300;
        assert!(
            off.check_map(p, &b16, &fp16)
                .unwrap_err()
                .to_string()
                .contains("episodes[0].obstacles[0]")
        );
    }
}
