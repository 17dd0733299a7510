//! The typed run specification of an environment: which map, planners, fidelity preset, scenario
//! (or scenario set) and random source, resolved once ([`EnvSpec::resolve`]) into the map layer, the scenario and
//! the [`EnvConfig`] that [`ReplanEnv::new`] takes.
//!
//! Resolution rules (README "Settings"):
//! - a scenario file's `map` is used unless a map is given; a given map that names another map
//!   than the file's is an error ([`EnvSpecError::MapContradiction`]); the same holds for a
//!   scenario set's `map` (`replan eval --scenario-set`);
//! - without a scenario file, a built-in pillar map gets the paper's scenario of its pillar count
//!   (the 16-pillar one for 4 and 32 pillars, as the original's configs do), and a ROS map YAML
//!   gets [`derived_scenario`]: the paper's corner layout scaled to the map's extent;
//! - every start and goal candidate must lie inside the map ([`EnvSpecError::OutsideMap`]).
//!
//! ```
//! use replan_pomdp::{EnvSpec, Preset};
//! let spec = EnvSpec { preset: Preset::Fixed, ..EnvSpec::default() };
//! let env = spec.resolve().unwrap();
//! assert_eq!(env.label, "16");
//! assert_eq!(env.scenario.name, "sixteen_pillar");
//! assert!(!env.config.fidelity.observation_lag);
//! let mut pomdp = env.build().unwrap();
//! pomdp.try_reset(0).unwrap();
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;

use nav_agents::{
    MapBounds, MapRef, ObstacleSpec, Scenario, ScenarioError, ScenarioSet, map_fingerprint,
};
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use nav_world::{
    MapError, OccupancyGrid, PILLAR_COUNTS, StaticLayer, Vec2, load_ros_map, pillar_map,
};
use serde::{Deserialize, Serialize};

use crate::config::{EnvConfig, Fidelity, RngSource};
use crate::env::ReplanEnv;
use crate::error::EnvError;
use crate::setting::SettingError;

/// The map used when neither a map nor a scenario file is given.
pub const DEFAULT_PILLARS: u32 = 16;

/// A fidelity preset by name (`original`, the default, or `fixed`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Every quirk of the original reproduced.
    #[default]
    Original,
    /// Every quirk fixed.
    Fixed,
}

impl Preset {
    /// Both presets.
    pub const ALL: [Preset; 2] = [Preset::Original, Preset::Fixed];

    /// The fidelity switches of the preset.
    pub fn fidelity(self) -> Fidelity {
        match self {
            Preset::Original => Fidelity::original(),
            Preset::Fixed => Fidelity::fixed(),
        }
    }

    /// `original` or `fixed`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Original => "original",
            Preset::Fixed => "fixed",
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Preset {
    type Err = EnvSpecError;
    fn from_str(s: &str) -> Result<Self, EnvSpecError> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| EnvSpecError::UnknownPreset(s.to_owned()))
    }
}

/// Errors of resolving an [`EnvSpec`]. Every message is one line naming the input at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvSpecError {
    /// A pillar count without a built-in map.
    #[error(
        "no built-in map with {0} pillars (expected one of {counts:?} or a ROS map YAML path)",
        counts = PILLAR_COUNTS
    )]
    UnknownPillars(u32),
    /// A map path that does not exist.
    #[error("{0}: not a pillar count ({counts:?}) and no such file", counts = PILLAR_COUNTS)]
    NoSuchMap(String),
    /// A ROS map that does not load.
    #[error("{0}")]
    Map(#[from] MapError),
    /// A scenario file that does not load or validate.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// An unknown preset name.
    #[error("unknown preset {0:?} (expected original or fixed)")]
    UnknownPreset(String),
    /// The given map is not the scenario file's map.
    #[error("{given_by} {given} contradicts map = {file} of {}; give one of them (or a file whose map is {given})", scenario.display())]
    MapContradiction {
        /// What gave the map: `--map`, or the scenario set's `map`.
        given_by: String,
        /// The map given.
        given: String,
        /// The scenario file's map, as written.
        file: String,
        /// The scenario file.
        scenario: PathBuf,
    },
    /// A ROS map too small for the derived corner scenario.
    #[error(
        "map {label} is {width_m:.1} m x {height_m:.1} m: too small to derive a scenario (starts and goals 1 m inside its corners need at least 4 m x 4 m); give a scenario file"
    )]
    NoScenario {
        /// The map label.
        label: String,
        /// Width in metres.
        width_m: f64,
        /// Height in metres.
        height_m: f64,
    },
    /// No goal candidate can be reached from any start candidate on the static map.
    #[error(
        "scenario {scenario}: none of its {goals} goal candidates is reachable from any of its {starts} start candidates on map {label} (walled off on the static map, inflated by the robot's 1.1 m); every scenario draw would be rejected"
    )]
    Unreachable {
        /// The scenario name.
        scenario: String,
        /// The map label.
        label: String,
        /// Start candidates.
        starts: usize,
        /// Goal candidates.
        goals: usize,
    },
    /// A start or goal candidate outside the map.
    #[error(
        "scenario {scenario}: {field} = {value:?} lies outside map {label} (x in [{x0}, {x1}], y in [{y0}, {y1}] m)"
    )]
    OutsideMap {
        /// The scenario name.
        scenario: String,
        /// `start_candidates[k]` or `goal_candidates[k]`.
        field: String,
        /// The point, metres.
        value: [f64; 2],
        /// The map label.
        label: String,
        /// Map bounds, metres.
        x0: f64,
        /// Map bounds, metres.
        x1: f64,
        /// Map bounds, metres.
        y0: f64,
        /// Map bounds, metres.
        y1: f64,
    },
}

