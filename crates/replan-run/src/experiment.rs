//! The experiment file: a TOML declaration of maps x planner pairs x strategies x seeds, and its
//! expansion into a deterministic job list (training jobs first, then evaluation jobs).
//!
//! ```toml
//! name = "table2"                      # required; used in messages only
//! maps = [16, "maps/office.yaml"]       # pillar counts (4, 9, 16, 25, 32) or ROS map YAML paths
//! planners = [["dijkstra", "dwa"], ["prm", "dwa"]]   # [global, local]; default [["dijkstra", "dwa"]]
//! strategies = [
//!     "stuck-based", "time-based",                     # rule strategies (or "all" = the five rules)
//!     "nav2-rate:hz=2", { strategy = "nav2-path-expiring", seconds = 5.0 },   # Nav2 triggers
//!     "bt:trees/my_tree.xml",                          # a Nav2 behaviour tree (relative to this file)
//!     { model = "${SHARED}/when2replan/trained_model/DijkstraxDWA/16pillar.zip" },
//!     { train = { seeds = [0], timesteps = 100000, replay = "per-q" }, label = "dqn" },
//!     { imitate = { teacher = "lookahead:belief=tracked:continue=time-based", seeds = [0, 1], iterations = 6 }, label = "dagger" },
//! ]
//! episodes = 100                       # evaluation episodes per cell (default 100)
//! seed0 = 0                            # first evaluation seed (default 0): seeds seed0 .. seed0+episodes-1
//! preset = "original"                  # fidelity preset: original (default) or fixed
//! rng = "chacha"                        # episode random source: chacha (default) or numpy
//! ```
//!
//! Relative paths (maps, models) are relative to the folder of the experiment file. A model path
//! may contain `${SHARED}`, replaced by the shared data folder given to [`Experiment::resolve_path`]
//! (the CLI's `--shared DIR` or the `REPLAN_SHARED` variable), and `${MAP}`, replaced by each
//! map's label (the pillar count or the YAML's stem), so one entry can take a model per map:
//! `{ model = "${SHARED}/when2replan/trained_model/DijkstraxDWA/${MAP}pillar.zip" }`.
//!
//! A `train` entry trains one DQN per (map, planner pair, training seed) and evaluates it; its
//! fields, all optional: `seeds` (default `[0]`), `timesteps` (env transitions, default 100 000),
//! `replay` (`per-q` default, `per-td`, `uniform`), `buffer` (replay capacity in transitions,
//! default 100 000), `envs` (parallel environments, default 20) and `dqn`, a table of further
//! `DqnConfig` fields passed to the trainer as is (e.g. `dqn = { learning_starts = 1000 }`).
//! Its default label is `dqn` for `per-q` and `dqn-<replay>` otherwise; with several training
//! seeds each seed is its own row, labelled `<label>-t<seed>`, and `replan table` aggregates them
//! into one row `<label>` ([`Experiment::seed_groups`]). A `model` entry's default label is
//! `dqn`. Labels must be unique, a seed group's `<label>` included. A `model` or `train` entry may
//! set its own `episodes` (e.g. 500 per trained model beside 1000 per rule); its seeds start at
//! `seed0` as well, so they pair with the rules' first episodes. `--episodes` overrides every
//! cell, these too.
//!
//! An `imitate` entry distils a teacher into a student by DAgger (`replan imitate`,
//! `replan_imitate`) per (map, planner pair, run seed) and evaluates the student as a DQN
//! model; its imitation jobs run before the evaluations that use their models, exactly like
//! training jobs (same shard, skipped when done, through the training cache), and a killed one
//! resumes from its last whole iteration ([`crate::sweep`]). Its fields: `teacher` (required:
//! `oracle[:continue=P]`, a lookahead such as `lookahead:belief=tracked`, a rule or a Nav2
//! trigger; not a DQN), `seeds` (default `[0]`; each is the run's `seed`, so `seed` itself is
//! not accepted) and any further `ImitateConfig` field with the crate's defaults
//! (`iterations` 6, `episodes_per_iteration` 40, `beta` 0.5, `loss` `ce` or `regret` (needs an
//! oracle or lookahead teacher), `history` 3, `net_arch` [128, 128], `learning_rate`,
//! `batch_size`, `epochs`, `validation`, `select_episodes` 0). Beside `imitate`, the entry takes `label` (default
//! `imitate`) and `episodes`, as a `train` entry; several seeds are rows `<label>-t<seed>`
//! that `replan table` aggregates into one row `<label>`, training seeds as a table dimension.
//! Every field is checked when the file is loaded (ranges, an unknown key, the teacher's name),
//! in one line naming the file and the field, e.g. `exp.toml: strategies[2].imitate.iterations:
//! expected 1 to 1000`.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use nav_agents::MapRef;
use nav_global::GlobalPlannerKind;
use nav_local::LocalPlannerKind;
use nav_world::PILLAR_COUNTS;
use replan_pomdp::{EnvSpec, Preset, RngSource, map_label};
use replan_strategies::RULE_STRATEGIES;

use replan_eval::SeedGroup;
use replan_imitate::ImitateConfig;

/// Errors of experiment files. Every message names the file and the field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// The file cannot be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The experiment file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or schema error (unknown field, wrong type, missing field).
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The experiment file.
        path: PathBuf,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column of the offending text.
        column: usize,
        /// What is wrong (names the field) and the offending line.
        message: String,
    },
    /// The file parses but a value is not allowed.
    #[error("{}: {field}: {problem}", path.display())]
    Invalid {
        /// The experiment file.
        path: PathBuf,
        /// The field, e.g. `strategies[2].train.replay`.
        field: String,
        /// What is wrong and what was expected.
        problem: String,
    },
}

/// Most parallel environments of one training.
pub const MAX_ENVS: usize = 1024;
/// Most transitions of one training.
pub const MAX_TIMESTEPS: u64 = 1_000_000_000;
/// Most evaluation episodes per cell.
pub const MAX_CELL_EPISODES: u64 = 1_000_000;

/// `Result` with [`ExperimentError`].
pub type ExperimentResult<T> = std::result::Result<T, ExperimentError>;

/// A map of an experiment: a built-in pillar map or a ROS map YAML path (as written).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum MapSpec {
    /// A built-in pillar map with this many pillars.
    Pillars(u32),
    /// A ROS map_server YAML, relative to the experiment file's folder unless absolute.
    Path(String),
}

impl MapSpec {
    /// The map's label in tables: the pillar count, or the YAML's stem (its folder's name when
    /// the file is called `map.yaml`), as `replan eval --map` labels it.
    pub fn label(&self) -> String {
        map_label(&self.to_map_ref())
    }

    /// The map as a scenario and an [`EnvSpec`] name it (path as written).
    pub fn to_map_ref(&self) -> MapRef {
        match self {
            MapSpec::Pillars(n) => MapRef::Pillars(*n),
            MapSpec::Path(p) => MapRef::Path(p.clone()),
        }
    }
}

