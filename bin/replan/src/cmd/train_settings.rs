//! Settings of a training: built-in defaults, then the `--config` file, then the flags the user
//! actually gave, each value tagged with where it came from (written to train.resolved.toml).
//!
//! Self-contained on purpose (plain inputs, `String` errors): it can move into the library
//! with the training job spec.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use replan_dqn::{DqnConfig, DqnError, ReplayKind};

/// Where a setting's value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Default,
    File,
    Flag,
}

impl Source {
    pub fn name(self) -> &'static str {
        match self {
            Source::Default => "default",
            Source::File => "file",
            Source::Flag => "flag",
        }
    }
}

/// What the user typed; `None` = not given.
#[derive(Debug, Clone, Default)]
pub struct TrainFlags {
    pub map: Option<String>,
    pub global: Option<String>,
    pub local: Option<String>,
    pub preset: Option<String>,
    pub scenario: Option<PathBuf>,
    pub seed: Option<u64>,
    pub timesteps: Option<u64>,
    pub envs: Option<usize>,
    pub buffer: Option<usize>,
    pub replay: Option<String>,
    /// A DqnConfig TOML.
    pub config: Option<PathBuf>,
}

/// Built-in defaults of the environment flags (the DQN's are `DqnConfig::default()`).
pub const DEFAULT_MAP: &str = "16";
pub const DEFAULT_GLOBAL: &str = "dijkstra";
pub const DEFAULT_LOCAL: &str = "dwa";
pub const DEFAULT_PRESET: &str = "original";

/// The DqnConfig fields that have a flag, with the flag's name.
const DQN_FLAGS: [(&str, &str); 5] = [
    ("seed", "--seed"),
    ("total_timesteps", "--timesteps"),
    ("n_envs", "--envs"),
    ("buffer_size", "--buffer"),
    ("replay", "--replay"),
];

/// A value and its source.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting<T> {
    pub value: T,
    pub source: Source,
}

fn pick<T: Clone>(flag: &Option<T>, default: T) -> Setting<T> {
    match flag {
        Some(v) => Setting {
            value: v.clone(),
            source: Source::Flag,
        },
        None => Setting {
            value: default,
            source: Source::Default,
        },
    }
}

/// The `map` of a scenario file as a `--map` value (a path relative to the file's folder).
fn scenario_map(file: &Path) -> Result<String, String> {
    let spec = replan_pomdp::EnvSpec {
        scenario: Some(file.to_path_buf()),
        ..replan_pomdp::EnvSpec::default()
    };
    match spec
        .map_ref()
        .map_err(|e| format!("--scenario {}: {e}", file.display()))?
    {
        nav_agents::MapRef::Pillars(n) => Ok(n.to_string()),
        nav_agents::MapRef::Path(p) => Ok(p),
    }
}

/// The resolved settings (not yet validated: see [`TrainSettings::validate`]).
#[derive(Debug, Clone)]
pub struct TrainSettings {
    pub map: Setting<String>,
    pub global: Setting<String>,
    pub local: Setting<String>,
    pub preset: Setting<String>,
    /// `None` = the map's built-in scenario.
    pub scenario: Setting<Option<PathBuf>>,
    pub dqn: DqnConfig,
    /// Source of every DqnConfig field, by field name.
    pub dqn_sources: BTreeMap<String, Source>,
    pub config_file: Option<PathBuf>,
}

/// One value the user asked for that differs from a saved run.
#[derive(Debug, Clone, PartialEq)]
pub struct Contradiction {
    /// `--seed 3` or `c.toml: learning_rate = 0.001`.
    pub given: String,
    /// `seed = 0`.
    pub saved: String,
}

impl fmt::Display for Contradiction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} contradicts the saved run ({})",
            self.given, self.saved
        )
    }
}