/// `16` is a built-in pillar map, anything else a ROS map YAML path (as a `--map` value).
pub fn map_ref_from_arg(arg: &str) -> MapRef {
    match arg.trim().parse::<u32>() {
        Ok(n) => MapRef::Pillars(n),
        Err(_) => MapRef::Path(arg.to_owned()),
    }
}

/// A map's label in tables: the pillar count, or the YAML's stem (its folder's name when the file
/// is called `map.yaml`).
pub fn map_label(map: &MapRef) -> String {
    match map {
        MapRef::Pillars(n) => n.to_string(),
        MapRef::Path(p) => {
            let path = Path::new(p);
            path.parent()
                .and_then(|d| d.file_name())
                .filter(|_| path.file_stem().is_some_and(|s| s == "map"))
                .or(path.file_stem())
                .map_or_else(|| p.clone(), |s| s.to_string_lossy().into_owned())
        }
    }
}

/// A loaded map: its table label, where it came from and the grid.
#[derive(Debug, Clone)]
pub struct LoadedMap {
    /// Label in tables.
    pub label: String,
    /// The map as given.
    pub source: MapRef,
    /// The occupancy grid.
    pub grid: OccupancyGrid,
}

impl LoadedMap {
    /// Loads a built-in pillar map or a ROS map YAML (a path as given, relative to the current
    /// folder).
    ///
    /// # Errors
    /// [`EnvSpecError::UnknownPillars`], [`EnvSpecError::NoSuchMap`] or [`EnvSpecError::Map`].
    pub fn load(map: &MapRef) -> Result<LoadedMap, EnvSpecError> {
        let grid = match map {
            MapRef::Pillars(n) => pillar_map(*n).ok_or(EnvSpecError::UnknownPillars(*n))?,
            MapRef::Path(p) => {
                if !Path::new(p).exists() {
                    return Err(EnvSpecError::NoSuchMap(p.clone()));
                }
                load_ros_map(Path::new(p))?.grid
            }
        };
        Ok(LoadedMap {
            label: map_label(map),
            source: map.clone(),
            grid,
        })
    }

    /// The static layer (distance field, inflation) shared by every environment on this map.
    pub fn layer(&self) -> Arc<StaticLayer> {
        Arc::new(StaticLayer::new(self.grid.clone()))
    }
}