impl<'de> Deserialize<'de> for MapSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = MapSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a pillar count ({PILLAR_COUNTS:?}) or a ROS map YAML path"
                )
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<MapSpec, E> {
                u32::try_from(v)
                    .map(MapSpec::Pillars)
                    .map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<MapSpec, E> {
                u32::try_from(v)
                    .map(MapSpec::Pillars)
                    .map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MapSpec, E> {
                Ok(MapSpec::Path(v.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}

/// Replay buffer of a training entry (the trainer's `ReplayKind`, named like the CLI).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Replay {
    /// Prioritized replay with the Q-value-difference priority (the paper's; default).
    #[default]
    PerQ,
    /// Prioritized replay with the TD-error priority (Table III "w/ PER-TDerror").
    PerTd,
    /// Uniform replay (Table III "w/o PER").
    Uniform,
}

impl Replay {
    /// The CLI name (`per-q`, `per-td`, `uniform`).
    pub fn name(self) -> &'static str {
        match self {
            Replay::PerQ => "per-q",
            Replay::PerTd => "per-td",
            Replay::Uniform => "uniform",
        }
    }
}

/// Training settings of a `train` strategy entry (see the module docs for defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSpec {
    /// Training run seeds; one model per seed (default `[0]`).
    #[serde(default = "default_train_seeds")]
    pub seeds: Vec<u64>,
    /// Env transitions to collect (default 100 000).
    #[serde(default = "default_timesteps")]
    pub timesteps: u64,
    /// Replay buffer (default per-q).
    #[serde(default)]
    pub replay: Replay,
    /// Replay capacity in transitions (default 100 000).
    #[serde(default = "default_buffer")]
    pub buffer: usize,
    /// Parallel environments (default 20).
    #[serde(default = "default_envs")]
    pub envs: usize,
    /// Further `DqnConfig` fields, passed to the trainer as is (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dqn: Option<toml::Table>,
}

fn default_train_seeds() -> Vec<u64> {
    vec![0]
}
fn default_timesteps() -> u64 {
    replan_dqn::DqnConfig::default().total_timesteps
}
fn default_buffer() -> usize {
    replan_dqn::DqnConfig::default().buffer_size
}
fn default_envs() -> usize {
    replan_dqn::DqnConfig::default().n_envs
}
fn default_episodes() -> u64 {
    crate::eval_request::DEFAULT_EPISODES
}
fn default_preset() -> String {
    EnvSpec::default().preset.to_string()
}
fn default_planners() -> Vec<[String; 2]> {
    let d = EnvSpec::default();
    vec![[d.global.to_string(), d.local.to_string()]]
}

/// Stands for the map's label in a model path (see the module doc).
pub const MAP_VAR: &str = "${MAP}";

/// A DQN strategy entry: exactly one of `model` and `train`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DqnEntry {
    /// Row label (default `dqn`, or `dqn-<replay>` for training with per-td / uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// A trained model: our `model.safetensors` or an SB3 zip; may use `${SHARED}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Train a model per (map, planner pair, training seed), then evaluate it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<TrainSpec>,
    /// Evaluation episodes of this entry's rows (default: the experiment's `episodes`). Seeds
    /// start at `seed0` too, so fewer episodes are a prefix of the other rows' seeds and pair
    /// with them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episodes: Option<u64>,
}

impl DqnEntry {
    /// The row label before any per-seed suffix.
    pub fn base_label(&self) -> String {
        if let Some(l) = &self.label {
            return l.clone();
        }
        match &self.train {
            Some(t) if t.replay != Replay::PerQ => format!("dqn-{}", t.replay.name()),
            _ => "dqn".to_owned(),
        }
    }
}

/// Imitation settings of an `imitate` strategy entry: the teacher, one run per seed, and any
/// further `ImitateConfig` field (its `seed` is each of `seeds`). Written as one flat table:
/// `{ teacher = "lookahead:belief=tracked", seeds = [0, 1], iterations = 6, loss = "ce" }`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImitateSpec {
    /// The teacher strategy as written (`oracle`, a lookahead, a rule, a Nav2 trigger).
    pub teacher: String,
    /// Run seeds; one student per seed (default `[0]`).
    pub seeds: Vec<u64>,
    /// DAgger's settings (the crate's defaults for fields not given); `seed` is set per job.
    pub config: ImitateConfig,
}

impl Serialize for ImitateSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let mut t = toml::Table::try_from(&self.config).map_err(S::Error::custom)?;
        t.remove("seed");
        t.insert("teacher".into(), toml::Value::String(self.teacher.clone()));
        let seeds = self
            .seeds
            .iter()
            .map(|&x| i64::try_from(x).map(toml::Value::Integer))
            .collect::<Result<Vec<_>, _>>()
            .map_err(S::Error::custom)?;
        t.insert("seeds".into(), toml::Value::Array(seeds));
        t.serialize(s)
    }
}

impl<'de> Deserialize<'de> for ImitateSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut t = toml::Table::deserialize(d)?;
        let msg = |e: toml::de::Error| e.message().trim().to_owned();
        let teacher = match t.remove("teacher") {
            Some(toml::Value::String(s)) => s,
            Some(_) => {
                return Err(de::Error::custom(
                    "imitate.teacher: expected a strategy string",
                ));
            }
            None => return Err(de::Error::custom("imitate: missing field `teacher`")),
        };
        let seeds = match t.remove("seeds") {
            None => default_train_seeds(),
            Some(v) => Vec::<u64>::deserialize(v)
                .map_err(|e| de::Error::custom(format!("imitate.seeds: {}", msg(e))))?,
        };
        if t.contains_key("seed") {
            return Err(de::Error::custom(
                "imitate.seed: set `seeds` (one run per seed) instead",
            ));
        }
        let config = ImitateConfig::deserialize(toml::Value::Table(t))
            .map_err(|e| de::Error::custom(format!("imitate: {}", msg(e))))?;
        Ok(ImitateSpec {
            teacher,
            seeds,
            config,
        })
    }
}

/// An imitation strategy entry: DAgger distils `imitate.teacher` into a student per (map,
/// planner pair, run seed), which is then evaluated as a DQN model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImitateEntry {
    /// Row label (default `imitate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The imitation settings.
    pub imitate: ImitateSpec,
    /// Evaluation episodes of this entry's rows (default: the experiment's `episodes`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episodes: Option<u64>,
}

impl ImitateEntry {
    /// The row label before any per-seed suffix.
    pub fn base_label(&self) -> String {
        self.label.clone().unwrap_or_else(|| "imitate".to_owned())
    }
}

/// A strategy with parameters in table form: `{ strategy = "nav2-rate", hz = 2.0 }` (see
/// `replan_strategies::StrategySpec`), with an optional row `label`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamEntry {
    /// The strategy, stored in its canonical string form.
    pub strategy: replan_strategies::StrategySpec,
    /// Row label (default: the canonical strategy string).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
}

/// One entry of `strategies`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum StrategySpec {
    /// A strategy string (`time-based`, `nav2-rate:hz=2`, `bt:FILE.xml`), or `all` (the five
    /// rules of Table I).
    Rule(String),
    /// A DQN: a model file or a training specification.
    Dqn(DqnEntry),
    /// A student distilled from a teacher by DAgger, then evaluated.
    Imitate(ImitateEntry),
    /// A strategy with parameters as a table.
    Param(ParamEntry),
}

/// A string entry as a `replan_strategies::StrategySpec` (`None` for `all` and `dqn`).
fn parse_rule(
    name: &str,
) -> Option<Result<replan_strategies::StrategySpec, replan_strategies::SpecError>> {
    (name != "all" && name != "dqn").then(|| name.parse())
}

impl<'de> Deserialize<'de> for StrategySpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = StrategySpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a rule strategy name or a table {model = \"PATH\"}, {train = {...}} or {imitate = {...}}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<StrategySpec, E> {
                Ok(StrategySpec::Rule(v.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<StrategySpec, A::Error> {
                let mut t = toml::Table::deserialize(de::value::MapAccessDeserializer::new(m))?;
                let msg = |e: toml::de::Error| de::Error::custom(e.message().trim().to_owned());
                if t.contains_key("strategy") {
                    let label = match t.remove("label") {
                        None => None,
                        Some(toml::Value::String(l)) => Some(l),
                        Some(_) => return Err(de::Error::custom("label: expected a string")),
                    };
                    let strategy =
                        replan_strategies::StrategySpec::deserialize(toml::Value::Table(t))
                            .map_err(msg)?;
                    return Ok(StrategySpec::Param(ParamEntry { strategy, label }));
                }
                if t.contains_key("imitate") {
                    return ImitateEntry::deserialize(toml::Value::Table(t))
                        .map(StrategySpec::Imitate)
                        .map_err(msg);
                }
                DqnEntry::deserialize(toml::Value::Table(t))
                    .map(StrategySpec::Dqn)
                    .map_err(msg)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<StrategySpec, A::Error> {
                Err(de::Error::invalid_type(de::Unexpected::Seq, &self))
            }
        }
        d.deserialize_any(V)
    }
}

/// An experiment file as written (after [`Experiment::load`], validated). Serialising it gives
/// the resolved copy a sweep keeps in its output folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name of the experiment (messages, default output folder).
    pub name: String,
    /// Maps (pillar counts or ROS map YAML paths).
    pub maps: Vec<MapSpec>,
    /// `[global, local]` planner pairs (default `[["dijkstra", "dwa"]]`).
    #[serde(default = "default_planners")]
    pub planners: Vec<[String; 2]>,
    /// Strategies in row order.
    pub strategies: Vec<StrategySpec>,
    /// Evaluation episodes per cell (default 100).
    #[serde(default = "default_episodes")]
    pub episodes: u64,
    /// First evaluation seed (default 0).
    #[serde(default)]
    pub seed0: u64,
    /// Fidelity preset, `original` (default) or `fixed`.
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Random source of the evaluation episodes, `chacha` (default) or `numpy` (the original's
    /// NumPy streams; training keeps its own ChaCha episode seeds).
    #[serde(default, skip_serializing_if = "RngSource::is_chacha")]
    pub rng: RngSource,
}

/// What an evaluation job runs as its policy.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicySpec {
    /// A rule strategy by name.
    Rule(String),
    /// A model file, as written in the experiment (may contain `${SHARED}`).
    Model(String),
    /// The model of a training or imitation job of the same sweep, by job id.
    Trained(String),
}