fn table_of(cfg: &DqnConfig) -> toml::Table {
    toml::Table::try_from(cfg).unwrap_or_default()
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl TrainSettings {
    /// Defaults, then the config file's keys, then the given flags.
    pub fn resolve(flags: &TrainFlags) -> Result<Self, String> {
        let (mut dqn, file_keys) = match &flags.config {
            Some(p) => read_config(p)?,
            None => (DqnConfig::default(), Vec::new()),
        };
        let mut sources: BTreeMap<String, Source> = table_of(&DqnConfig::default())
            .keys()
            .map(|k| (k.clone(), Source::Default))
            .collect();
        for k in file_keys {
            sources.insert(k, Source::File);
        }
        let mut given = |field: &str| {
            sources.insert(field.to_owned(), Source::Flag);
        };
        if let Some(v) = flags.seed {
            dqn.seed = v;
            given("seed");
        }
        if let Some(v) = flags.timesteps {
            dqn.total_timesteps = v;
            given("total_timesteps");
        }
        if let Some(v) = flags.envs {
            dqn.n_envs = v;
            given("n_envs");
        }
        if let Some(v) = flags.buffer {
            dqn.buffer_size = v;
            given("buffer_size");
        }
        if let Some(name) = &flags.replay {
            dqn.replay = ReplayKind::from_cli_name(name)
                .ok_or_else(|| format!("--replay {name}: expected per-q, per-td or uniform"))?;
            given("replay");
        }
        Ok(TrainSettings {
            map: match (&flags.map, &flags.scenario) {
                // A scenario file's map is used unless --map is given (a contradiction between
                // the two is an error when the job is built).
                (None, Some(file)) => Setting {
                    value: scenario_map(file)?,
                    source: Source::File,
                },
                _ => pick(&flags.map, DEFAULT_MAP.to_owned()),
            },
            global: pick(&flags.global, DEFAULT_GLOBAL.to_owned()),
            local: pick(&flags.local, DEFAULT_LOCAL.to_owned()),
            preset: pick(&flags.preset, DEFAULT_PRESET.to_owned()),
            scenario: pick(&flags.scenario.clone().map(Some), None),
            dqn,
            dqn_sources: sources,
            config_file: flags.config.clone(),
        })
    }

    fn source_of(&self, field: &str) -> Source {
        self.dqn_sources
            .get(field)
            .copied()
            .unwrap_or(Source::Default)
    }

    /// Names where a DqnConfig field's value came from: `--envs 5000` or `c.toml: n_envs`.
    fn origin(&self, field: &str) -> String {
        let value = table_of(&self.dqn).get(field).map(show).unwrap_or_default();
        match self.source_of(field) {
            Source::Flag => {
                let flag = DQN_FLAGS
                    .iter()
                    .find(|(f, _)| *f == field)
                    .map_or(field, |(_, fl)| *fl);
                format!("{flag} {value}")
            }
            Source::File => format!(
                "{}: {field} = {value}",
                self.config_file
                    .as_deref()
                    .unwrap_or(Path::new(""))
                    .display()
            ),
            Source::Default => format!("{field} = {value} (default)"),
        }
    }

    /// Range checks of the DQN settings, naming the flag or file key at fault.
    pub fn validate(&self) -> Result<(), String> {
        match self.dqn.validate() {
            Ok(()) => Ok(()),
            Err(DqnError::Config { field, detail }) => {
                Err(format!("{}: {detail}", self.origin(field)))
            }
            Err(e) => Err(e.to_string()),
        }
    }

    /// `[provenance]` of train.resolved.toml: the source of every recorded value, keyed by its
    /// path in the file (`map`, `env.global`, `dqn.seed`, ...).
    pub fn provenance(&self) -> toml::Table {
        let mut t = toml::Table::new();
        let mut put = |k: &str, s: Source| {
            t.insert(k.to_owned(), toml::Value::String(s.name().to_owned()));
        };
        put("map", self.map.source);
        put("scenario", self.scenario.source);
        put("env.global", self.global.source);
        put("env.local", self.local.source);
        put("env.fidelity", self.preset.source);
        for (k, s) in &self.dqn_sources {
            put(&format!("dqn.{k}"), *s);
        }
        t
    }

    /// The first DQN value given by a flag or the config file that differs from `saved`.
    pub fn dqn_contradiction(&self, saved: &DqnConfig) -> Option<Contradiction> {
        let (mine, theirs) = (table_of(&self.dqn), table_of(saved));
        // flags first: they are what the user typed last
        let mut fields: Vec<&String> = self
            .dqn_sources
            .iter()
            .filter(|(_, s)| **s == Source::Flag)
            .map(|(k, _)| k)
            .collect();
        fields.extend(
            self.dqn_sources
                .iter()
                .filter(|(_, s)| **s == Source::File)
                .map(|(k, _)| k),
        );
        fields.into_iter().find_map(|k| {
            let (a, b) = (mine.get(k)?, theirs.get(k)?);
            (a != b).then(|| Contradiction {
                given: self.origin(k),
                saved: format!("{k} = {}", show(b)),
            })
        })
    }
}

/// Parses a DqnConfig TOML; also returns the keys it sets.
fn read_config(p: &Path) -> Result<(DqnConfig, Vec<String>), String> {
    let text = std::fs::read_to_string(p).map_err(|e| format!("--config {}: {e}", p.display()))?;
    let cfg = toml::from_str::<DqnConfig>(&text)
        .map_err(|e| format!("{}: {}", p.display(), e.message().trim()))?;
    let keys = text
        .parse::<toml::Table>()
        .map_err(|e| format!("{}: {}", p.display(), e.message().trim()))?
        .keys()
        .cloned()
        .collect();
    Ok((cfg, keys))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flags_with_config(text: &str) -> (tempfile::TempDir, TrainFlags) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, text).unwrap();
        let flags = TrainFlags {
            config: Some(p),
            ..TrainFlags::default()
        };
        (dir, flags)
    }

    #[test]
    fn the_scenario_files_map_is_used_unless_map_is_given() {
        let dir = tempfile::tempdir().unwrap();
        let sc = dir.path().join("nine.toml");
        std::fs::write(
            &sc,
            "name = \"n\"\nmap = 9\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[24.0, 24.0]]\n",
        )
        .unwrap();
        let mut flags = TrainFlags {
            scenario: Some(sc),
            ..TrainFlags::default()
        };
        let s = TrainSettings::resolve(&flags).unwrap();
        assert_eq!((s.map.value.as_str(), s.map.source), ("9", Source::File));
        assert_eq!(s.provenance()["map"].as_str(), Some("file"));
        flags.map = Some("16".into());
        let s = TrainSettings::resolve(&flags).unwrap();
        assert_eq!((s.map.value.as_str(), s.map.source), ("16", Source::Flag));
    }

    #[test]
    fn file_beats_default_and_flag_beats_file() {
        let (_d, mut flags) = flags_with_config("seed = 7\ntotal_timesteps = 5000\nn_envs = 4\n");
        let s = TrainSettings::resolve(&flags).unwrap();
        assert_eq!(
            (s.dqn.seed, s.dqn.total_timesteps, s.dqn.n_envs),
            (7, 5000, 4)
        );
        assert_eq!(s.dqn.buffer_size, 100_000); // default
        let p = s.provenance();
        assert_eq!(p["dqn.seed"].as_str(), Some("file"));
        assert_eq!(p["dqn.buffer_size"].as_str(), Some("default"));
        assert_eq!(p["map"].as_str(), Some("default"));
        flags.seed = Some(3);
        flags.map = Some("9".into());
        let s = TrainSettings::resolve(&flags).unwrap();
        assert_eq!((s.dqn.seed, s.dqn.total_timesteps), (3, 5000));
        let p = s.provenance();
        assert_eq!(p["dqn.seed"].as_str(), Some("flag"));
        assert_eq!(p["dqn.total_timesteps"].as_str(), Some("file"));
        assert_eq!(p["map"].as_str(), Some("flag"));
        assert_eq!(s.map.value, "9");
    }

    #[test]
    fn errors_name_the_flag_or_the_file_key() {
        let flags = TrainFlags {
            timesteps: Some(0),
            ..TrainFlags::default()
        };
        let e = TrainSettings::resolve(&flags)
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(e.starts_with("--timesteps 0: must be"), "{e}");
        let (_d, flags) = flags_with_config("n_envs = 100000\n");
        let e = TrainSettings::resolve(&flags)
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(
            e.contains("c.toml: n_envs = 100000: must be between"),
            "{e}"
        );
        let (_d, flags) = flags_with_config("lerning_rate = 1.0\n");
        let e = TrainSettings::resolve(&flags).unwrap_err();
        assert!(e.contains("c.toml") && e.contains("lerning_rate"), "{e}");
    }

    #[test]
    fn contradictions_name_both_values() {
        let saved = DqnConfig {
            seed: 1,
            learning_rate: 1e-3,
            ..DqnConfig::default()
        };
        let (_d, mut flags) = flags_with_config("learning_rate = 0.001\n");
        assert_eq!(
            TrainSettings::resolve(&flags)
                .unwrap()
                .dqn_contradiction(&saved),
            None
        );
        flags.seed = Some(2);
        let c = TrainSettings::resolve(&flags)
            .unwrap()
            .dqn_contradiction(&saved)
            .unwrap();
        assert_eq!(
            c.to_string(),
            "--seed 2 contradicts the saved run (seed = 1)"
        );
    }
}