/// The paper's corner layout scaled to a map's extent: four starts and four goals 1 m inside the
/// corners of its bounding box (start yaws as the paper's), obstacles drawn over the box minus a
/// 1 m border, the paper's obstacle template otherwise; coordinates rounded to the micrometre.
/// On the 25 m floor the starts and obstacle ranges are the paper's.
///
/// # Errors
/// [`EnvSpecError::NoScenario`] when the map is smaller than 4 m x 4 m.
pub fn derived_scenario(map: &LoadedMap) -> Result<Scenario, EnvSpecError> {
    const INSET_M: f64 = 1.0;
    let g = &map.grid.geom;
    let ext = g.extent_m();
    if ext.x < 4.0 * INSET_M || ext.y < 4.0 * INSET_M {
        return Err(EnvSpecError::NoScenario {
            label: map.label.clone(),
            width_m: ext.x,
            height_m: ext.y,
        });
    }
    // Rounded to the micrometre: the float32 resolution makes 250 cells 25.0000004 m.
    let um = |v: f64| (v * 1e6).round() / 1e6;
    let (x0, y0) = (um(g.origin.x + INSET_M), um(g.origin.y + INSET_M));
    let (x1, y1) = (
        um(g.origin.x + ext.x - INSET_M),
        um(g.origin.y + ext.y - INSET_M),
    );
    Ok(Scenario {
        name: format!("derived_{}", map.label),
        map: map.source.clone(),
        start_candidates: vec![
            [x0, y0, -0.75],
            [x0, y1, -0.75],
            [x1, y0, 2.25],
            [x1, y1, 2.25],
        ],
        goal_candidates: vec![[x0, y0], [x0, y1], [x1, y0], [x1, y1]],
        min_path_length_ratio: 1.0,
        obstacles: ObstacleSpec {
            x: [x0, x1],
            y: [y0, y1],
            ..ObstacleSpec::paper()
        },
    })
}

/// What an environment runs on, as the user gave it. [`EnvSpec::resolve`] turns it into a
/// [`ResolvedEnv`] once; nothing downstream parses names again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvSpec {
    /// The map; `None`: the scenario file's map, else 16 pillars.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapRef>,
    /// A scenario TOML; `None`: the paper's scenario of the map (see the module docs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<PathBuf>,
    /// Global planner (default dijkstra).
    pub global: GlobalPlannerKind,
    /// Local planner (default dwa).
    pub local: LocalPlannerKind,
    /// Fidelity preset (default original).
    #[serde(default)]
    pub preset: Preset,
    /// Random source (default chacha).
    #[serde(default)]
    pub rng: RngSource,
    /// A scenario set (from `replan scenarios`): episode seed s starts from the set's entry of s
    /// instead of the sampler; the set's `map` is the map unless one is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_set: Option<PathBuf>,
}

/// The built-in defaults of every environment setting: the paper's planners
/// ([`GlobalPlannerKind::default`], [`LocalPlannerKind::default`]), the `original` preset, the
/// ChaCha random source, and no map (16 pillars, or the scenario file's map).
impl Default for EnvSpec {
    fn default() -> Self {
        Self {
            map: None,
            scenario: None,
            global: GlobalPlannerKind::default(),
            local: LocalPlannerKind::default(),
            preset: Preset::default(),
            rng: RngSource::default(),
            scenario_set: None,
        }
    }
}

/// One layer of environment settings, every field optional and typed: what a command line,
/// a Python call or a file gives. Layers stack with [`EnvLayer::over`] (the upper layer's given
/// fields win) and [`EnvLayer::finish`] fills what no layer gave from [`EnvSpec::default`], the
/// one place the defaults are written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvLayer {
    /// `map`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapRef>,
    /// `scenario`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<PathBuf>,
    /// `global`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub global: Option<GlobalPlannerKind>,
    /// `local`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local: Option<LocalPlannerKind>,
    /// `preset`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// `rng`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rng: Option<RngSource>,
    /// `scenario_set`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_set: Option<PathBuf>,
}

/// Environment settings as text (a command line's or a Python call's), `None` where not given.
#[derive(Debug, Clone, Copy, Default)]
pub struct EnvText<'a> {
    /// `map`: a pillar count or a ROS map YAML path (one map).
    pub map: Option<&'a str>,
    /// `global`: dijkstra, prm or rrt-star.
    pub global: Option<&'a str>,
    /// `local`: dwa or mpc.
    pub local: Option<&'a str>,
    /// `preset`: original or fixed.
    pub preset: Option<&'a str>,
    /// `rng`: chacha or numpy.
    pub rng: Option<&'a str>,
}

impl EnvLayer {
    /// The given fields of `self`, the others of `lower`.
    pub fn over(self, lower: EnvLayer) -> EnvLayer {
        EnvLayer {
            map: self.map.or(lower.map),
            scenario: self.scenario.or(lower.scenario),
            global: self.global.or(lower.global),
            local: self.local.or(lower.local),
            preset: self.preset.or(lower.preset),
            rng: self.rng.or(lower.rng),
            scenario_set: self.scenario_set.or(lower.scenario_set),
        }
    }