/// A training job: one DQN on one map and planner pair with one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainJobSpec {
    /// The environment (map as written in the experiment, planners, preset).
    pub env: EnvSpec,
    /// Training run seed.
    pub seed: u64,
    /// The training settings (its `seeds` list is the entry's, not only this job's seed).
    pub train: TrainSpec,
}

/// An imitation job: one DAgger run on one map and planner pair with one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImitateJobSpec {
    /// The environment (map as written in the experiment, planners, preset).
    pub env: EnvSpec,
    /// Run seed (`ImitateConfig::seed`).
    pub seed: u64,
    /// The entry's settings (its `seeds` list is the entry's, not only this job's seed).
    pub imitate: ImitateSpec,
}

impl ImitateJobSpec {
    /// The run's configuration: the entry's, with this job's seed.
    pub fn config(&self) -> ImitateConfig {
        ImitateConfig {
            seed: self.seed,
            ..self.imitate.config.clone()
        }
    }
}

/// An evaluation job: one (map, planner pair, strategy) cell over the experiment's seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalJobSpec {
    /// The environment (map as written in the experiment, planners, preset, the episodes'
    /// random source).
    pub env: EnvSpec,
    /// Row label in the tables.
    pub strategy: String,
    /// The policy.
    pub policy: PolicySpec,
    /// First episode seed.
    pub seed0: u64,
    /// Episodes (seeds `seed0 .. seed0 + episodes`).
    pub episodes: u64,
}

impl EvalJobSpec {
    /// The episode seeds of the job.
    pub fn seeds(&self) -> Vec<u64> {
        crate::eval_job::seed_range(self.seed0, self.episodes)
    }
}

/// What a job does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// Train a model into the job folder (`model.safetensors`).
    Train(TrainJobSpec),
    /// Distil a teacher into a student in the job folder (`model.safetensors`, `iterations.csv`).
    Imitate(ImitateJobSpec),
    /// Evaluate a policy into the job folder (`episodes.csv` ...).
    Eval(EvalJobSpec),
}

/// One job of a sweep. Its id names its folder `jobs/<id>/`; ids are unique and depend only on
/// the experiment, never on a shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// Folder-safe unique id, e.g. `eval-16-dijkstra-dwa-time-based`.
    pub id: String,
    /// The work.
    pub kind: JobKind,
}

impl Job {
    /// The fingerprint stored in the done marker: the job as JSON. A done job whose marker has
    /// another fingerprint was made by a different experiment.
    pub fn fingerprint(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// The training or imitation job this job needs, if any.
    pub fn needs(&self) -> Option<&str> {
        match &self.kind {
            JobKind::Eval(EvalJobSpec {
                policy: PolicySpec::Trained(id),
                ..
            }) => Some(id),
            _ => None,
        }
    }
}

/// A loaded, validated experiment and the folder its relative paths start from.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The file's contents.
    pub file: ExperimentFile,
    /// The experiment file (for messages).
    pub path: PathBuf,
    /// The folder relative paths are resolved against.
    pub base_dir: PathBuf,
    /// `planners`, parsed (validated once, never parsed again).
    planner_kinds: Vec<(GlobalPlannerKind, LocalPlannerKind)>,
    /// `preset`, parsed.
    preset: Preset,
}

