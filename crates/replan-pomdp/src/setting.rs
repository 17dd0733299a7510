//! Input errors that name a setting (`strategy`, `map`, `threads`), not a front end's spelling of
//! it: the CLI shows `--strategy x: ...`, the Python package `strategy x: ...`. A library message
//! refers to a setting as `⟨strategy⟩` ([`SettingError::refer`]); every front end passes the
//! messages it shows through [`spell_refs`] with its own spelling, in one place.

use std::fmt;

/// Open and close a reference to a setting inside a message (mathematical angle brackets, which
/// no map, file or strategy name here contains).
pub const OPEN: char = '⟨';
/// See [`OPEN`].
pub const CLOSE: char = '⟩';

/// A setting whose value is not allowed: the setting's name, the value as given (if the
/// message is about one) and what is wrong or expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SettingError {
    /// The setting, as the library names it (`strategy`, `continue_with`, `out`).
    pub setting: &'static str,
    /// The value at fault, as given.
    pub value: Option<String>,
    /// What is wrong and what is expected; may refer to other settings.
    pub problem: String,
}

impl SettingError {
    /// `setting`'s `value` is wrong: `problem`.
    pub fn new(
        setting: &'static str,
        value: impl fmt::Display,
        problem: impl Into<String>,
    ) -> Self {
        Self {
            setting,
            value: Some(value.to_string()),
            problem: problem.into(),
        }
    }

    /// `setting` is wrong (no single value to show): `problem`.
    pub fn bare(setting: &'static str, problem: impl Into<String>) -> Self {
        Self {
            setting,
            value: None,
            problem: problem.into(),
        }
    }

    /// A setting, mentioned in a message; each front end spells it its own way.
    pub fn refer(setting: &str) -> String {
        format!("{OPEN}{setting}{CLOSE}")
    }

    /// The message with every setting spelled by `name`.
    pub fn spelled(&self, name: &dyn Fn(&str) -> String) -> String {
        spell_refs(&self.to_string(), name)
    }

    /// The same error about `setting` instead (a front end's own grouping of settings).
    pub fn for_setting(mut self, setting: &'static str) -> Self {
        self.setting = setting;
        self
    }
}

/// Replaces every [`SettingError::refer`] mark in `text` by `name(setting)`.
pub fn spell_refs(text: &str, name: &dyn Fn(&str) -> String) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(a) = rest.find(OPEN) {
        out.push_str(&rest[..a]);
        let after = &rest[a + OPEN.len_utf8()..];
        match after.find(CLOSE) {
            Some(b) => {
                out.push_str(&name(&after[..b]));
                rest = &after[b + CLOSE.len_utf8()..];
            }
            None => {
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// With the setting references unspelled (`⟨strategy⟩ dqn: needs ⟨model⟩`).
impl fmt::Display for SettingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let setting = Self::refer(self.setting);
        match &self.value {
            Some(v) => write!(f, "{setting} {v}: {}", self.problem),
            None => write!(f, "{setting}: {}", self.problem),
        }
    }
}

impl std::error::Error for SettingError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_ends_spell_the_setting_and_its_references() {
        let e = SettingError::new(
            "strategy",
            "dqn",
            format!("needs {} (a model file)", SettingError::refer("model")),
        );
        let flag = |s: &str| format!("--{}", s.replace('_', "-"));
        assert_eq!(
            e.spelled(&flag),
            "--strategy dqn: needs --model (a model file)"
        );
        assert_eq!(
            e.spelled(&|s| s.to_owned()),
            "strategy dqn: needs model (a model file)"
        );
        assert_eq!(
            e.to_string(),
            "⟨strategy⟩ dqn: needs ⟨model⟩ (a model file)"
        );
        let e = SettingError::bare("continue_with", "expected one strategy");
        assert_eq!(e.spelled(&flag), "--continue-with: expected one strategy");
        // an unclosed mark is dropped, the text kept
        assert_eq!(spell_refs("a ⟨b", &flag), "a b");
    }
}