    /// The spec: the given fields, the rest [`EnvSpec::default`]'s.
    pub fn finish(self) -> EnvSpec {
        let d = EnvSpec::default();
        EnvSpec {
            map: self.map.or(d.map),
            scenario: self.scenario.or(d.scenario),
            global: self.global.unwrap_or(d.global),
            local: self.local.unwrap_or(d.local),
            preset: self.preset.unwrap_or(d.preset),
            rng: self.rng.unwrap_or(d.rng),
            scenario_set: self.scenario_set.or(d.scenario_set),
        }
    }

    /// The typed layer of text settings (files are given as paths, not parsed here).
    ///
    /// # Errors
    /// The first value that does not parse, naming its setting.
    pub fn parse(text: EnvText<'_>) -> Result<EnvLayer, SettingError> {
        fn typed<T: FromStr>(
            setting: &'static str,
            v: Option<&str>,
        ) -> Result<Option<T>, SettingError>
        where
            T::Err: fmt::Display,
        {
            v.map(|v| {
                v.parse::<T>()
                    .map_err(|e| SettingError::bare(setting, e.to_string()))
            })
            .transpose()
        }
        if let Some(m) = text.map.filter(|m| m.contains(',')) {
            return Err(SettingError::new("map", m, "expected one map"));
        }
        Ok(EnvLayer {
            map: text.map.map(map_ref_from_arg),
            global: typed("global", text.global)?,
            local: typed("local", text.local)?,
            preset: typed("preset", text.preset)?,
            rng: typed("rng", text.rng)?,
            ..EnvLayer::default()
        })
    }
}

impl EnvSpec {
    /// The spec of a map with the default planners, preset and scenario.
    pub fn on_map(map: MapRef) -> Self {
        Self {
            map: Some(map),
            ..Self::default()
        }
    }

    /// The spec with its relative map and scenario paths joined to `base` (e.g. the folder of
    /// the experiment file that names them).
    pub fn relative_to(&self, base: &Path) -> EnvSpec {
        let mut s = self.clone();
        if let Some(MapRef::Path(p)) = &s.map {
            s.map = Some(MapRef::Path(base.join(p).to_string_lossy().into_owned()));
        }
        if let Some(f) = &s.scenario {
            s.scenario = Some(base.join(f));
        }
        if let Some(f) = &s.scenario_set {
            s.scenario_set = Some(base.join(f));
        }
        s
    }

    /// The map this spec runs on, without loading anything but the scenario file: the given
    /// map, else the scenario file's (relative to the file's folder), else 16 pillars.
    ///
    /// # Errors
    /// The scenario file's errors and [`EnvSpecError::MapContradiction`].
    pub fn map_ref(&self) -> Result<MapRef, EnvSpecError> {
        Ok(self.map_and_scenario_file()?.0)
    }

    fn map_and_scenario_file(&self) -> Result<(MapRef, Option<Scenario>), EnvSpecError> {
        Ok(self.map_scenario_and_set()?.0)
    }

    /// The map (see [`EnvSpec::map_ref`]), the scenario file and the scenario set, loaded.
    #[allow(clippy::type_complexity)] // private, one caller per use
    fn map_scenario_and_set(
        &self,
    ) -> Result<((MapRef, Option<Scenario>), Option<ScenarioSet>), EnvSpecError> {
        let (given, set) = match &self.scenario_set {
            None => (self.map.clone(), None),
            Some(file) => {
                let set = ScenarioSet::from_toml_file(file)?;
                let of_set = of_file(&set.map, file);
                let map = check_same(self.map.as_ref(), "⟨map⟩", of_set, &set.map, file)?;
                (Some(map), Some(set))
            }
        };
        let Some(file) = &self.scenario else {
            let map = given.unwrap_or(MapRef::Pillars(DEFAULT_PILLARS));
            return Ok(((map, None), set));
        };
        let sc = Scenario::from_toml_file(file)?;
        let given_by = match &self.scenario_set {
            Some(set) => format!("map of scenario set {}:", set.display()),
            None => "⟨map⟩".to_owned(),
        };
        let map = check_same(
            given.as_ref(),
            &given_by,
            of_file(&sc.map, file),
            &sc.map,
            file,
        )?;
        Ok(((map, Some(sc)), set))
    }