impl Experiment {
    /// Reads, parses and validates an experiment file.
    ///
    /// # Errors
    /// [`ExperimentError`] naming the file and the field.
    pub fn load(path: &Path) -> ExperimentResult<Experiment> {
        let text = std::fs::read_to_string(path).map_err(|source| ExperimentError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let base_dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let exp = Experiment::parse(&text, path, &base_dir)?;
        exp.check_map_files()?;
        Ok(exp)
    }

    /// Parses and validates experiment text; `path` is only used in messages. Map files are not
    /// looked at (see [`Experiment::load`]).
    ///
    /// # Errors
    /// [`ExperimentError::Parse`] or [`ExperimentError::Invalid`].
    pub fn parse(text: &str, path: &Path, base_dir: &Path) -> ExperimentResult<Experiment> {
        let file: ExperimentFile = toml::from_str(text).map_err(|e| parse_error(path, text, &e))?;
        let mut exp = Experiment {
            file,
            path: path.to_path_buf(),
            base_dir: base_dir.to_path_buf(),
            planner_kinds: Vec::new(),
            preset: Preset::Original,
        };
        exp.validate()?;
        Ok(exp)
    }

    fn invalid(&self, field: impl Into<String>, problem: impl Into<String>) -> ExperimentError {
        ExperimentError::Invalid {
            path: self.path.clone(),
            field: field.into(),
            problem: problem.into(),
        }
    }

    fn validate(&mut self) -> ExperimentResult<()> {
        let f = &self.file;
        if f.name.trim().is_empty() {
            return Err(self.invalid("name", "expected a non-empty name"));
        }
        if f.maps.is_empty() {
            return Err(self.invalid("maps", "expected at least one map"));
        }
        for (i, m) in f.maps.iter().enumerate() {
            if let MapSpec::Pillars(n) = m
                && !PILLAR_COUNTS.contains(n)
            {
                return Err(self.invalid(
                    format!("maps[{i}]"),
                    format!("no built-in map with {n} pillars (expected one of {PILLAR_COUNTS:?} or a ROS map YAML path)"),
                ));
            }
            if let Some(j) = f.maps[..i].iter().position(|o| o.label() == m.label()) {
                return Err(self.invalid(
                    format!("maps[{i}]"),
                    format!("same table label {:?} as maps[{j}]", m.label()),
                ));
            }
        }
        if f.planners.is_empty() {
            return Err(self.invalid("planners", "expected at least one [global, local] pair"));
        }
        let mut kinds = Vec::with_capacity(f.planners.len());
        for (i, [g, l]) in f.planners.iter().enumerate() {
            // Parsed into the simulator's own planner kinds, so the names accepted are its names.
            let global: GlobalPlannerKind = g
                .parse()
                .map_err(|e| self.invalid(format!("planners[{i}][0]"), format!("{e}")))?;
            let local: LocalPlannerKind = l
                .parse()
                .map_err(|e| self.invalid(format!("planners[{i}][1]"), format!("{e}")))?;
            if f.planners[..i].iter().any(|p| p == &f.planners[i]) {
                return Err(self.invalid(format!("planners[{i}]"), "listed twice"));
            }
            kinds.push((global, local));
        }
        let preset: Preset = f
            .preset
            .parse()
            .map_err(|e| self.invalid("preset", format!("{e}")))?;
        if f.episodes == 0 || f.episodes > MAX_CELL_EPISODES {
            return Err(self.invalid(
                "episodes",
                format!("{}: expected 1 to {MAX_CELL_EPISODES}", f.episodes),
            ));
        }
        if f.seed0.checked_add(f.episodes).is_none() {
            return Err(self.invalid("seed0", "seed0 + episodes overflows u64"));
        }
        if f.rng == RngSource::NumPy && f.seed0 + f.episodes > 1 << 32 {
            return Err(self.invalid(
                "seed0",
                "rng = \"numpy\" needs episode seeds below 2^32 (NumPy's seed range)",
            ));
        }
        if f.strategies.is_empty() {
            return Err(self.invalid("strategies", "expected at least one strategy"));
        }
        for (i, s) in f.strategies.iter().enumerate() {
            self.validate_strategy(i, s)?;
        }
        let labels = self.labels();
        for (i, l) in labels.iter().enumerate() {
            if labels[..i].contains(l) {
                return Err(self.invalid(
                    "strategies",
                    format!("label {l:?} appears twice (give one entry a `label`)"),
                ));
            }
        }
        // A seed group's base label is its aggregated row in `replan table`.
        let groups = self.seed_groups();
        for (i, g) in groups.iter().enumerate() {
            if labels.contains(&g.base) || groups[..i].iter().any(|o| o.base == g.base) {
                return Err(self.invalid(
                    "strategies",
                    format!(
                        "label {:?} appears twice (the row over the training seeds of {} and another entry; give one entry a `label`)",
                        g.base,
                        g.members
                            .iter()
                            .map(|(_, l)| l.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
        self.planner_kinds = kinds;
        self.preset = preset;
        Ok(())
    }

    fn validate_strategy(&self, i: usize, s: &StrategySpec) -> ExperimentResult<()> {
        let field = format!("strategies[{i}]");
        match s {
            StrategySpec::Rule(name) => {
                if name == "dqn" {
                    return Err(self.invalid(
                        field,
                        "dqn needs a table: {model = \"PATH\"} or {train = {...}}",
                    ));
                }
                match parse_rule(name) {
                    Some(Err(e)) => return Err(self.invalid(field, e.to_string())),
                    Some(Ok(spec)) => self.check_tree_file(&field, &spec)?,
                    None => {}
                }
            }
            StrategySpec::Param(p) => {
                self.check_tree_file(&field, &p.strategy)?;
                if let Some(l) = &p.label
                    && !is_folder_safe(l)
                {
                    return Err(self.invalid(
                        format!("{field}.label"),
                        format!("{l:?}: expected letters, digits, '-', '_' or '.'"),
                    ));
                }
            }
            StrategySpec::Dqn(d) => self.validate_dqn(&field, d)?,
            StrategySpec::Imitate(m) => self.validate_imitate(&field, m)?,
        }
        Ok(())
    }

    /// An entry's own `episodes`.
    fn validate_entry_episodes(&self, field: &str, episodes: Option<u64>) -> ExperimentResult<()> {
        if let Some(n) = episodes
            && (n == 0 || n > MAX_CELL_EPISODES)
        {
            return Err(self.invalid(
                format!("{field}.episodes"),
                format!("{n}: expected 1 to {MAX_CELL_EPISODES}"),
            ));
        }
        if let Some(n) = episodes
            && self
                .file
                .seed0
                .checked_add(n)
                .is_none_or(|end| self.file.rng == RngSource::NumPy && end > 1 << 32)
        {
            return Err(self.invalid(
                format!("{field}.episodes"),
                "seed0 + episodes is beyond the episode seed range",
            ));
        }
        Ok(())
    }

    /// An entry's own `label`.
    fn validate_label(&self, field: &str, label: Option<&String>) -> ExperimentResult<()> {
        if let Some(l) = label
            && !is_folder_safe(l)
        {
            return Err(self.invalid(
                format!("{field}.label"),
                format!("{l:?}: expected letters, digits, '-', '_' or '.'"),
            ));
        }
        Ok(())
    }

    /// An `imitate` entry: its label, episodes, seeds, config ranges and teacher.
    fn validate_imitate(&self, field: &str, m: &ImitateEntry) -> ExperimentResult<()> {
        self.validate_entry_episodes(field, m.episodes)?;
        self.validate_label(field, m.label.as_ref())?;
        let mf = |k: &str| format!("{field}.imitate.{k}");
        let spec = &m.imitate;
        if spec.seeds.is_empty() {
            return Err(self.invalid(mf("seeds"), "expected at least one seed"));
        }
        if let Some(dup) = spec
            .seeds
            .iter()
            .enumerate()
            .find(|(k, s)| spec.seeds[..*k].contains(s))
        {
            return Err(self.invalid(mf("seeds"), format!("seed {} listed twice", dup.1)));
        }
        if let Err(e) = spec.config.validate() {
            return Err(match e {
                replan_imitate::ImitateError::Config { field: f, detail } => {
                    self.invalid(mf(f), detail)
                }
                e => self.invalid(format!("{field}.imitate"), e.to_string()),
            });
        }
        if let Ok(t) = spec.teacher.parse::<replan_strategies::StrategySpec>() {
            self.check_tree_file(&mf("teacher"), &t)?;
        }
        let teacher = self.resolve_strategy(&spec.teacher);
        crate::imitate_job::check_teacher(&teacher, &spec.config).map_err(|e| match e {
            crate::JobError::Setting(se) if se.setting == "teacher" => {
                self.invalid(mf("teacher"), format!("{:?}: {}", spec.teacher, se.problem))
            }
            crate::JobError::Setting(se) => self.invalid(
                mf(se.setting),
                format!("{}: {}", se.value.unwrap_or_default(), se.problem),
            ),
            e => self.invalid(mf("teacher"), e.to_string()),
        })?;
        Ok(())
    }

    /// A `model` or `train` entry.
    fn validate_dqn(&self, field: &str, d: &DqnEntry) -> ExperimentResult<()> {
        match (&d.model, &d.train) {
            (Some(_), Some(_)) => {
                return Err(self.invalid(field, "give either `model` or `train`, not both"));
            }
            (None, None) => {
                return Err(self.invalid(field, "expected `model = \"PATH\"` or `train = {...}`"));
            }
            (Some(m), None) if m.trim().is_empty() => {
                return Err(self.invalid(format!("{field}.model"), "expected a path"));
            }
            _ => {}
        }
        self.validate_entry_episodes(field, d.episodes)?;
        self.validate_label(field, d.label.as_ref())?;
        if let Some(t) = &d.train {
            self.validate_train(field, t)?;
        }
        Ok(())
    }

    /// A `train` entry's fields.
    fn validate_train(&self, field: &str, t: &TrainSpec) -> ExperimentResult<()> {
        let tf = |k: &str| format!("{field}.train.{k}");
        if t.seeds.is_empty() {
            return Err(self.invalid(tf("seeds"), "expected at least one seed"));
        }
        if let Some(dup) = t
            .seeds
            .iter()
            .enumerate()
            .find(|(k, s)| t.seeds[..*k].contains(s))
        {
            return Err(self.invalid(tf("seeds"), format!("seed {} listed twice", dup.1)));
        }
        if t.timesteps == 0 || t.timesteps > MAX_TIMESTEPS {
            return Err(self.invalid(
                tf("timesteps"),
                format!("{}: expected 1 to {MAX_TIMESTEPS}", t.timesteps),
            ));
        }
        if t.envs == 0 || t.envs > MAX_ENVS {
            return Err(self.invalid(tf("envs"), format!("{}: expected 1 to {MAX_ENVS}", t.envs)));
        }
        // The entry's own fields set these; a second place would silently lose.
        let owned = [
            ("seed", "seeds"),
            ("n_envs", "envs"),
            ("total_timesteps", "timesteps"),
            ("buffer_size", "buffer"),
            ("replay", "replay"),
        ];
        for (key, instead) in owned {
            if t.dqn.as_ref().is_some_and(|d| d.contains_key(key)) {
                return Err(self.invalid(
                    tf(&format!("dqn.{key}")),
                    format!("set `{instead}` of the train entry instead"),
                ));
            }
        }
        if t.buffer < t.envs {
            return Err(self.invalid(tf("buffer"), "expected at least `envs` transitions"));
        }
        Ok(())
    }

    /// A tree file must exist (relative to the experiment's folder).
    fn check_tree_file(
        &self,
        field: &str,
        spec: &replan_strategies::StrategySpec,
    ) -> ExperimentResult<()> {
        if let replan_strategies::StrategySpec::Bt(p) = spec {
            let full = self.base_dir.join(p);
            if !full.is_file() {
                return Err(self.invalid(
                    field,
                    format!(
                        "{}: no such tree file ({} from the experiment's folder)",
                        p.display(),
                        full.display()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A strategy string of a job (`PolicySpec::Rule`) with a relative tree path made relative
    /// to the experiment's folder, for `replan_strategies::StrategySpec` to build.
    pub fn resolve_strategy(&self, written: &str) -> String {
        match written.parse::<replan_strategies::StrategySpec>() {
            Ok(s) => s.relative_to(&self.base_dir).to_string(),
            Err(_) => written.to_owned(),
        }
    }

    fn check_map_files(&self) -> ExperimentResult<()> {
        for (i, m) in self.file.maps.iter().enumerate() {
            if let MapSpec::Path(p) = m {
                let full = self.base_dir.join(p);
                if !full.is_file() {
                    return Err(self.invalid(
                        format!("maps[{i}]"),
                        format!(
                            "{p:?}: no such file ({} from the experiment's folder)",
                            full.display()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The row labels in table order (rules expanded, per-seed suffixes applied).
    pub fn labels(&self) -> Vec<String> {
        let mut out = Vec::new();
        for s in &self.file.strategies {
            match s {
                StrategySpec::Rule(n) if n == "all" => {
                    out.extend(RULE_STRATEGIES.iter().map(|r| (*r).to_owned()));
                }
                StrategySpec::Rule(n) => out.push(rule_label(n)),
                StrategySpec::Param(p) => out.push(param_label(p)),
                StrategySpec::Dqn(d) => match &d.train {
                    Some(t) if t.seeds.len() > 1 => {
                        let base = d.base_label();
                        out.extend(t.seeds.iter().map(|s| format!("{base}-t{s}")));
                    }
                    _ => out.push(d.base_label()),
                },
                StrategySpec::Imitate(m) if m.imitate.seeds.len() > 1 => {
                    let base = m.base_label();
                    out.extend(m.imitate.seeds.iter().map(|s| format!("{base}-t{s}")));
                }
                StrategySpec::Imitate(m) => out.push(m.base_label()),
            }
        }
        out
    }

    /// The train and imitate entries with more than one seed, in table order: each one's base
    /// label and its `(training seed, row label)` list (`replan table` aggregates them into one
    /// row).
    pub fn seed_groups(&self) -> Vec<SeedGroup> {
        self.file
            .strategies
            .iter()
            .filter_map(|s| match s {
                StrategySpec::Dqn(d) => d.train.as_ref().map(|t| (d.base_label(), &t.seeds)),
                StrategySpec::Imitate(m) => Some((m.base_label(), &m.imitate.seeds)),
                _ => None,
            })
            .filter(|(_, seeds)| seeds.len() > 1)
            .map(|(base, seeds)| SeedGroup {
                members: seeds.iter().map(|&s| (s, format!("{base}-t{s}"))).collect(),
                base,
            })
            .collect()
    }

    /// The deterministic job list: every training and imitation job (map, planner pair, entry,
    /// seed order), then every evaluation job (map, planner pair, row order). Depends only on
    /// the file.
    pub fn jobs(&self) -> Vec<Job> {
        let f = &self.file;
        let mut train = Vec::new();
        let mut eval = Vec::new();
        for map in &f.maps {
            let tag = folder_tag(&map.label());
            for &(g, l) in &self.planner_kinds {
                let env = EnvSpec {
                    map: Some(map.to_map_ref()),
                    global: g,
                    local: l,
                    preset: self.preset,
                    ..EnvSpec::default()
                };
                let cell = |kind: &str, label: &str| format!("{kind}-{tag}-{g}-{l}-{label}");
                // Training keeps its own ChaCha episode seeds; evaluations use the file's source.
                let eval_env = EnvSpec {
                    rng: f.rng,
                    ..env.clone()
                };
                let eval_n = |strategy: String, policy: PolicySpec, episodes: u64| Job {
                    id: cell("eval", &id_tag(&strategy)),
                    kind: JobKind::Eval(EvalJobSpec {
                        env: eval_env.clone(),
                        strategy,
                        policy,
                        seed0: f.seed0,
                        episodes,
                    }),
                };
                let eval_job =
                    |strategy: String, policy: PolicySpec| eval_n(strategy, policy, f.episodes);
                for s in &f.strategies {
                    match s {
                        StrategySpec::Rule(n) if n == "all" => {
                            for r in RULE_STRATEGIES {
                                eval.push(eval_job(r.to_owned(), PolicySpec::Rule(r.to_owned())));
                            }
                        }
                        StrategySpec::Rule(n) => {
                            eval.push(eval_job(rule_label(n), PolicySpec::Rule(canonical(n))));
                        }
                        StrategySpec::Param(p) => {
                            eval.push(eval_job(
                                param_label(p),
                                PolicySpec::Rule(p.strategy.to_string()),
                            ));
                        }
                        StrategySpec::Dqn(d) => {
                            let episodes = d.episodes.unwrap_or(f.episodes);
                            if let Some(m) = &d.model {
                                let m = m.replace(MAP_VAR, &map.label());
                                eval.push(eval_n(d.base_label(), PolicySpec::Model(m), episodes));
                            }
                            if let Some(t) = &d.train {
                                let base = d.base_label();
                                for &seed in &t.seeds {
                                    let label = if t.seeds.len() > 1 {
                                        format!("{base}-t{seed}")
                                    } else {
                                        base.clone()
                                    };
                                    let id = format!("{}-s{seed}", cell("train", &base));
                                    train.push(Job {
                                        id: id.clone(),
                                        kind: JobKind::Train(TrainJobSpec {
                                            env: env.clone(),
                                            seed,
                                            train: t.clone(),
                                        }),
                                    });
                                    eval.push(eval_n(label, PolicySpec::Trained(id), episodes));
                                }
                            }
                        }
                        StrategySpec::Imitate(m) => {
                            let episodes = m.episodes.unwrap_or(f.episodes);
                            let base = m.base_label();
                            let seeds = &m.imitate.seeds;
                            for &seed in seeds {
                                let label = if seeds.len() > 1 {
                                    format!("{base}-t{seed}")
                                } else {
                                    base.clone()
                                };
                                let id = format!("{}-s{seed}", cell("imitate", &base));
                                train.push(Job {
                                    id: id.clone(),
                                    kind: JobKind::Imitate(ImitateJobSpec {
                                        env: env.clone(),
                                        seed,
                                        imitate: m.imitate.clone(),
                                    }),
                                });
                                eval.push(eval_n(label, PolicySpec::Trained(id), episodes));
                            }
                        }
                    }
                }
            }
        }
        train.extend(eval);
        train
    }

    /// A map path as the simulator opens it: relative to the experiment's folder.
    pub fn map_path(&self, written: &str) -> PathBuf {
        self.base_dir.join(written)
    }

    /// A model path as written, with `${SHARED}` replaced by `shared` and made relative to the
    /// experiment's folder. `field` names the entry in messages.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] when the path uses `${SHARED}` and `shared` is `None`.
    pub fn resolve_path(&self, written: &str, shared: Option<&Path>) -> ExperimentResult<PathBuf> {
        const VAR: &str = "${SHARED}";
        let expanded = if written.contains(VAR) {
            let dir = shared.ok_or_else(|| {
                self.invalid(
                    self.model_field(written),
                    format!("{written:?} uses ${{SHARED}} but neither ⟨shared⟩ DIR nor REPLAN_SHARED is set"),
                )
            })?;
            written.replace(VAR, &dir.to_string_lossy())
        } else {
            written.to_owned()
        };
        Ok(self.base_dir.join(expanded))
    }

    /// `strategies[i].model` of the entry with this model path (for messages).
    pub fn model_field(&self, written: &str) -> String {
        self.file
            .strategies
            .iter()
            .position(|s| {
                let StrategySpec::Dqn(DqnEntry { model: Some(m), .. }) = s else {
                    return false;
                };
                m == written
                    || self
                        .file
                        .maps
                        .iter()
                        .any(|map| m.replace(MAP_VAR, &map.label()) == written)
            })
            .map_or_else(
                || "strategies".to_owned(),
                |i| format!("strategies[{i}].model"),
            )
    }

    /// `strategies[i].train` of the entry with these training settings (for messages).
    pub fn train_field(&self, train: &TrainSpec) -> String {
        self.file
            .strategies
            .iter()
            .position(|s| matches!(s, StrategySpec::Dqn(d) if d.train.as_ref() == Some(train)))
            .map_or_else(
                || "strategies".to_owned(),
                |i| format!("strategies[{i}].train"),
            )
    }

    /// `strategies[i].imitate` of the entry with these imitation settings (for messages).
    pub fn imitate_field(&self, imitate: &ImitateSpec) -> String {
        self.file
            .strategies
            .iter()
            .position(|s| matches!(s, StrategySpec::Imitate(m) if &m.imitate == imitate))
            .map_or_else(
                || "strategies".to_owned(),
                |i| format!("strategies[{i}].imitate"),
            )
    }

    /// Overrides the episodes per cell (`--episodes N`).
    pub fn set_episodes(&mut self, episodes: u64) {
        self.file.episodes = episodes;
        for s in &mut self.file.strategies {
            match s {
                StrategySpec::Dqn(d) => d.episodes = None,
                StrategySpec::Imitate(m) => m.episodes = None,
                _ => {}
            }
        }
    }

    /// Overrides the transitions of every training entry (smoke tests, `--train-timesteps N`).
    pub fn set_train_timesteps(&mut self, timesteps: u64) {
        for s in &mut self.file.strategies {
            if let StrategySpec::Dqn(DqnEntry { train: Some(t), .. }) = s {
                t.timesteps = timesteps;
            }
        }
    }

    /// The resolved copy a sweep stores in its output folder (paths as written, overrides applied).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).unwrap_or_default()
    }
}

/// The row label of a strategy string: its canonical form (a tree by its file name).
fn rule_label(n: &str) -> String {
    match parse_rule(n) {
        Some(Ok(s)) => s.label(),
        _ => n.to_owned(),
    }
}

/// A strategy string in canonical form (as the job stores it).
fn canonical(n: &str) -> String {
    match parse_rule(n) {
        Some(Ok(s)) => s.to_string(),
        _ => n.to_owned(),
    }
}

fn param_label(p: &ParamEntry) -> String {
    p.label.clone().unwrap_or_else(|| p.strategy.label())
}

/// A label as a job-id part: unchanged when folder-safe (every rule and DQN label), else
/// with the other characters replaced (`nav2-rate:hz=2` -> `nav2-rate_hz_2`).
fn id_tag(label: &str) -> String {
    if is_folder_safe(label) {
        label.to_owned()
    } else {
        folder_tag(label)
    }
}

/// Letters, digits, `-`, `_`, `.` (not starting with `.`).
fn is_folder_safe(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// A label made folder-safe: other characters become `_`.
fn folder_tag(label: &str) -> String {
    let t: String = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() { "_".to_owned() } else { t }
}

/// One line: the position, toml's message (which names the field) and the offending line.
fn parse_error(path: &Path, text: &str, e: &toml::de::Error) -> ExperimentError {
    let start = e.span().map_or(0, |s| s.start).min(text.len());
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |k| k + 1);
    let column = before[line_start..].chars().count() + 1;
    let source_line = text[line_start..].lines().next().unwrap_or("").trim();
    let msg = e.message().trim().replace('\n', " ");
    let message = if source_line.is_empty() {
        msg
    } else {
        format!("{msg} (in `{source_line}`)")
    };
    ExperimentError::Parse {
        path: path.to_path_buf(),
        line,
        column,
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> ExperimentResult<Experiment> {
        Experiment::parse(text, Path::new("exp.toml"), Path::new("/base"))
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    const SMALL: &str = r#"
name = "small"
maps = [16]
strategies = ["no-replan", "time-based"]
episodes = 6
"#;

    #[test]
    fn defaults_and_jobs_of_a_small_file() {
        let e = parse(SMALL).unwrap();
        assert_eq!(e.file.planners, default_planners());
        assert_eq!((e.file.seed0, e.file.preset.as_str()), (0, "original"));
        let ids: Vec<String> = e.jobs().into_iter().map(|j| j.id).collect();
        assert_eq!(
            ids,
            [
                "eval-16-dijkstra-dwa-no-replan",
                "eval-16-dijkstra-dwa-time-based"
            ]
        );
        match &e.jobs()[1].kind {
            JobKind::Eval(s) => assert_eq!(s.seeds(), (0..6).collect::<Vec<u64>>()),
            _ => panic!("eval expected"),
        }
    }

    #[test]
    fn an_entry_may_evaluate_fewer_episodes_and_the_flag_overrides_it() {
        let mut e = parse(
            r#"
name = "n"
maps = [16]
strategies = ["time-based", { train = { seeds = [0, 1] }, episodes = 3 }, { model = "m.zip", label = "m", episodes = 4 }]
episodes = 6
seed0 = 2
"#,
        )
        .unwrap();
        let seeds = |e: &Experiment| -> Vec<(String, Vec<u64>)> {
            e.jobs()
                .into_iter()
                .filter_map(|j| match j.kind {
                    JobKind::Eval(s) => Some((s.strategy.clone(), s.seeds())),
                    _ => None,
                })
                .collect()
        };
        assert_eq!(
            seeds(&e),
            [
                ("time-based".to_owned(), (2..8).collect::<Vec<u64>>()),
                ("dqn-t0".to_owned(), vec![2, 3, 4]),
                ("dqn-t1".to_owned(), vec![2, 3, 4]),
                ("m".to_owned(), vec![2, 3, 4, 5]),
            ]
        );
        e.set_episodes(2);
        assert!(seeds(&e).iter().all(|(_, s)| s == &[2, 3]));
        let err = parse("name = \"n\"\nmaps = [16]\nstrategies = [{ train = {}, episodes = 0 }]")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("strategies[0].episodes") && err.contains("expected 1 to"),
            "{err}"
        );
    }

    #[test]
    fn training_jobs_come_first_and_evals_depend_on_them() {
        let e = parse(
            r#"
name = "t3"
maps = [9, 16]
planners = [["dijkstra", "dwa"], ["prm", "mpc"]]
strategies = ["all", { train = { replay = "per-td", seeds = [3, 4], timesteps = 500 } },
              { train = {} }, { model = "${SHARED}/m.zip", label = "sb3" }]
episodes = 2
seed0 = 10
"#,
        )
        .unwrap();
        let jobs = e.jobs();
        // 2 maps x 2 pairs x (2 + 1) trainings, then 2 x 2 x (5 + 2 + 1 + 1) evaluations.
        assert_eq!(jobs.len(), 12 + 36);
        assert!(
            jobs[..12]
                .iter()
                .all(|j| matches!(j.kind, JobKind::Train(_)))
        );
        assert!(
            jobs[12..]
                .iter()
                .all(|j| matches!(j.kind, JobKind::Eval(_)))
        );
        assert_eq!(jobs[0].id, "train-9-dijkstra-dwa-dqn-per-td-s3");
        assert_eq!(jobs[2].id, "train-9-dijkstra-dwa-dqn-s0");
        let labels = e.labels();
        assert_eq!(
            &labels[5..],
            ["dqn-per-td-t3", "dqn-per-td-t4", "dqn", "sb3"]
        );
        // only the entry with several seeds is a group
        assert_eq!(
            e.seed_groups(),
            [SeedGroup {
                base: "dqn-per-td".into(),
                members: vec![(3, "dqn-per-td-t3".into()), (4, "dqn-per-td-t4".into())],
            }]
        );
        let ev = jobs
            .iter()
            .find(|j| j.id == "eval-9-dijkstra-dwa-dqn-per-td-t4")
            .unwrap();
        assert_eq!(ev.needs(), Some("train-9-dijkstra-dwa-dqn-per-td-s4"));
        let ids: Vec<&str> = jobs.iter().map(|j| j.id.as_str()).collect();
        for (k, id) in ids.iter().enumerate() {
            assert!(!ids[..k].contains(id), "duplicate id {id}");
        }
        // Every dependency is an earlier training job.
        for (k, j) in jobs.iter().enumerate() {
            if let Some(t) = j.needs() {
                assert!(ids[..k].contains(&t));
            }
        }
        match &ev.kind {
            JobKind::Eval(s) => assert_eq!(s.seeds(), vec![10, 11]),
            _ => panic!(),
        }
    }

    const IMITATE: &str = r#"
name = "im"
maps = [9]
strategies = ["time-based", { imitate = { teacher = "distance-based", seeds = [0, 1], iterations = 2, episodes_per_iteration = 3, history = 1 }, label = "dagger", episodes = 4 }]
episodes = 5
"#;

    #[test]
    fn imitate_entries_expand_to_imitation_jobs_before_their_evaluations() {
        let e = parse(IMITATE).unwrap();
        let jobs = e.jobs();
        let ids: Vec<&str> = jobs.iter().map(|j| j.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "imitate-9-dijkstra-dwa-dagger-s0",
                "imitate-9-dijkstra-dwa-dagger-s1",
                "eval-9-dijkstra-dwa-time-based",
                "eval-9-dijkstra-dwa-dagger-t0",
                "eval-9-dijkstra-dwa-dagger-t1",
            ]
        );
        match &jobs[1].kind {
            JobKind::Imitate(m) => {
                assert_eq!(m.seed, 1);
                assert_eq!(m.imitate.teacher, "distance-based");
                let c = m.config();
                assert_eq!(
                    (c.seed, c.iterations, c.episodes_per_iteration, c.history),
                    (1, 2, 3, 1)
                );
                // Fields not given are the crate's defaults.
                assert_eq!(c.epochs, ImitateConfig::default().epochs);
            }
            _ => panic!("imitation expected"),
        }
        assert_eq!(jobs[4].needs(), Some("imitate-9-dijkstra-dwa-dagger-s1"));
        match &jobs[4].kind {
            JobKind::Eval(s) => assert_eq!(s.seeds(), vec![0, 1, 2, 3]),
            _ => panic!("eval expected"),
        }
        assert_eq!(e.labels(), ["time-based", "dagger-t0", "dagger-t1"]);
        assert_eq!(
            e.seed_groups(),
            [SeedGroup {
                base: "dagger".into(),
                members: vec![(0, "dagger-t0".into()), (1, "dagger-t1".into())],
            }]
        );
        // The resolved copy reads back to the same jobs; one seed is one row without suffix.
        let back = parse(&e.to_toml()).unwrap();
        assert_eq!(back.file, e.file);
        assert_eq!(back.jobs(), jobs);
        let one = parse(
            "name = \"x\"\nmaps = [9]\nstrategies = [{ imitate = { teacher = \"oracle\" } }]\n",
        )
        .unwrap();
        assert_eq!(one.labels(), ["imitate"]);
        assert_eq!(one.jobs()[0].id, "imitate-9-dijkstra-dwa-imitate-s0");
    }

    #[test]
    fn the_imitation_example_experiment_loads() {
        let p =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/imitation/dagger16.toml");
        let e = Experiment::load(&p).unwrap();
        let jobs = e.jobs();
        // Ten imitations, then time-based, the teacher and the ten students.
        assert_eq!(jobs.len(), 10 + 12);
        assert!(
            jobs[..10]
                .iter()
                .all(|j| matches!(j.kind, JobKind::Imitate(_)))
        );
        assert_eq!(e.seed_groups()[0].base, "dagger");
        assert_eq!(e.seed_groups()[0].members.len(), 10);
    }

    #[test]
    fn bad_imitate_fields_are_one_line_naming_file_and_field() {
        let bad = |body: &str| {
            err(&format!(
                "name = \"x\"\nmaps = [9]\nstrategies = [{body}]\n"
            ))
        };
        let cases = [
            (
                "{ imitate = { teacher = \"distance-based\", iterations = 0 } }",
                "exp.toml: strategies[0].imitate.iterations: expected 1 to",
            ),
            (
                "{ imitate = { teacher = \"distance-based\", beta = 2.0 } }",
                "exp.toml: strategies[0].imitate.beta:",
            ),
            (
                "{ imitate = { teacher = \"tim-based\" } }",
                "exp.toml: strategies[0].imitate.teacher: \"tim-based\":",
            ),
            (
                "{ imitate = { teacher = \"dqn\" } }",
                "exp.toml: strategies[0].imitate.teacher:",
            ),
            (
                "{ imitate = { teacher = \"distance-based\", loss = \"regret\" } }",
                "exp.toml: strategies[0].imitate.loss: regret: needs a teacher",
            ),
            (
                "{ imitate = { teacher = \"distance-based\", seeds = [] } }",
                "exp.toml: strategies[0].imitate.seeds:",
            ),
            (
                "{ imitate = { teacher = \"distance-based\" }, label = \"a b\" }",
                "exp.toml: strategies[0].label:",
            ),
            (
                "{ imitate = { teacher = \"distance-based\" }, episodes = 0 }",
                "exp.toml: strategies[0].episodes:",
            ),
        ];
        for (body, expected) in cases {
            let m = bad(body);
            assert!(m.starts_with(expected), "{body}\n -> {m}");
            assert!(!m.contains('\n'), "{m}");
        }
        // Schema errors: the line, then the field.
        for (body, needle) in [
            (
                "{ imitate = { teacher = \"distance-based\", iteration = 2 } }",
                "imitate: unknown field `iteration`",
            ),
            (
                "{ imitate = { iterations = 2 } }",
                "imitate: missing field `teacher`",
            ),
            (
                "{ imitate = { teacher = \"distance-based\", seed = 2 } }",
                "imitate.seed: set `seeds`",
            ),
            (
                "{ imitate = { teacher = \"distance-based\" }, train = {} }",
                "unknown field `train`",
            ),
        ] {
            let m = bad(body);
            assert!(
                m.starts_with("exp.toml:3:") && m.contains(needle),
                "{body}\n -> {m}"
            );
            assert!(!m.contains('\n'), "{m}");
        }
        let m = err(
            "name = \"x\"\nmaps = [9]\nstrategies = [{ imitate = { teacher = \"distance-based\" } }, { imitate = { teacher = \"time-based\" } }]\n",
        );
        assert!(
            m.starts_with("exp.toml: strategies: label \"imitate\" appears twice"),
            "{m}"
        );
    }

    #[test]
    fn resolved_copy_round_trips() {
        let mut e = parse(
            r#"
name = "rt"
maps = [16, "maps/x/map.yaml"]
strategies = ["stuck-based", { model = "m.safetensors", label = "mine" }, { train = { dqn = { learning_starts = 10 } } }]
"#,
        )
        .unwrap();
        e.set_episodes(3);
        e.set_train_timesteps(77);
        let text = e.to_toml();
        let back = parse(&text).unwrap();
        assert_eq!(back.file, e.file);
        assert_eq!(back.file.maps[1].label(), "x");
        assert_eq!(back.jobs(), e.jobs());
        match &back.jobs()[0].kind {
            JobKind::Train(t) => assert_eq!(t.train.timesteps, 77),
            _ => panic!(),
        }
    }

    #[test]
    fn map_variable_gives_one_model_per_map() {
        let e = Experiment::parse(
            "name = \"m\"\nmaps = [9, 25]\nstrategies = [{ model = \"${SHARED}/${MAP}pillar.zip\", label = \"dqn\" }]",
            Path::new("exp.toml"),
            Path::new("."),
        )
        .unwrap();
        let models: Vec<String> = e
            .jobs()
            .iter()
            .filter_map(|j| match &j.kind {
                JobKind::Eval(EvalJobSpec {
                    policy: PolicySpec::Model(m),
                    ..
                }) => Some(m.clone()),
                _ => None,
            })
            .collect();
        assert_eq!(models, ["${SHARED}/9pillar.zip", "${SHARED}/25pillar.zip"]);
        assert_eq!(
            e.model_field("${SHARED}/25pillar.zip"),
            "strategies[0].model"
        );
    }

    #[test]
    fn shared_expansion_and_relative_paths() {
        let e = parse(SMALL).unwrap();
        assert_eq!(
            e.resolve_path("${SHARED}/a/b.zip", Some(Path::new("/data")))
                .unwrap(),
            PathBuf::from("/data/a/b.zip")
        );
        assert_eq!(
            e.resolve_path("rel.zip", None).unwrap(),
            PathBuf::from("/base/rel.zip")
        );
        let msg = e.resolve_path("${SHARED}/x", None).unwrap_err().to_string();
        assert!(
            msg.starts_with("exp.toml: ") && msg.contains("REPLAN_SHARED"),
            "{msg}"
        );
    }

    #[test]
    fn schema_errors_name_file_line_and_field() {
        let m = err("name = \"x\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisode = 5\n");
        assert!(
            m.starts_with("exp.toml:4:1: unknown field `episode`"),
            "{m}"
        );
        assert!(!m.contains('\n'));
        let m = err("name = \"x\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisodes = \"5\"\n");
        assert!(
            m.starts_with("exp.toml:4:") && m.contains("episodes = \"5\""),
            "{m}"
        );
        let m = err("name = \"x\"\nmaps = [16]\n");
        assert!(m.contains("missing field `strategies`"), "{m}");
        let m =
            err("name = \"x\"\nmaps = [16]\nstrategies = [{ train = { replays = \"per-q\" } }]\n");
        assert!(
            m.starts_with("exp.toml:3:") && m.contains("unknown field `replays`"),
            "{m}"
        );
        let m =
            err("name = \"x\"\nmaps = [16]\nstrategies = [{ train = { replay = \"per-x\" } }]\n");
        assert!(m.contains("per-x") && m.contains("per-q"), "{m}");
        let m = err("name = \"x\"\nmaps = [true]\nstrategies = [\"no-replan\"]\n");
        assert!(m.contains("pillar count"), "{m}");
    }

    #[test]
    fn semantic_errors_name_the_field() {
        let base = "name = \"x\"\n";
        let cases = [
            (
                "maps = [17]\nstrategies = [\"no-replan\"]",
                "exp.toml: maps[0]: no built-in map with 17",
            ),
            (
                "maps = [16, 16]\nstrategies = [\"no-replan\"]",
                "exp.toml: maps[1]: same table label",
            ),
            (
                "maps = [16]\nstrategies = [\"tim-based\"]",
                "exp.toml: strategies[0]: unknown strategy \"tim-based\"",
            ),
            (
                "maps = [16]\nstrategies = [\"dqn\"]",
                "exp.toml: strategies[0]: dqn needs a table",
            ),
            (
                "maps = [16]\nstrategies = [{ label = \"a\" }]",
                "exp.toml: strategies[0]: expected `model",
            ),
            (
                "maps = [16]\nstrategies = [{ model = \"a\", train = {} }]",
                "exp.toml: strategies[0]: give either",
            ),
            (
                "maps = [16]\nstrategies = [{ train = { seeds = [] } }]",
                "exp.toml: strategies[0].train.seeds:",
            ),
            (
                "maps = [16]\nstrategies = [{ train = { envs = 0 } }]",
                "exp.toml: strategies[0].train.envs:",
            ),
            (
                "maps = [16]\nstrategies = [{ train = { dqn = { total_timesteps = 5 } } }]",
                "exp.toml: strategies[0].train.dqn.total_timesteps: set `timesteps`",
            ),
            (
                "maps = [16]\nstrategies = [{ model = \"a\", label = \"x/y\" }]",
                "exp.toml: strategies[0].label:",
            ),
            (
                "maps = [16]\nstrategies = [\"all\", \"time-based\"]",
                "exp.toml: strategies: label \"time-based\" appears twice",
            ),
            (
                "maps = [16]\nstrategies = [{ model = \"a\" }, { train = {} }]",
                "exp.toml: strategies: label \"dqn\" appears twice",
            ),
            (
                "maps = [16]\nstrategies = [{ model = \"a\" }, { train = { seeds = [0, 1] } }]",
                "exp.toml: strategies: label \"dqn\" appears twice (the row over the training seeds of dqn-t0, dqn-t1",
            ),
            (
                "maps = [16]\nstrategies = [{ train = { seeds = [0, 1] } }, { train = { seeds = [2, 3] } }]",
                "exp.toml: strategies: label \"dqn\" appears twice (the row over the training seeds of dqn-t2, dqn-t3",
            ),
            (
                "maps = [16]\nplanners = [[\"astar\", \"dwa\"]]\nstrategies = [\"no-replan\"]",
                "exp.toml: planners[0][0]:",
            ),
            (
                "maps = [16]\nplanners = [[\"prm\", \"teb\"]]\nstrategies = [\"no-replan\"]",
                "exp.toml: planners[0][1]:",
            ),
            (
                "maps = [16]\nstrategies = [\"no-replan\"]\npreset = \"paper\"",
                "exp.toml: preset: unknown preset",
            ),
            (
                "maps = [16]\nstrategies = [\"no-replan\"]\nepisodes = 0",
                "exp.toml: episodes:",
            ),
            (
                "maps = []\nstrategies = [\"no-replan\"]",
                "exp.toml: maps: expected at least one",
            ),
            (
                "maps = [16]\nstrategies = []",
                "exp.toml: strategies: expected at least one",
            ),
        ];
        for (body, expected) in cases {
            let m = err(&format!("{base}{body}\n"));
            assert!(m.starts_with(expected), "{body}\n -> {m}");
            assert!(!m.contains('\n'), "{m}");
        }
    }

    #[test]
    fn load_checks_map_files_and_reports_missing_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.toml");
        std::fs::write(
            &p,
            "name = \"x\"\nmaps = [\"nope.yaml\"]\nstrategies = [\"no-replan\"]\n",
        )
        .unwrap();
        let m = Experiment::load(&p).unwrap_err().to_string();
        assert!(
            m.contains("e.toml: maps[0]: \"nope.yaml\": no such file"),
            "{m}"
        );
        let m = Experiment::load(&dir.path().join("none.toml"))
            .unwrap_err()
            .to_string();
        assert!(m.contains("none.toml: cannot read"), "{m}");
    }

    #[test]
    fn nav2_strategies_as_strings_and_tables() {
        let e = parse(
            r#"
name = "nav2"
maps = [16]
strategies = ["time-based", "nav2-rate:hz=2.0", { strategy = "nav2-path-expiring", seconds = 4.0 }, { strategy = "nav2-rate", hz = 3.0, label = "r3" }]
"#,
        )
        .unwrap();
        assert_eq!(
            e.labels(),
            [
                "time-based",
                "nav2-rate:hz=2",
                "nav2-path-expiring:seconds=4",
                "r3"
            ]
        );
        let jobs = e.jobs();
        assert_eq!(jobs[1].id, "eval-16-dijkstra-dwa-nav2-rate_hz_2");
        match &jobs[2].kind {
            JobKind::Eval(s) => {
                assert_eq!(
                    s.policy,
                    PolicySpec::Rule("nav2-path-expiring:seconds=4".into())
                )
            }
            _ => panic!(),
        }
        let back = parse(&e.to_toml()).unwrap();
        assert_eq!(back.file, e.file);
        assert_eq!(back.jobs(), jobs);
        let bad = |body: &str| {
            err(&format!(
                "name = \"x\"\nmaps = [16]\nstrategies = [{body}]\n"
            ))
        };
        let m = bad("\"nav2-rate:hz=0\"");
        assert!(
            m.starts_with("exp.toml: strategies[0]: nav2-rate: hz=0: expected"),
            "{m}"
        );
        let m = bad("{ strategy = \"nav2-rate\", hz = -1.0 }");
        assert!(m.starts_with("exp.toml:3:") && m.contains("hz=-1"), "{m}");
        let m = bad("{ strategy = \"nav2-rate\", rate = 1.0 }");
        assert!(m.contains("unknown parameter \"rate\""), "{m}");
        let m = bad("\"bt:trees/none.xml\"");
        assert!(
            m.starts_with("exp.toml: strategies[0]: trees/none.xml: no such tree file"),
            "{m}"
        );
        assert!(!m.contains('\n'));
    }
}
