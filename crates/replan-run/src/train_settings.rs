//! Settings of a training: built-in defaults, then the `--config` file, then the flags the user
//! actually gave, each value tagged with where it came from (the `[provenance]` table of
//! `train.resolved.toml`).
//!
//! Generic over the trainer's configuration `C`: its precedence is applied on TOML tables (the
//! table of `DqnConfig::default()` < the file's keys < the flags given), so this module knows no field
//! of it; the binary says which flag sets which field ([`TrainerFlag`]).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nav_agents::MapRef;
use replan_dqn::{DqnConfig, ReplayKind};
use replan_pomdp::{DEFAULT_PILLARS, EnvLayer, EnvSpec, SettingError};

use crate::job::ConfigFault;
use crate::settings::Source;

/// A trainer setting given by the user: `timesteps = 5000` sets `total_timesteps = 5000`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainerFlag {
    /// The configuration field it sets.
    pub field: String,
    /// The setting as front ends name it (`timesteps`).
    pub setting: String,
    /// The value, as the field holds it in TOML.
    pub value: toml::Value,
}

/// The DQN settings `replan train` takes one by one (`None`: not given).
#[derive(Debug, Clone, Default)]
pub struct DqnFlags {
    /// `seed`.
    pub seed: Option<u64>,
    /// `timesteps`: `total_timesteps`.
    pub timesteps: Option<u64>,
    /// `envs`: `n_envs`.
    pub envs: Option<usize>,
    /// `buffer`: `buffer_size`.
    pub buffer: Option<usize>,
    /// `replay`: per-q, per-td or uniform.
    pub replay: Option<String>,
}

impl DqnFlags {
    /// The DqnConfig fields these settings set (`timesteps` sets `total_timesteps` ...).
    ///
    /// # Errors
    /// A value the field cannot hold, an unknown replay.
    pub fn trainer_flags(&self) -> Result<Vec<TrainerFlag>, SettingError> {
        let mut out = Vec::new();
        let mut int = |field: &str, setting: &'static str, v: Option<u64>| {
            if let Some(v) = v {
                let value =
                    i64::try_from(v).map_err(|_| SettingError::new(setting, v, "too large"))?;
                out.push(TrainerFlag {
                    field: field.to_owned(),
                    setting: setting.to_owned(),
                    value: toml::Value::Integer(value),
                });
            }
            Ok::<(), SettingError>(())
        };
        int("seed", "seed", self.seed)?;
        int("total_timesteps", "timesteps", self.timesteps)?;
        int("n_envs", "envs", self.envs.map(|v| v as u64))?;
        int("buffer_size", "buffer", self.buffer.map(|v| v as u64))?;
        if let Some(name) = &self.replay {
            let kind = ReplayKind::from_cli_name(name).ok_or_else(|| {
                SettingError::new("replay", name, "expected per-q, per-td or uniform")
            })?;
            out.push(TrainerFlag {
                field: "replay".to_owned(),
                setting: "replay".to_owned(),
                value: toml::Value::String(kind.cli_name().to_owned()),
            });
        }
        Ok(out)
    }
}

/// What the user typed; `None` = not given.
#[derive(Debug, Clone, Default)]
pub struct TrainFlags {
    /// The environment given (map, scenario, planners, preset; the random source is not a
    /// training setting).
    pub env: EnvLayer,
    /// The trainer's settings given one by one.
    pub trainer: Vec<TrainerFlag>,
    /// `config`: a TOML of the trainer's configuration.
    pub config: Option<PathBuf>,
}

/// The `map` of a scenario file (a path relative to the file's folder).
fn scenario_map(file: &Path) -> Result<MapRef, String> {
    let spec = EnvSpec {
        scenario: Some(file.to_path_buf()),
        ..EnvSpec::default()
    };
    spec.map_ref().map_err(|e| {
        format!(
            "{} {}: {e}",
            SettingError::refer("scenario"),
            file.display()
        )
    })
}