    /// Loads the map and the scenario and builds the environment configuration.
    ///
    /// # Errors
    /// [`EnvSpecError`] naming the map, the scenario file or the field at fault.
    pub fn resolve(&self) -> Result<ResolvedEnv, EnvSpecError> {
        let ((map_ref, file), set) = self.map_scenario_and_set()?;
        let map = LoadedMap::load(&map_ref)?;
        let mut scenario = match file {
            Some(sc) => sc,
            None => match map_ref {
                MapRef::Pillars(n) => Scenario::builtin_for_pillars(n)
                    .or_else(|| Scenario::builtin_for_pillars(DEFAULT_PILLARS))
                    .ok_or(EnvSpecError::UnknownPillars(n))?,
                MapRef::Path(_) => derived_scenario(&map)?,
            },
        };
        scenario.map = map.source.clone();
        check_inside(&scenario, &map)?;
        let layer = map.layer();
        match (&set, &self.scenario_set) {
            (Some(set), Some(file)) => set.check_map(
                file,
                &MapBounds::of(&map.grid, &map.label),
                &map_fingerprint(&map.grid),
            )?,
            _ => self.check_reachable(&scenario, &map.label, &layer)?,
        }
        let config = EnvConfig {
            global: self.global,
            local: self.local,
            fidelity: self.preset.fidelity(),
            rng: self.rng,
            scenario_set: set.map(Arc::new),
            ..EnvConfig::default()
        };
        Ok(ResolvedEnv {
            label: map.label.clone(),
            layer,
            map,
            scenario,
            config,
            spec: self.clone(),
        })
    }
}

impl EnvSpec {
    /// Refuses a scenario whose every draw would be rejected because no goal candidate is
    /// connected to any start candidate on the static inflated map: the feasibility loop would
    /// otherwise spend all its draws (minutes on a large map) to find that out. Skipped for
    /// PRM and RRT* with a zero minimum path length, the one case in which a draw is accepted
    /// without a Dijkstra path.
    fn check_reachable(
        &self,
        sc: &Scenario,
        label: &str,
        layer: &StaticLayer,
    ) -> Result<(), EnvSpecError> {
        if self.global != GlobalPlannerKind::Dijkstra && sc.min_path_length_ratio <= 0.0 {
            return Ok(());
        }
        let regions = nav_global::Regions::of(&layer.inflated);
        let any = sc.start_candidates.iter().any(|s| {
            sc.goal_candidates
                .iter()
                .any(|g| regions.connected(Vec2::new(s[0], s[1]), Vec2::new(g[0], g[1])))
        });
        if any {
            return Ok(());
        }
        Err(EnvSpecError::Unreachable {
            scenario: sc.name.clone(),
            label: label.to_owned(),
            starts: sc.start_candidates.len(),
            goals: sc.goal_candidates.len(),
        })
    }

    /// [`EnvSpec::resolve`] with the error about the setting that gave the map: `scenario`
    /// (with the file) when a scenario file is given, else `map`.
    ///
    /// # Errors
    /// As [`EnvSpec::resolve`], naming the setting.
    pub fn resolve_named(&self) -> Result<ResolvedEnv, SettingError> {
        self.resolve()
            .map_err(|e| match (&self.map, &self.scenario) {
                (_, Some(f)) => SettingError::new("scenario", f.display(), e.to_string()),
                (Some(m), None) => SettingError::new("map", map_text(m), e.to_string()),
                (None, None) => SettingError::bare("map", e.to_string()),
            })
    }
}

/// A map as its `map` setting is written (`16`, or the YAML path).
pub fn map_text(m: &MapRef) -> String {
    match m {
        MapRef::Pillars(n) => n.to_string(),
        MapRef::Path(p) => p.clone(),
    }
}

/// Loads the map of a `map` setting (`16`, or a YAML path).
///
/// # Errors
/// The map does not load, naming the setting.
pub fn load_map_setting(arg: &str) -> Result<LoadedMap, SettingError> {
    LoadedMap::load(&map_ref_from_arg(arg))
        .map_err(|e| SettingError::new("map", arg, e.to_string()))
}

/// An [`EnvSpec`] with everything loaded: build environments from it.
#[derive(Clone)]
pub struct ResolvedEnv {
    /// Map label in tables.
    pub label: String,
    /// The loaded map.
    pub map: LoadedMap,
    /// Its static layer, shared by every environment.
    pub layer: Arc<StaticLayer>,
    /// The scenario (its `map` is the loaded map).
    pub scenario: Scenario,
    /// The environment configuration.
    pub config: EnvConfig,
    /// The spec it was resolved from.
    pub spec: EnvSpec,
}

