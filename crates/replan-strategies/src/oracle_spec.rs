//! The hindsight oracle's name: `oracle[:continue=P][:horizon=H]`, P a strategy name (default
//! `time-based`), H POMDP steps per branch (default: to the episode's end). `:` separates the
//! options because strategy lists are split at commas; P's own parameters follow it
//! (`oracle:continue=stuck-based:stuck_time=5:horizon=50`). The oracle itself (it forks the
//! episode) is `replan-eval`'s.

use crate::spec::SpecError;

fn bad(name: &str, message: impl Into<String>) -> SpecError {
    SpecError::Param {
        strategy: name.to_owned(),
        message: message.into(),
    }
}

/// The oracle's options.
const KEYS: [&str; 2] = ["continue", "horizon"];

/// `part` starts one of the oracle's own options (it ends the continuation's parameters).
fn is_key(part: &str) -> bool {
    part.split_once('=').is_some_and(|(k, _)| KEYS.contains(&k))
}

/// The oracle's continuation when none is named.
pub const DEFAULT_CONTINUATION: &str = "time-based";

/// A parsed `oracle...` strategy name.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct OracleSpec {
    /// The continuation policy's strategy name.
    pub continuation: String,
    /// POMDP steps per branch, the forced first step included; `None`: to the episode's end.
    pub horizon: Option<u32>,
}

impl OracleSpec {
    /// `None` when `name` is not an oracle name; `Some(Err(reason))` when it is one but malformed.
    pub fn parse(name: &str) -> Option<Result<OracleSpec, SpecError>> {
        let mut parts = name.split(':');
        if parts.next() != Some("oracle") {
            return None;
        }
        let mut spec = OracleSpec {
            continuation: DEFAULT_CONTINUATION.to_owned(),
            horizon: None,
        };
        let mut parts = parts.peekable();
        let mut seen: Vec<&str> = Vec::new();
        while let Some(part) = parts.next() {
            let (key, value) = part.split_once('=').unwrap_or((part, ""));
            if KEYS.contains(&key) {
                // A repeated key would silently win over the first one.
                if seen.contains(&key) {
                    return Some(Err(bad(
                        name,
                        format!("{key}= given twice (each option at most once)"),
                    )));
                }
                seen.push(key);
            }
            match key {
                "continue" if !value.is_empty() && !value.starts_with("oracle") => {
                    // The continuation's own parameters follow it (`stuck-based:stuck_time=5`).
                    let mut name = value.to_owned();
                    while let Some(p) = parts.next_if(|p| !is_key(p)) {
                        name.push(':');
                        name.push_str(p);
                    }
                    spec.continuation = name;
                }
                "continue" => {
                    return Some(Err(bad(
                        name,
                        "continue= expects a strategy name other than an oracle",
                    )));
                }
                "horizon" => match value.parse::<u32>() {
                    Ok(h) if h >= 1 => spec.horizon = Some(h),
                    _ => {
                        return Some(Err(bad(
                            name,
                            format!("horizon= expects a number of POMDP steps >= 1, got {value:?}"),
                        )));
                    }
                },
                _ => {
                    return Some(Err(bad(
                        name,
                        format!(
                            "unknown option {part:?}; expected continue=STRATEGY or horizon=STEPS"
                        ),
                    )));
                }
            }
        }
        Some(Ok(spec))
    }

    /// The canonical name (tables and CSV): `oracle:continue=P` plus `:horizon=H` when set.
    pub fn name(&self) -> String {
        match self.horizon {
            None => format!("oracle:continue={}", self.continuation),
            Some(h) => format!("oracle:continue={}:horizon={h}", self.continuation),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_round_trip() {
        assert!(OracleSpec::parse("time-based").is_none());
        assert!(OracleSpec::parse("oracles").is_none());
        let s = OracleSpec::parse("oracle").unwrap().unwrap();
        assert_eq!(s.continuation, "time-based");
        assert_eq!(s.horizon, None);
        assert_eq!(s.name(), "oracle:continue=time-based");
        let s = OracleSpec::parse("oracle:continue=no-replan:horizon=50")
            .unwrap()
            .unwrap();
        assert_eq!(
            (s.continuation.as_str(), s.horizon),
            ("no-replan", Some(50))
        );
        assert_eq!(s.name(), "oracle:continue=no-replan:horizon=50");
        assert_eq!(OracleSpec::parse(&s.name()).unwrap().unwrap(), s);
        let s = OracleSpec::parse("oracle:continue=stuck-based:stuck_time=5:horizon=7")
            .unwrap()
            .unwrap();
        assert_eq!(
            (s.continuation.as_str(), s.horizon),
            ("stuck-based:stuck_time=5", Some(7))
        );
        assert_eq!(OracleSpec::parse(&s.name()).unwrap().unwrap(), s);
        for bad in [
            "oracle:horizon=0",
            "oracle:horizon=x",
            "oracle:continue=",
            "oracle:continue=oracle",
            "oracle:depth=2",
            "oracle:horizon=5:horizon=6",
            "oracle:continue=no-replan:continue=time-based",
            "oracle:continue=stuck-based:stuck_time=5:horizon=3:continue=no-replan",
        ] {
            assert!(matches!(OracleSpec::parse(bad), Some(Err(_))), "{bad}");
        }
        let e = OracleSpec::parse("oracle:horizon=5:horizon=6")
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("horizon= given twice"), "{e}");
    }
}
