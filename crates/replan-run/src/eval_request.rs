//! An evaluation as a front end asks for it: every setting optional and typed, resolved once
//! into an [`EvalJob`] (given < the scenario set's < built-in default), each value's source
//! recorded in [`Settings`] (the `[settings]` table of `config.resolved.toml`).

use std::path::{Path, PathBuf};

use nav_agents::{MapRef, ScenarioSet};
use replan_pomdp::{EnvLayer, EnvSpec, SettingError, map_label, map_ref_from_arg};

use crate::eval_job::EvalJob;
use crate::job::JobError;
use crate::rows::strategy_rows;
use crate::settings::{Settings, Source};

pub use replan_eval::DEFAULT_EPISODES;
/// The strategies of an evaluation when none are given: the paper's Table I rules.
pub const DEFAULT_STRATEGY: &str = "all";

/// What the user asked for; `None`: not given.
#[derive(Debug, Clone, Default)]
pub struct EvalRequest {
    /// Maps as written (pillar counts or ROS map YAML paths), in table order; `None`: the
    /// scenario set's or scenario file's map, else the default.
    pub maps: Option<Vec<String>>,
    /// Planners, preset, random source, scenario file and scenario set (its `map` unused:
    /// see `maps`).
    pub env: EnvLayer,
    /// A strategy list (`all`, names, `oracle...`, `dqn`).
    pub strategy: Option<String>,
    /// The model of `dqn`.
    pub model: Option<PathBuf>,
    /// Episodes per cell.
    pub episodes: Option<u64>,
    /// First episode seed.
    pub seed: Option<u64>,
    /// Also measure the replanning itself.
    pub replan_metrics: bool,
}

/// A scenario set file: the set, and the file as the source of what it gives.
fn load_set(path: Option<&Path>) -> Result<Option<(ScenarioSet, PathBuf)>, JobError> {
    let Some(path) = path else { return Ok(None) };
    let set = ScenarioSet::from_toml_file(path).map_err(|e| JobError::Input(e.to_string()))?;
    Ok(Some((set, path.to_path_buf())))
}

impl EvalRequest {
    /// The job, with every setting recorded in `settings`.
    ///
    /// # Errors
    /// A setting that does not parse or contradicts another, naming it.
    pub fn job(&self, settings: &mut Settings) -> Result<EvalJob, JobError> {
        let set = load_set(self.env.scenario_set.as_deref())?;
        let strategy = settings.pick(
            "strategy",
            self.strategy.clone(),
            None,
            DEFAULT_STRATEGY.to_owned(),
        );
        let strategies = strategy_rows(&strategy, self.model.as_deref())?;
        let set_rng = set.as_ref().map(|(s, f)| (s.rng.clone(), f));
        let rng = match (self.env.rng, set_rng) {
            (Some(r), _) => Some(r),
            (None, Some((name, _))) => Some(
                name.parse()
                    .map_err(|e| SettingError::bare("scenario_set", format!("rng: {e}")))?,
            ),
            (None, None) => None,
        };
        let mut base = EnvLayer {
            rng,
            ..self.env.clone()
        }
        .finish();
        settings.record_env(&self.env, set.as_ref().map(|(_, f)| f.as_path()), &base);
        let set_seeds = set.as_ref().map(|(s, f)| (s.seeds(), f.clone()));
        let episodes = settings.pick(
            "episodes",
            self.episodes,
            set_seeds.as_ref().map(|(s, f)| (s.len() as u64, f.clone())),
            DEFAULT_EPISODES,
        );
        let seed = settings.pick(
            "seed",
            self.seed,
            set_seeds
                .as_ref()
                .and_then(|(s, f)| s.first().map(|&x| (x, f.clone()))),
            0,
        );
        base.scenario_set = None;
        let envs = self.envs(&base, settings)?;
        if let Some(f) = &self.env.scenario {
            settings.record("scenario", f, Source::Flag);
        }
        if let Some(f) = &self.env.scenario_set {
            settings.record("scenario_set", f, Source::Flag);
        }
        if self.replan_metrics {
            settings.record("replan_metrics", &true, Source::Flag);
        }
        Ok(EvalJob {
            envs,
            strategies,
            seed,
            episodes,
            replan_metrics: self.replan_metrics,
        })
    }