impl ResolvedEnv {
    /// The seeds of the scenario set, in its order (`None` without a set).
    pub fn set_seeds(&self) -> Option<Vec<u64>> {
        self.config.scenario_set.as_ref().map(|s| s.seeds())
    }

    /// A fresh environment.
    ///
    /// # Errors
    /// When the scenario does not fit the environment (see [`ReplanEnv::new`]).
    pub fn build(&self) -> Result<ReplanEnv, EnvError> {
        ReplanEnv::new(self.config.clone(), &self.scenario, self.layer.clone())
    }
}

impl fmt::Debug for ResolvedEnv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ResolvedEnv")
            .field("label", &self.label)
            .field("scenario", &self.scenario.name)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

/// A map as a file names it, with a relative path joined to the file's folder.
fn of_file(map: &MapRef, file: &Path) -> MapRef {
    let dir = file.parent().unwrap_or(Path::new(""));
    match map {
        MapRef::Pillars(n) => MapRef::Pillars(*n),
        m @ MapRef::Path(_) => MapRef::Path(
            m.resolve(dir)
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned(),
        ),
    }
}

/// The given map if it is the file's, the file's map when none is given, else a contradiction.
fn check_same(
    given: Option<&MapRef>,
    given_by: &str,
    of_file: MapRef,
    written: &MapRef,
    file: &Path,
) -> Result<MapRef, EnvSpecError> {
    match given {
        None => Ok(of_file),
        Some(given) if same_map(given, &of_file) => Ok(given.clone()),
        Some(given) => Err(EnvSpecError::MapContradiction {
            given_by: given_by.to_owned(),
            given: map_text(given),
            file: map_text(written),
            scenario: file.to_path_buf(),
        }),
    }
}

/// Same pillar count, or paths naming the same file.
fn same_map(a: &MapRef, b: &MapRef) -> bool {
    match (a, b) {
        (MapRef::Pillars(x), MapRef::Pillars(y)) => x == y,
        (MapRef::Path(x), MapRef::Path(y)) => {
            let canon = |p: &str| std::fs::canonicalize(p).unwrap_or_else(|_| PathBuf::from(p));
            canon(x) == canon(y)
        }
        _ => false,
    }
}