/// The resolved settings (not yet validated: see [`TrainSettings::validate`]).
#[derive(Debug, Clone)]
pub struct TrainSettings {
    /// The environment: the given values over the defaults, the map the given one, else the
    /// scenario file's, else the default pillar map.
    pub env: EnvSpec,
    /// Where `map`, `scenario`, `env.global`, `env.local` and `env.preset` came from.
    pub env_sources: BTreeMap<&'static str, Source>,
    /// The trainer's configuration.
    pub trainer: DqnConfig,
    /// Source of every trainer field, by field name.
    pub trainer_sources: BTreeMap<String, Source>,
    /// The trainer flags given, to name them in messages.
    flags: Vec<TrainerFlag>,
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

fn table_of(cfg: &DqnConfig) -> Result<toml::Table, String> {
    toml::Table::try_from(cfg).map_err(|e| format!("serialising the trainer settings: {e}"))
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl TrainSettings {
    /// Defaults, then the config file's keys, then the given flags.
    ///
    /// # Errors
    /// One line naming the file, key or flag at fault.
    pub fn resolve(flags: &TrainFlags) -> Result<Self, String> {
        let (from_file, file_keys) = match &flags.config {
            Some(p) => read_config(p)?,
            None => (DqnConfig::default(), Vec::new()),
        };
        let mut sources: BTreeMap<String, Source> = table_of(&DqnConfig::default())?
            .keys()
            .map(|k| (k.clone(), Source::Default))
            .collect();
        for k in file_keys {
            let path = flags.config.clone().unwrap_or_default();
            sources.insert(k, Source::File(path));
        }
        let mut table = table_of(&from_file)?;
        let mut trainer = from_file;
        for f in &flags.trainer {
            table.insert(f.field.clone(), f.value.clone());
            trainer =
                toml::Value::Table(table.clone())
                    .try_into()
                    .map_err(|e: toml::de::Error| {
                        format!(
                            "{} {}: {}",
                            SettingError::refer(&f.setting),
                            show(&f.value),
                            e.message().trim()
                        )
                    })?;
            sources.insert(f.field.clone(), Source::Flag);
        }
        let given = &flags.env;
        let (map, map_source) = match (&given.map, &given.scenario) {
            (Some(m), _) => (m.clone(), Source::Flag),
            // A scenario file's map is used unless a map is given (a contradiction between
            // the two is an error when the job is built).
            (None, Some(file)) => (scenario_map(file)?, Source::File(file.clone())),
            (None, None) => (MapRef::Pillars(DEFAULT_PILLARS), Source::Default),
        };
        let source = |is_given: bool| {
            if is_given {
                Source::Flag
            } else {
                Source::Default
            }
        };
        let env_sources = BTreeMap::from([
            ("map", map_source),
            ("scenario", source(given.scenario.is_some())),
            ("env.global", source(given.global.is_some())),
            ("env.local", source(given.local.is_some())),
            ("env.preset", source(given.preset.is_some())),
        ]);
        let env = EnvLayer {
            map: Some(map),
            rng: None,
            scenario_set: None,
            ..given.clone()
        }
        .finish();
        Ok(TrainSettings {
            env,
            env_sources,
            trainer,
            trainer_sources: sources,
            flags: flags.trainer.clone(),
        })
    }

    fn source_of(&self, field: &str) -> &Source {
        self.trainer_sources.get(field).unwrap_or(&Source::Default)
    }

    /// Names where a trainer field's value came from: `--envs 5000` or `c.toml: n_envs = 5000`.
    fn origin(&self, field: &str) -> String {
        let value = table_of(&self.trainer)
            .ok()
            .and_then(|t| t.get(field).map(show))
            .unwrap_or_else(|| "(default)".to_owned());
        match self.source_of(field) {
            Source::Flag => {
                let setting = self
                    .flags
                    .iter()
                    .find(|f| f.field == field)
                    .map_or(field, |f| f.setting.as_str());
                format!("{} {value}", SettingError::refer(setting))
            }
            Source::File(p) => format!("{}: {field} = {value}", p.display()),
            Source::Default => format!("{field} = {value} (default)"),
        }
    }

    /// Range checks of the trainer settings (`check`, the trainer's own), naming the flag or
    /// file key at fault.
    ///
    /// # Errors
    /// One line: `--timesteps 0: must be ...` or `c.toml: n_envs = 0: must be ...`.
    pub fn validate(
        &self,
        check: impl Fn(&DqnConfig) -> Result<(), ConfigFault>,
    ) -> Result<(), String> {
        match check(&self.trainer) {
            Ok(()) => Ok(()),
            Err(ConfigFault {
                field: Some(field),
                detail,
            }) => Err(format!("{}: {detail}", self.origin(&field))),
            Err(ConfigFault {
                field: None,
                detail,
            }) => Err(detail),
        }
    }

    /// `[provenance]` of train.resolved.toml: the source of every recorded value, keyed by its
    /// path in the file (`map`, `env.global`, `dqn.seed`, ...).
    pub fn provenance(&self) -> toml::Table {
        let mut t = toml::Table::new();
        let mut put = |k: &str, s: &Source| {
            t.insert(k.to_owned(), toml::Value::String(s.kind().to_owned()));
        };
        for k in ["map", "scenario", "env.global", "env.local", "env.preset"] {
            put(k, self.env_sources.get(k).unwrap_or(&Source::Default));
        }
        for (k, s) in &self.trainer_sources {
            put(&format!("dqn.{k}"), s);
        }
        t
    }

    /// The first trainer value given by a flag or the config file that differs from `saved`.
    pub fn trainer_contradiction(&self, saved: &DqnConfig) -> Option<Contradiction> {
        let (mine, theirs) = (table_of(&self.trainer).ok()?, table_of(saved).ok()?);
        // flags first: they are what the user typed last
        let given = |want: &'static str| {
            self.trainer_sources
                .iter()
                .filter(move |(_, s)| s.kind() == want)
                .map(|(k, _)| k)
        };
        // a field absent from a table is at its default (`learner`, `double_q`, `n_step` and
        // `history` are written only when set, which keeps earlier runs' files unchanged)
        given("flag").chain(given("file")).find_map(|k| {
            let (a, b) = (mine.get(k), theirs.get(k));
            (a != b).then(|| Contradiction {
                given: self.origin(k),
                saved: format!("{k} = {}", b.map_or_else(|| "(default)".to_owned(), show)),
            })
        })
    }
}

/// Parses a trainer configuration TOML; also returns the keys it sets.
fn read_config(p: &Path) -> Result<(DqnConfig, Vec<String>), String> {
    let text = std::fs::read_to_string(p).map_err(|e| format!("⟨config⟩ {}: {e}", p.display()))?;
    let cfg = toml::from_str::<DqnConfig>(&text).map_err(|e| {
        // a value of the wrong type: name its key too (the message names only the type)
        let key = e
            .span()
            .and_then(|s| text.get(..s.start))
            .and_then(|before| before.rsplit('\n').next())
            .and_then(|line| line.split_once('='))
            .map(|(k, _)| k.trim())
            .filter(|k| !k.is_empty());
        let key = key.map(|k| format!("{k}: ")).unwrap_or_default();
        format!("{}: {key}{}", p.display(), e.message().trim())
    })?;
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

    fn check(c: &DqnConfig) -> Result<(), ConfigFault> {
        crate::dqn::check_train_config(c)
    }

    /// A message as the CLI spells it.
    fn cli(text: &str) -> String {
        replan_pomdp::spell_refs(text, &|s| format!("--{s}"))
    }

    fn flag(field: &str, flag: &str, v: i64) -> TrainerFlag {
        TrainerFlag {
            field: field.into(),
            setting: flag.trim_start_matches("--").into(),
            value: toml::Value::Integer(v),
        }
    }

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

    type S = TrainSettings;

    #[test]
    fn the_scenario_files_map_is_used_unless_map_is_given() {
        let dir = tempfile::tempdir().unwrap();
        let sc = dir.path().join("nine.toml");
        std::fs::write(
            &sc,
            "name = \"n\"\nmap = 9\nstart_candidates = [[1.0, 1.0, 0.0]]\ngoal_candidates = [[24.0, 24.0]]\n",
        )
        .unwrap();
        let mut flags = TrainFlags::default();
        flags.env.scenario = Some(sc.clone());
        let s = S::resolve(&flags).unwrap();
        assert_eq!(
            (&s.env.map, &s.env_sources["map"]),
            (&Some(MapRef::Pillars(9)), &Source::File(sc))
        );
        assert_eq!(s.provenance()["map"].as_str(), Some("file"));
        flags.env.map = Some(MapRef::Pillars(16));
        let s = S::resolve(&flags).unwrap();
        assert_eq!(
            (&s.env.map, &s.env_sources["map"]),
            (&Some(MapRef::Pillars(16)), &Source::Flag)
        );
    }

    #[test]
    fn file_beats_default_and_flag_beats_file() {
        let (_d, mut flags) = flags_with_config("seed = 7\ntotal_timesteps = 5000\nn_envs = 4\n");
        let s = S::resolve(&flags).unwrap();
        let t = &s.trainer;
        assert_eq!((t.seed, t.total_timesteps, t.n_envs), (7, 5000, 4));
        assert_eq!(t.buffer_size, 100_000); // default
        let p = s.provenance();
        assert_eq!(p["dqn.seed"].as_str(), Some("file"));
        assert_eq!(p["dqn.buffer_size"].as_str(), Some("default"));
        assert_eq!(p["map"].as_str(), Some("default"));
        flags.trainer.push(flag("seed", "--seed", 3));
        flags.env.map = Some(MapRef::Pillars(9));
        let s = S::resolve(&flags).unwrap();
        assert_eq!((s.trainer.seed, s.trainer.total_timesteps), (3, 5000));
        let p = s.provenance();
        assert_eq!(p["dqn.seed"].as_str(), Some("flag"));
        assert_eq!(p["dqn.total_timesteps"].as_str(), Some("file"));
        assert_eq!(p["map"].as_str(), Some("flag"));
        assert_eq!(s.env.map, Some(MapRef::Pillars(9)));
    }

    #[test]
    fn errors_name_the_flag_or_the_file_key() {
        let flags = TrainFlags {
            trainer: vec![flag("total_timesteps", "--timesteps", 0)],
            ..TrainFlags::default()
        };
        let e = cli(&S::resolve(&flags).unwrap().validate(check).unwrap_err());
        assert!(e.starts_with("--timesteps 0: must be"), "{e}");
        let (_d, flags) = flags_with_config("n_envs = 100000\n");
        let e = S::resolve(&flags).unwrap().validate(check).unwrap_err();
        assert!(
            e.contains("c.toml: n_envs = 100000: must be between"),
            "{e}"
        );
        let (_d, flags) = flags_with_config("lerning_rate = 1.0\n");
        let e = S::resolve(&flags).unwrap_err();
        assert!(e.contains("c.toml") && e.contains("lerning_rate"), "{e}");
        // a flag value the field cannot hold names the flag
        let flags = TrainFlags {
            trainer: vec![flag("n_envs", "--envs", -1)],
            ..TrainFlags::default()
        };
        let e = cli(&S::resolve(&flags).unwrap_err());
        assert!(e.starts_with("--envs -1: "), "{e}");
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
            S::resolve(&flags).unwrap().trainer_contradiction(&saved),
            None
        );
        flags.trainer.push(flag("seed", "--seed", 2));
        let c = S::resolve(&flags)
            .unwrap()
            .trainer_contradiction(&saved)
            .unwrap();
        assert_eq!(
            cli(&c.to_string()),
            "--seed 2 contradicts the saved run (seed = 1)"
        );
        // the RL controls are left out of a table at their defaults, and still contradict
        let (_d, flags) = flags_with_config("n_step = 3\n");
        let c = S::resolve(&flags)
            .unwrap()
            .trainer_contradiction(&DqnConfig::default())
            .unwrap();
        assert!(
            c.to_string()
                .ends_with("c.toml: n_step = 3 contradicts the saved run (n_step = (default))"),
            "{c}"
        );
        let saved = DqnConfig {
            history: 2,
            ..DqnConfig::default()
        };
        let (_d, flags) = flags_with_config("history = 0\n");
        let c = S::resolve(&flags).unwrap().trainer_contradiction(&saved);
        assert!(c.unwrap().to_string().contains("(history = 2)"));
    }

    #[test]
    fn the_rl_controls_are_validated_naming_the_file_and_field() {
        for (text, want) in [
            (
                "n_step = 0\n",
                "c.toml: n_step = 0: must be between 1 and 100",
            ),
            ("history = 40\n", "c.toml: history = 40: must be <= 32"),
        ] {
            let (_d, flags) = flags_with_config(text);
            let e = S::resolve(&flags).unwrap().validate(check).unwrap_err();
            assert!(e.ends_with(want), "{e}");
            assert_eq!(e.lines().count(), 1);
        }
        let (_d, flags) = flags_with_config("double_q = 1\n");
        let e = S::resolve(&flags).unwrap_err();
        assert!(e.contains("c.toml: double_q: invalid type"), "{e}");
        let (_d, flags) = flags_with_config("double_q = true\nn_step = 3\nhistory = 3\n");
        let s = S::resolve(&flags).unwrap();
        s.validate(check).unwrap();
        assert!(s.trainer.double_q && s.trainer.n_step == 3 && s.trainer.history == 3);
        assert_eq!(s.provenance()["dqn.n_step"].as_str(), Some("file"));
    }
}