    /// One environment per map given (each once), else the one of the scenario set or file.
    fn envs(&self, base: &EnvSpec, settings: &mut Settings) -> Result<Vec<EnvSpec>, JobError> {
        if let Some(list) = &self.maps {
            let maps: Vec<&str> = list
                .iter()
                .map(|s| s.trim())
                .filter(|s| !s.is_empty())
                .collect();
            for (i, m) in maps.iter().enumerate() {
                if maps[..i].contains(m) {
                    return Err(SettingError::new(
                        "map",
                        list.join(","),
                        format!("{m} listed twice"),
                    )
                    .into());
                }
            }
            settings.record("map", &maps, Source::Flag);
            return Ok(maps
                .iter()
                .map(|m| EnvSpec {
                    map: Some(map_ref_from_arg(m)),
                    ..base.clone()
                })
                .collect());
        }
        let spec = EnvSpec {
            scenario_set: self.env.scenario_set.clone(),
            ..base.clone()
        };
        let map: MapRef = spec.map_ref().map_err(|e| {
            let setting = if self.env.scenario_set.is_some() {
                "scenario_set"
            } else {
                "scenario"
            };
            SettingError::bare(setting, e.to_string())
        })?;
        let from = match (&self.env.scenario_set, &self.env.scenario) {
            (Some(f), _) | (None, Some(f)) => Source::File(f.clone()),
            (None, None) => Source::Default,
        };
        settings.record("map", &[map_label(&map)], from);
        Ok(vec![spec])
    }
}

/// The folder of a generated name: `runs/<name>`, or `runs/<name>-2`, `-3` ... if taken.
pub fn default_out(name: &str) -> PathBuf {
    let base = PathBuf::from("runs").join(name);
    if !base.exists() {
        return base;
    }
    (2..)
        .map(|k| PathBuf::from("runs").join(format!("{name}-{k}")))
        .find(|p| !p.exists())
        .unwrap_or(base)
}

impl EvalJob {
    /// The default results folder: `runs/eval-MAPS-GLOBAL-LOCAL-sSEED-nEPISODES`.
    ///
    /// # Errors
    /// A scenario file that does not read.
    pub fn default_out(&self) -> Result<PathBuf, JobError> {
        let labels = self
            .envs
            .iter()
            .map(|e| e.map_ref().map(|m| map_label(&m)))
            .collect::<Result<Vec<String>, _>>()
            .map_err(|e| SettingError::bare("scenario", e.to_string()))?;
        let (g, l) = (self.envs[0].global, self.envs[0].local);
        Ok(default_out(&format!(
            "eval-{}-{g}-{l}-s{}-n{}",
            labels.join("_"),
            self.seed,
            self.episodes
        )))
    }
}

/// The environment of a one-map job (counterfactual, dataset ...): `given` over the defaults,
/// the scenario file giving the map when none is given; planners, preset, random source, map
/// and scenario recorded in `settings`.
///
/// # Errors
/// A scenario file that does not read or contradicts the map.
pub fn single_env(given: &EnvLayer, settings: &mut Settings) -> Result<EnvSpec, JobError> {
    let spec = given.clone().finish();
    settings.record_env(given, None, &spec);
    let map = spec
        .map_ref()
        .map_err(|e| SettingError::bare("scenario", e.to_string()))?;
    let from = match (&given.map, &given.scenario) {
        (Some(_), _) => Source::Flag,
        (None, Some(f)) => Source::File(f.clone()),
        (None, None) => Source::Default,
    };
    settings.record("map", &map_label(&map), from);
    if let Some(f) = &given.scenario {
        settings.record("scenario", f, Source::Flag);
    }
    Ok(spec)
}