fn check_inside(sc: &Scenario, map: &LoadedMap) -> Result<(), EnvSpecError> {
    let g = &map.grid.geom;
    let ext = g.extent_m();
    let (x0, y0) = (g.origin.x, g.origin.y);
    let (x1, y1) = (x0 + ext.x, y0 + ext.y);
    let points = sc
        .start_candidates
        .iter()
        .enumerate()
        .map(|(k, p)| (format!("start_candidates[{k}]"), [p[0], p[1]]))
        .chain(
            sc.goal_candidates
                .iter()
                .enumerate()
                .map(|(k, p)| (format!("goal_candidates[{k}]"), *p)),
        );
    for (field, [x, y]) in points {
        if !(x >= x0 && x <= x1 && y >= y0 && y <= y1) {
            return Err(EnvSpecError::OutsideMap {
                scenario: sc.name.clone(),
                field,
                value: [x, y],
                label: map.label.clone(),
                x0,
                x1,
                y0,
                y1,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    const NINE: &str = "name = \"n\"\nmap = 9\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[24.0, 24.0]]\n";

    #[test]
    fn defaults_resolve_to_the_paper_setup() {
        let r = EnvSpec::default().resolve().unwrap();
        assert_eq!(r.label, "16");
        assert_eq!(r.scenario, {
            let mut s = Scenario::builtin_for_pillars(16).unwrap();
            s.map = MapRef::Pillars(16);
            s
        });
        assert_eq!(r.config, EnvConfig::default());
        for (n, name) in [
            (4, "sixteen_pillar"),
            (9, "nine_pillar"),
            (32, "sixteen_pillar"),
        ] {
            let r = EnvSpec::on_map(MapRef::Pillars(n)).resolve().unwrap();
            assert_eq!(
                (r.scenario.name.as_str(), &r.scenario.map),
                (name, &MapRef::Pillars(n))
            );
        }
        let e = EnvSpec::on_map(MapRef::Pillars(7)).resolve().unwrap_err();
        assert!(
            e.to_string().contains("no built-in map with 7 pillars"),
            "{e}"
        );
    }

    #[test]
    fn scenario_file_map_is_used_unless_a_map_is_given_and_a_contradiction_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let f = write(dir.path(), "nine.toml", NINE);
        let spec = EnvSpec {
            scenario: Some(f.clone()),
            ..EnvSpec::default()
        };
        let r = spec.resolve().unwrap();
        assert_eq!((r.label.as_str(), r.scenario.name.as_str()), ("9", "n"));
        let same = EnvSpec {
            map: Some(MapRef::Pillars(9)),
            ..spec.clone()
        };
        assert_eq!(same.resolve().unwrap().label, "9");
        let other = EnvSpec {
            map: Some(MapRef::Pillars(16)),
            ..spec
        };
        let e = other.resolve().unwrap_err().to_string();
        assert!(
            e.contains("⟨map⟩ 16 contradicts map = 9") && e.contains("nine.toml"),
            "{e}"
        );
    }

    #[test]
    fn a_goal_outside_the_map_is_an_error_naming_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let f = write(
            dir.path(),
            "out.toml",
            &NINE.replace("[[24.0, 24.0]]", "[[1.0, 1.0], [30.0, 2.0]]"),
        );
        let e = EnvSpec {
            scenario: Some(f),
            ..EnvSpec::default()
        }
        .resolve()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("goal_candidates[1] = [30.0, 2.0] lies outside map 9"),
            "{e}"
        );
    }

    #[test]
    fn a_yaml_map_gets_a_scenario_derived_from_its_size() {
        let dir = tempfile::tempdir().unwrap();
        let grid = pillar_map(16).unwrap();
        nav_world::save_ros_map(&grid, dir.path(), "map").unwrap();
        let yaml = dir.path().join("map.yaml");
        let spec = EnvSpec::on_map(MapRef::Path(yaml.to_string_lossy().into_owned()));
        let r = spec.resolve().unwrap();
        let paper = Scenario::builtin_for_pillars(16).unwrap();
        assert_eq!(r.scenario.start_candidates, paper.start_candidates);
        assert_eq!(r.scenario.obstacles, paper.obstacles);
        assert_eq!(r.scenario.goal_candidates[3], [24.0, 24.0]);
        let mut env = r.build().unwrap();
        env.try_reset(0).unwrap();
        // A map too small for corners 1 m inside.
        let tiny = OccupancyGrid::new_free(nav_world::GridGeometry {
            width: 30,
            height: 30,
            ..nav_world::GridGeometry::floor_25m()
        });
        nav_world::save_ros_map(&tiny, dir.path(), "tiny").unwrap();
        let e = EnvSpec::on_map(MapRef::Path(
            dir.path().join("tiny.yaml").to_string_lossy().into_owned(),
        ))
        .resolve()
        .unwrap_err()
        .to_string();
        assert!(e.contains("3.0 m x 3.0 m") && e.contains("scenario"), "{e}");
    }

    #[test]
    fn names_parse_and_the_spec_round_trips_through_toml() {
        assert_eq!("fixed".parse::<Preset>().unwrap(), Preset::Fixed);
        assert!("paper".parse::<Preset>().is_err());
        assert_eq!(map_ref_from_arg("25"), MapRef::Pillars(25));
        assert_eq!(map_label(&map_ref_from_arg("a/office/map.yaml")), "office");
        assert_eq!(map_label(&map_ref_from_arg("a/floor.yaml")), "floor");
        let spec = EnvSpec {
            map: Some(MapRef::Pillars(9)),
            global: GlobalPlannerKind::RrtStar,
            preset: Preset::Fixed,
            ..EnvSpec::default()
        };
        let text = toml::to_string(&spec).unwrap();
        assert!(
            text.contains("preset = \"fixed\"") && text.contains("rng = \"chacha\""),
            "{text}"
        );
        assert_eq!(toml::from_str::<EnvSpec>(&text).unwrap(), spec);
        let rel = EnvSpec {
            map: Some(MapRef::Path("m/map.yaml".into())),
            scenario: Some("s.toml".into()),
            ..EnvSpec::default()
        }
        .relative_to(Path::new("/exp"));
        assert_eq!(rel.map, Some(MapRef::Path("/exp/m/map.yaml".into())));
        assert_eq!(rel.scenario, Some(PathBuf::from("/exp/s.toml")));
        let e = EnvSpec::on_map(MapRef::Path("nope.yaml".into()))
            .resolve()
            .unwrap_err()
            .to_string();
        assert!(e.contains("nope.yaml: not a pillar count"), "{e}");
    }
}
