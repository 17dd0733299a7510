//! Settings precedence: built-in default < config or scenario file < a flag the user gave, in
//! one place ([`Settings::pick`]), and the record of every value used and where it came from
//! (the `[settings]` table of `config.resolved.toml`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use replan_pomdp::{EnvLayer, EnvSpec};
use serde::{Serialize, Serializer};

/// Where a setting's value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The built-in default.
    Default,
    /// A file: a config, scenario or experiment file.
    File(PathBuf),
    /// A flag the user gave.
    Flag,
}

impl Source {
    /// `default`, `file` or `flag` (without the file's path).
    pub fn kind(&self) -> &'static str {
        match self {
            Source::Default => "default",
            Source::File(_) => "file",
            Source::Flag => "flag",
        }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Default => f.write_str("default"),
            Source::File(p) => write!(f, "file {}", p.display()),
            Source::Flag => f.write_str("flag"),
        }
    }
}

impl Serialize for Source {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One setting: the value used and its source.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// The value (as TOML).
    pub value: toml::Value,
    /// Where it came from.
    pub from: Source,
}

/// The settings of a run by name (sorted, so the record is deterministic).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[serde(transparent)]
pub struct Settings(BTreeMap<String, Setting>);

impl Settings {
    /// Records `value` of `name` as coming from `from`.
    pub fn record(&mut self, name: &str, value: &impl Serialize, from: Source) {
        // A value TOML cannot hold (none of ours) is recorded as its debug-free string form.
        let value = toml::Value::try_from(value)
            .unwrap_or_else(|e| toml::Value::String(format!("<not representable: {e}>")));
        self.0.insert(name.to_owned(), Setting { value, from });
    }

    /// The precedence rule: the flag if the user gave it, else the file's value if the file has
    /// one, else the default. Records the choice under `name`.
    pub fn pick<T: Serialize>(
        &mut self,
        name: &str,
        flag: Option<T>,
        file: Option<(T, PathBuf)>,
        default: T,
    ) -> T {
        let (value, from) = match (flag, file) {
            (Some(v), _) => (v, Source::Flag),
            (None, Some((v, path))) => (v, Source::File(path)),
            (None, None) => (default, Source::Default),
        };
        self.record(name, &value, from);
        value
    }

    /// Records the planners, preset and random source of `spec`, each from `given` (the user's
    /// layer) if it has it, else from `file` if that gave the rest, else the default.
    pub fn record_env(&mut self, given: &EnvLayer, file: Option<&Path>, spec: &EnvSpec) {
        let from = |is_given: bool, in_file: bool| match (is_given, file) {
            (true, _) => Source::Flag,
            (false, Some(f)) if in_file => Source::File(f.to_path_buf()),
            _ => Source::Default,
        };
        self.record(
            "global",
            &spec.global.to_string(),
            from(given.global.is_some(), false),
        );
        self.record(
            "local",
            &spec.local.to_string(),
            from(given.local.is_some(), false),
        );
        self.record(
            "preset",
            &spec.preset.to_string(),
            from(given.preset.is_some(), false),
        );
        self.record(
            "rng",
            &spec.rng.to_string(),
            from(given.rng.is_some(), true),
        );
    }

    /// The recorded setting of `name`.
    pub fn get(&self, name: &str) -> Option<&Setting> {
        self.0.get(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_beats_file_beats_default_and_each_source_is_recorded() {
        let mut s = Settings::default();
        let f = || Some((7u64, PathBuf::from("c.toml")));
        assert_eq!(s.pick("a", Some(1u64), f(), 0), 1);
        assert_eq!(s.pick("b", None, f(), 0), 7);
        assert_eq!(s.pick("c", None::<u64>, None, 5), 5);
        assert_eq!(s.get("a").unwrap().from, Source::Flag);
        assert_eq!(s.get("b").unwrap().from, Source::File("c.toml".into()));
        assert_eq!(s.get("c").unwrap().from, Source::Default);
        #[derive(Serialize)]
        struct Doc<'a> {
            settings: &'a Settings,
        }
        let text = toml::to_string(&Doc { settings: &s }).unwrap();
        assert!(
            text.contains("value = 7") && text.contains("from = \"file c.toml\""),
            "{text}"
        );
        assert!(
            text.contains("from = \"flag\"") && text.contains("from = \"default\""),
            "{text}"
        );
    }
}
