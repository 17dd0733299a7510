//! The one parser of strategy names with parameters, shared by the CLI, experiment files and
//! every other front end.
//!
//! Forms: a rule name with optional parameters (`time-based`, `stuck-based:stuck_time=5`), a
//! Nav2 trigger with optional parameters
//! (`nav2-rate:hz=2`, `nav2-speed:min_rate=0.2,max_speed=1.0`), or a Nav2 behaviour tree
//! (`bt:trees/my_tree.xml`). In TOML the same is a string or a table
//! (`{ strategy = "nav2-rate", hz = 2.0 }`, `{ strategy = "bt", file = "my_tree.xml" }`).
//! Parameters take Nav2's port names; their defaults are the values of Nav2's shipped trees
//! (docs/nav2.md). [`StrategySpec`]'s `Display` is canonical (parameters at their default are
//! left out) and parses back to an equal value.
//!
//! ```
//! use replan_pomdp::ReplanPolicy;
//! use replan_strategies::StrategySpec;
//! let s: StrategySpec = "nav2-rate:hz=2.0".parse().unwrap();
//! assert_eq!(s.to_string(), "nav2-rate:hz=2");
//! assert_eq!(s.param("hz"), Some(2.0));
//! assert!("nav2-rate:hz=0".parse::<StrategySpec>().unwrap_err().to_string().contains("hz"));
//! let policy = s.build().unwrap();
//! assert_eq!(policy.name(), "nav2-rate:hz=2");
//! ```
//!
//! `dqn` (needs a model file) and other learned or oracle strategies are not parsed here.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::bt::{self, BtError};
use crate::lookahead::{Lookahead, LookaheadSpec};
use crate::nav2::{Bound, BtPolicy, Nav2Kind, NodeSpec, Param};
use crate::rules::{ALL_BUILTIN, build_rule_with, rule_params};
use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// A strategy with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum StrategySpec {
    /// A rule strategy of the paper, or `random`; `values` follow [`rule_params`].
    Rule {
        name: &'static str,
        values: Vec<f64>,
    },
    /// A Nav2 trigger; `values` follow [`Nav2Kind::params`].
    Nav2 { kind: Nav2Kind, values: Vec<f64> },
    /// A Nav2 behaviour-tree file, as written.
    Bt(PathBuf),
    /// A lookahead (docs/metrics.md §6); its continuation is canonical.
    Lookahead(Box<LookaheadSpec>),
}

/// A strategy string or table that does not parse or validate (one line).
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("unknown strategy {name:?} (expected one of {})", StrategySpec::names().join(", "))]
    Unknown { name: String },
    #[error("{strategy}: {message}")]
    Param { strategy: String, message: String },
    #[error(transparent)]
    Bt(#[from] BtError),
}

fn param_err(strategy: &str, message: impl Into<String>) -> SpecError {
    SpecError::Param {
        strategy: strategy.to_owned(),
        message: message.into(),
    }
}

impl StrategySpec {
    /// Every name this parser accepts (`bt` takes `:FILE`).
    pub fn names() -> Vec<&'static str> {
        let mut v: Vec<&'static str> = ALL_BUILTIN.to_vec();
        v.extend(Nav2Kind::ALL.iter().map(|k| k.name()));
        v.push("bt:FILE.xml");
        v.push("lookahead:belief=truth|visible|tracked|none");
        v
    }

    /// The strategy's name without parameters (`nav2-rate`, `bt`).
    pub fn name(&self) -> &'static str {
        match self {
            StrategySpec::Rule { name, .. } => name,
            StrategySpec::Nav2 { kind, .. } => kind.name(),
            StrategySpec::Bt(_) => "bt",
            StrategySpec::Lookahead(_) => "lookahead",
        }
    }

    /// A Nav2 trigger with its default parameters.
    pub fn nav2_default(kind: Nav2Kind) -> StrategySpec {
        StrategySpec::Nav2 {
            kind,
            values: kind.params().iter().map(|p| p.default).collect(),
        }
    }

    /// The row label of tables: the canonical form, with only the file name of a tree.
    pub fn label(&self) -> String {
        match self {
            StrategySpec::Bt(p) => format!(
                "bt:{}",
                p.file_name()
                    .map_or_else(|| p.to_string_lossy(), |f| f.to_string_lossy())
            ),
            _ => self.to_string(),
        }
    }

    /// A rule with its default parameters; `None` for an unknown rule name.
    pub fn rule(name: &str) -> Option<StrategySpec> {
        let name = *ALL_BUILTIN.iter().find(|r| **r == name)?;
        Some(StrategySpec::Rule {
            name,
            values: rule_params(name).iter().map(|p| p.default).collect(),
        })
    }

    /// The parameters this strategy takes (none for a tree file).
    pub fn params(&self) -> &'static [Param] {
        match self {
            StrategySpec::Rule { name, .. } => rule_params(name),
            StrategySpec::Nav2 { kind, .. } => kind.params(),
            StrategySpec::Bt(_) | StrategySpec::Lookahead(_) => &[],
        }
    }

    fn values(&self) -> &[f64] {
        match self {
            StrategySpec::Rule { values, .. } | StrategySpec::Nav2 { values, .. } => values,
            StrategySpec::Bt(_) | StrategySpec::Lookahead(_) => &[],
        }
    }

    /// A parameter's value (defaults included); `None` for an unknown key.
    pub fn param(&self, key: &str) -> Option<f64> {
        self.params()
            .iter()
            .position(|p| p.name == key)
            .map(|i| self.values()[i])
    }

    /// The same strategy with `key` set to `value`, validated.
    ///
    /// # Errors
    /// An unknown key, a value out of its bound, or a failed cross-parameter check.
    pub fn with_param(&self, key: &str, value: f64) -> Result<StrategySpec, SpecError> {
        self.with_params(&[(key, value)])
    }

    /// The same strategy with every `(key, value)` set, then validated: each value against
    /// its bound, and the checks across parameters (`min_speed` below `max_speed` ...) once,
    /// after all keys are set, so that neither key is checked against the other's default.
    ///
    /// # Errors
    /// An unknown or repeated key, a value out of its bound, or a failed cross-parameter
    /// check.
    pub fn with_params<K: AsRef<str>>(
        &self,
        pairs: &[(K, f64)],
    ) -> Result<StrategySpec, SpecError> {
        let params = self.params();
        if params.is_empty() {
            return Err(param_err(self.name(), "takes no parameters"));
        }
        let mut values = self.values().to_vec();
        let mut seen: Vec<&str> = Vec::new();
        for (key, value) in pairs {
            let key = key.as_ref();
            let Some(i) = params.iter().position(|p| p.name == key) else {
                return Err(param_err(
                    self.name(),
                    format!(
                        "unknown parameter {key:?} (expected {})",
                        param_names(params)
                    ),
                ));
            };
            if seen.contains(&key) {
                return Err(param_err(self.name(), format!("{key} given twice")));
            }
            seen.push(key);
            check_bound(self.name(), key, *value, params[i].bound)?;
            values[i] = *value;
        }
        Ok(match self {
            StrategySpec::Nav2 { kind, .. } => {
                kind.check(&values).map_err(|m| param_err(kind.name(), m))?;
                StrategySpec::Nav2 {
                    kind: *kind,
                    values,
                }
            }
            StrategySpec::Rule { name, .. } => StrategySpec::Rule { name, values },
            StrategySpec::Bt(_) | StrategySpec::Lookahead(_) => {
                unreachable!("takes no numeric parameters")
            }
        })
    }

    /// The behaviour-tree files the strategy reads (a lookahead continues with a rule only).
    pub fn files(&self) -> Vec<PathBuf> {
        match self {
            StrategySpec::Bt(p) => vec![p.clone()],
            StrategySpec::Lookahead(_) | StrategySpec::Rule { .. } | StrategySpec::Nav2 { .. } => {
                Vec::new()
            }
        }
    }

    /// A relative tree path taken from `base` (an experiment's folder); others unchanged.
    pub fn relative_to(&self, base: &Path) -> StrategySpec {
        match self {
            StrategySpec::Bt(p) if p.is_relative() => StrategySpec::Bt(base.join(p)),
            StrategySpec::Lookahead(l) => match l.continuation.parse::<StrategySpec>() {
                Ok(p @ StrategySpec::Bt(_)) => {
                    let mut l = l.clone();
                    l.continuation = p.relative_to(base).to_string();
                    StrategySpec::Lookahead(l)
                }
                _ => self.clone(),
            },
            s => s.clone(),
        }
    }

    /// Reads what the policy needs once (a tree file), for building one policy per worker.
    ///
    /// # Errors
    /// A tree file that cannot be read or imported.
    pub fn prepare(&self) -> Result<Prepared, SpecError> {
        Ok(match self {
            StrategySpec::Rule { name, values } => Prepared {
                kind: PreparedKind::Rule {
                    name,
                    values: values.clone(),
                    label: self.to_string(),
                },
                ignored: Vec::new(),
            },
            StrategySpec::Nav2 { kind, values } => Prepared {
                kind: PreparedKind::Tree(BtPolicy::new(self.to_string(), kind.tree(values))),
                ignored: Vec::new(),
            },
            StrategySpec::Bt(path) => {
                let imported = bt::import_file(path)?;
                Prepared {
                    kind: PreparedKind::Tree(BtPolicy::new(self.label(), imported.tree)),
                    ignored: imported.ignored,
                }
            }
            StrategySpec::Lookahead(l) => {
                let continuation = l.continuation.parse::<StrategySpec>()?.prepare()?;
                Prepared {
                    ignored: continuation.ignored.clone(),
                    kind: PreparedKind::Lookahead {
                        spec: l.clone(),
                        continuation: Box::new(continuation),
                    },
                }
            }
        })
    }

    /// One policy.
    ///
    /// # Errors
    /// As [`StrategySpec::prepare`].
    pub fn build(&self) -> Result<Box<dyn ReplanPolicy>, SpecError> {
        Ok(self.prepare()?.build())
    }

    /// The behaviour tree of a Nav2 strategy (`None` for rules and files).
    pub fn tree(&self) -> Option<NodeSpec> {
        match self {
            StrategySpec::Nav2 { kind, values } => Some(kind.tree(values)),
            _ => None,
        }
    }
}

/// A strategy ready to build policies from (see [`StrategySpec::prepare`]).
#[derive(Debug, Clone)]
pub struct Prepared {
    kind: PreparedKind,
    ignored: Vec<String>,
}

#[derive(Debug, Clone)]
enum PreparedKind {
    Rule {
        name: &'static str,
        values: Vec<f64>,
        label: String,
    },
    Tree(BtPolicy),
    Lookahead {
        spec: Box<LookaheadSpec>,
        continuation: Box<Prepared>,
    },
}

impl Prepared {
    /// A fresh policy.
    pub fn build(&self) -> Box<dyn ReplanPolicy> {
        match &self.kind {
            PreparedKind::Rule {
                name,
                values,
                label,
            } => {
                let inner = build_rule_with(name, values)
                    .unwrap_or_else(|| Box::new(crate::rules::NoReplan));
                if label == name {
                    inner
                } else {
                    Box::new(Labelled {
                        label: label.clone(),
                        inner,
                    })
                }
            }
            PreparedKind::Tree(p) => Box::new(p.clone()),
            PreparedKind::Lookahead { spec, continuation } => {
                // The parser admits only rules as P, and every rule can be copied.
                match Lookahead::new((**spec).clone(), continuation.build()) {
                    Some(l) => Box::new(l),
                    None => continuation.build(),
                }
            }
        }
    }

    /// Nodes of an imported tree that play no part in when to replan (listed once each).
    pub fn ignored(&self) -> &[String] {
        &self.ignored
    }
}

/// A rule with non-default parameters, named by its canonical string in tables and traces.
struct Labelled {
    label: String,
    inner: Box<dyn ReplanPolicy>,
}

impl ReplanPolicy for Labelled {
    fn name(&self) -> String {
        self.label.clone()
    }
    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        self.inner.act(ctx)
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(Labelled {
            label: self.label.clone(),
            inner: self.inner.box_clone()?,
        }))
    }
}

fn param_names(params: &[Param]) -> String {
    let v: Vec<String> = params
        .iter()
        .map(|p| format!("{} ({}, default {})", p.name, p.about, p.default))
        .collect();
    v.join(", ")
}

fn check_bound(strategy: &str, key: &str, v: f64, bound: Bound) -> Result<(), SpecError> {
    let ok = v.is_finite()
        && match bound {
            Bound::Positive => v > 0.0,
            Bound::NonNegative => v >= 0.0,
        };
    if ok {
        Ok(())
    } else {
        let want = match bound {
            Bound::Positive => "a finite number > 0",
            Bound::NonNegative => "a finite number >= 0",
        };
        Err(param_err(strategy, format!("{key}={v}: expected {want}")))
    }
}

/// Splits a comma list of strategies (the CLI's `--strategy`); `key=value` items belong to the
/// strategy before them (`nav2-speed:min_rate=0.2,max_speed=1,time-based` is two strategies).
pub fn split_strategies(arg: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for t in arg.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match out.last_mut() {
            Some(prev) if t.contains('=') && !t.contains(':') && prev.contains(':') => {
                prev.push(',');
                prev.push_str(t);
            }
            _ => out.push(t.to_owned()),
        }
    }
    out
}

impl FromStr for StrategySpec {
    type Err = SpecError;

    fn from_str(s: &str) -> Result<StrategySpec, SpecError> {
        let s = s.trim();
        let (name, rest) = match s.split_once(':') {
            Some((n, r)) => (n.trim(), Some(r.trim())),
            None => (s, None),
        };
        if name == "lookahead" {
            return parse_lookahead(s);
        }
        if name == "bt" {
            return match rest {
                Some(f) if !f.is_empty() => Ok(StrategySpec::Bt(PathBuf::from(f))),
                _ => Err(param_err(
                    "bt",
                    "expected bt:FILE.xml (a Nav2 behaviour tree)",
                )),
            };
        }
        let spec = match (StrategySpec::rule(name), Nav2Kind::from_name(name)) {
            (Some(rule), _) => rule,
            (None, Some(kind)) => StrategySpec::nav2_default(kind),
            (None, None) => {
                return Err(SpecError::Unknown {
                    name: name.to_owned(),
                });
            }
        };
        let pairs = numeric_items(spec.name(), rest.unwrap_or(""))?;
        if pairs.is_empty() {
            return Ok(spec);
        }
        spec.with_params(&pairs)
    }
}

/// The `key=value` items after `name:` of a rule or Nav2 spelling, as written (trimmed).
fn param_items<'s>(strategy: &str, rest: &'s str) -> Result<Vec<(&'s str, &'s str)>, SpecError> {
    rest.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|item| {
            item.split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| param_err(strategy, format!("{item:?}: expected key=value")))
        })
        .collect()
}

/// [`param_items`] with their values as numbers.
fn numeric_items(strategy: &str, rest: &str) -> Result<Vec<(String, f64)>, SpecError> {
    param_items(strategy, rest)?
        .into_iter()
        .map(|(k, v)| {
            v.parse()
                .map(|x| (k.to_owned(), x))
                .map_err(|_| param_err(strategy, format!("{k}={v}: expected a number")))
        })
        .collect()
}

/// The parameter keys written in a strategy string (`nav2-rate:hz=3` gives `hz`): what the
/// user fixed, as opposed to defaults. Empty for other spellings or malformed items.
pub fn written_params(s: &str) -> Vec<String> {
    match s.trim().split_once(':') {
        Some((name, rest)) if name.trim() != "bt" && name.trim() != "lookahead" => {
            param_items(name.trim(), rest)
                .map(|v| v.into_iter().map(|(k, _)| k.to_owned()).collect())
                .unwrap_or_default()
        }
        _ => Vec::new(),
    }
}

/// A `lookahead:...` name with its continuation checked and made canonical.
fn parse_lookahead(s: &str) -> Result<StrategySpec, SpecError> {
    let mut l = match LookaheadSpec::parse(s) {
        Some(r) => r?,
        None => return Err(param_err("lookahead", "expected lookahead:belief=...")),
    };
    let p: StrategySpec = l.continuation.parse().map_err(|e| match e {
        SpecError::Unknown { name } => param_err(
            "lookahead",
            format!(
                "continue={name} is unknown (expected one of {})",
                ALL_BUILTIN.join(", ")
            ),
        ),
        e => param_err("lookahead", format!("continue={e}")),
    })?;
    // Branches copy P mid-episode; a behaviour tree's node state cannot be copied.
    if !matches!(p, StrategySpec::Rule { .. }) {
        return Err(param_err(
            "lookahead",
            format!(
                "continue={p}: expected a rule strategy (one of {})",
                ALL_BUILTIN.join(", ")
            ),
        ));
    }
    l.continuation = p.to_string();
    Ok(StrategySpec::Lookahead(Box::new(l)))
}

impl fmt::Display for StrategySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StrategySpec::Bt(p) => write!(f, "bt:{}", p.display()),
            StrategySpec::Lookahead(l) => write!(f, "{l}"),
            StrategySpec::Rule { .. } | StrategySpec::Nav2 { .. } => {
                f.write_str(self.name())?;
                let mut sep = ':';
                for (p, v) in self.params().iter().zip(self.values()) {
                    if *v != p.default {
                        write!(f, "{sep}{}={v}", p.name)?;
                        sep = ',';
                    }
                }
                Ok(())
            }
        }
    }
}

/// Serialised as its canonical string.
impl Serialize for StrategySpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A string (`"nav2-rate:hz=2"`) or a table (`{ strategy = "nav2-rate", hz = 2.0 }`,
/// `{ strategy = "bt", file = "tree.xml" }`).
impl<'de> Deserialize<'de> for StrategySpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = StrategySpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a strategy name or a table {strategy = \"NAME\", PARAM = VALUE ...}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<StrategySpec, E> {
                v.parse().map_err(E::custom)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<StrategySpec, A::Error> {
                let mut name: Option<String> = None;
                let mut file: Option<String> = None;
                let mut params: Vec<(String, f64)> = Vec::new();
                while let Some(k) = m.next_key::<String>()? {
                    match k.as_str() {
                        "strategy" => name = Some(m.next_value()?),
                        "file" => file = Some(m.next_value()?),
                        _ => {
                            let v: f64 = m.next_value().map_err(|e: A::Error| {
                                de::Error::custom(format!("{k}: expected a number ({e})"))
                            })?;
                            params.push((k, v));
                        }
                    }
                }
                table_to_spec(name, file, params).map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// The table form's fields: `strategy`, `file` (trees) and Nav2 parameters.
fn table_to_spec(
    name: Option<String>,
    file: Option<String>,
    params: Vec<(String, f64)>,
) -> Result<StrategySpec, SpecError> {
    let name = name.ok_or_else(|| param_err("strategy table", "missing `strategy = \"NAME\"`"))?;
    if name == "bt" {
        if let Some((k, _)) = params.first() {
            return Err(param_err(
                "bt",
                format!("unknown field {k:?} (expected file)"),
            ));
        }
        let f = file.ok_or_else(|| param_err("bt", "missing `file = \"TREE.xml\"`"))?;
        return format!("bt:{f}").parse();
    }
    if file.is_some() {
        return Err(param_err(&name, "`file` is only for strategy = \"bt\""));
    }
    let written = written_params(&name);
    if params.is_empty() || written.is_empty() {
        let spec: StrategySpec = name.parse()?;
        return if params.is_empty() {
            Ok(spec)
        } else {
            spec.with_params(&params)
        };
    }
    // Parameters in the name (`strategy = "nav2-speed:min_speed=0.5"`) and in the table are
    // set together, then checked once; a key in both is given twice.
    let (bare, rest) = name.split_once(':').unwrap_or((&name, ""));
    let spec: StrategySpec = bare.trim().parse()?;
    if let Some((k, _)) = params.iter().find(|(k, _)| written.contains(k)) {
        return Err(param_err(
            spec.name(),
            format!("{k} given twice (in `strategy` and as a field)"),
        ));
    }
    let mut pairs = numeric_items(spec.name(), rest)?;
    pairs.extend(params);
    spec.with_params(&pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_stay_with_their_strategy() {
        assert_eq!(
            split_strategies("nav2-speed:min_rate=0.2,max_speed=1, time-based,nav2-rate:hz=2"),
            [
                "nav2-speed:min_rate=0.2,max_speed=1",
                "time-based",
                "nav2-rate:hz=2"
            ]
        );
        assert_eq!(split_strategies("all,dqn"), ["all", "dqn"]);
    }

    fn err(s: &str) -> String {
        s.parse::<StrategySpec>().unwrap_err().to_string()
    }

    #[test]
    fn parses_and_round_trips() {
        for s in [
            "time-based",
            "nav2-rate",
            "nav2-rate:hz=2",
            "nav2-speed:min_rate=0.2,max_speed=1.5",
            "nav2-path-expiring:seconds=4",
            "nav2-consistent:hz=4,seconds=15",
            "bt:trees/x.xml",
            "stuck-based:stuck_time=5",
            "time-with-patience:distance=2,stuck_time=3",
            "distance-based:distance=0.5",
        ] {
            let p: StrategySpec = s.parse().unwrap();
            assert_eq!(p.to_string(), s);
            assert_eq!(p.to_string().parse::<StrategySpec>().unwrap(), p);
        }
        // defaults are left out, numbers are canonical
        assert_eq!(
            "nav2-rate:hz=1.0"
                .parse::<StrategySpec>()
                .unwrap()
                .to_string(),
            "nav2-rate"
        );
        assert_eq!(
            " nav2-distance : distance = 2.50 "
                .parse::<StrategySpec>()
                .unwrap()
                .to_string(),
            "nav2-distance:distance=2.5"
        );
        assert_eq!(
            "bt:a/b/c.xml".parse::<StrategySpec>().unwrap().label(),
            "bt:c.xml"
        );
    }

    #[test]
    fn refuses_bad_input_in_one_line() {
        assert!(err("nav2-rate:hz=0").contains("hz=0: expected a finite number > 0"));
        assert!(err("nav2-rate:hz=-1").contains("> 0"));
        assert!(err("nav2-speed:max_rate=0").contains("max_rate"));
        assert!(err("nav2-speed:min_rate=2").contains("must not exceed"));
        assert!(err("nav2-speed:min_speed=1,max_speed=0.5").contains("below"));
        assert!(err("nav2-rate:hz=abc").contains("expected a number"));
        assert!(err("nav2-rate:rate=2").contains("unknown parameter \"rate\" (expected hz"));
        assert!(err("nav2-rate:hz=2,hz=3").contains("twice"));
        assert!(err("nav2-rate:hz").contains("key=value"));
        assert!(err("time-based:x=1").contains("takes no parameters"));
        assert!(err("no-replan:stuck_time=1").contains("takes no parameters"));
        assert!(err("stuck-based:stuck_time=-1").contains(">= 0"));
        assert!(
            err("stuck-based:threshold=5")
                .contains("unknown parameter \"threshold\" (expected stuck_time")
        );
        assert!(err("nav2-rat").contains("unknown strategy \"nav2-rat\""));
        assert!(err("bt:").contains("bt:FILE.xml"));
        assert!(err("nav2-distance:distance=nan").contains("finite"));
        for s in ["nav2-rate:hz=0", "nav2-rat", "nav2-speed:min_rate=2"] {
            assert!(!err(s).contains('\n'));
        }
    }

    #[test]
    fn cross_checks_run_once_after_every_key() {
        // max_speed's default is 0.26: a check after each key refused min_speed=0.5 first.
        for s in [
            "nav2-speed:min_speed=0.5,max_speed=1",
            "nav2-speed:max_speed=1,min_speed=0.5",
        ] {
            let p: StrategySpec = s.parse().unwrap();
            assert_eq!(
                (p.param("min_speed"), p.param("max_speed")),
                (Some(0.5), Some(1.0))
            );
            assert_eq!(p.to_string(), "nav2-speed:min_speed=0.5,max_speed=1");
        }
        // min_rate's default is 0.1, max_rate's 1: both orders of a pair above them.
        for s in [
            "nav2-speed:min_rate=2,max_rate=3",
            "nav2-speed:max_rate=0.05,min_rate=0.01",
        ] {
            assert!(s.parse::<StrategySpec>().is_ok(), "{s}");
        }
        assert!(
            err("nav2-speed:max_speed=1,min_speed=1")
                .contains("min_speed=1 must be below max_speed=1")
        );
        assert!(
            err("nav2-speed:max_rate=2,min_rate=3")
                .contains("min_rate=3 must not exceed max_rate=2")
        );
        let d: Doc = toml::from_str(
            "s = [{ strategy = \"nav2-speed\", min_speed = 0.5, max_speed = 1.0 }, { strategy = \"nav2-speed\", max_rate = 3.0, min_rate = 2.0 }, { strategy = \"nav2-speed:min_speed=0.5\", max_speed = 1.0 }]",
        )
        .unwrap();
        assert_eq!(d.s[0].to_string(), "nav2-speed:min_speed=0.5,max_speed=1");
        assert_eq!(d.s[1].to_string(), "nav2-speed:min_rate=2,max_rate=3");
        assert_eq!(d.s[2], d.s[0]);
        let base = StrategySpec::nav2_default(Nav2Kind::Speed);
        let p = base
            .with_params(&[("min_speed", 0.5), ("max_speed", 1.0)])
            .unwrap();
        assert_eq!(p, d.s[0]);
        assert!(base.with_param("min_speed", 0.5).is_err());
    }

    #[test]
    fn repeated_keys_are_refused_in_every_spelling() {
        assert!(err("nav2-rate:hz=2,hz=3").contains("hz given twice"));
        assert!(
            err("nav2-speed:min_speed=0.1,max_speed=1,min_speed=0.2")
                .contains("min_speed given twice")
        );
        assert!(err("stuck-based:stuck_time=2,stuck_time=3").contains("stuck_time given twice"));
        assert!(err("lookahead:belief=truth:horizon=5:horizon=6").contains("horizon given twice"));
        let base = StrategySpec::nav2_default(Nav2Kind::Rate);
        assert!(base.with_params(&[("hz", 2.0), ("hz", 3.0)]).is_err());
        let bad = |t: &str| toml::from_str::<Doc>(t).unwrap_err().to_string();
        let m = bad("s = [{ strategy = \"nav2-rate:hz=2\", hz = 3.0 }]");
        assert!(
            m.contains("hz given twice (in `strategy` and as a field)"),
            "{m}"
        );
        assert!(bad("s = [{ strategy = \"nav2-rate\", hz = 2.0, hz = 3.0 }]").contains("hz"));
        assert_eq!(
            written_params("nav2-consistent: hz=4 , seconds=2"),
            ["hz", "seconds"]
        );
        assert_eq!(written_params("nav2-rate"), Vec::<String>::new());
        assert_eq!(written_params("bt:a=b.xml"), Vec::<String>::new());
    }

    #[test]
    fn rule_parameters_change_the_rule_and_its_name() {
        use crate::rules::test_util::ctx;
        let default: StrategySpec = "stuck-based:stuck_time=3".parse().unwrap();
        assert_eq!(default.to_string(), "stuck-based");
        assert_eq!(default.build().unwrap().name(), "stuck-based");
        let five: StrategySpec = "stuck-based:stuck_time=5".parse().unwrap();
        assert_eq!(five.param("stuck_time"), Some(5.0));
        let mut p = five.build().unwrap();
        assert_eq!(p.name(), "stuck-based:stuck_time=5");
        assert_eq!(p.act(&ctx(50, 4.0, 0.0, 10.0)), Action::Keep);
        assert_eq!(p.act(&ctx(50, 5.0, 0.0, 10.0)), Action::Replan);
        let mut q = p.box_clone().unwrap();
        assert_eq!(q.name(), "stuck-based:stuck_time=5");
        assert_eq!(q.act(&ctx(50, 5.0, 0.0, 10.0)), Action::Replan);
        let mut d = "distance-based:distance=2"
            .parse::<StrategySpec>()
            .unwrap()
            .build()
            .unwrap();
        assert_eq!(d.act(&ctx(5, 0.0, 1.5, 10.0)), Action::Keep);
        assert_eq!(d.act(&ctx(6, 0.0, 2.0, 10.0)), Action::Replan);
    }

    #[derive(Debug, Deserialize, Serialize)]
    struct Doc {
        s: Vec<StrategySpec>,
    }

    #[test]
    fn toml_tables_and_strings() {
        let d: Doc = toml::from_str(
            "s = [\"nav2-rate:hz=2\", { strategy = \"nav2-rate\", hz = 2.0 }, { strategy = \"nav2-speed\", max_speed = 1 }, { strategy = \"bt\", file = \"t.xml\" }, \"no-replan\"]",
        )
        .unwrap();
        assert_eq!(d.s[0], d.s[1]);
        assert_eq!(d.s[2].to_string(), "nav2-speed:max_speed=1");
        assert_eq!(d.s[3], StrategySpec::Bt("t.xml".into()));
        let back: Doc = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
        assert_eq!(back.s, d.s);
        let bad = |t: &str| toml::from_str::<Doc>(t).unwrap_err().to_string();
        assert!(bad("s = [{ strategy = \"nav2-rate\", hz = 0.0 }]").contains("hz=0"));
        assert!(
            bad("s = [{ strategy = \"nav2-rate\", hz = \"x\" }]").contains("hz: expected a number")
        );
        assert!(bad("s = [{ hz = 1.0 }]").contains("missing `strategy"));
        assert!(
            bad("s = [{ strategy = \"time-based\", hz = 1.0 }]").contains("takes no parameters")
        );
        assert!(bad("s = [{ strategy = \"bt\" }]").contains("missing `file"));
    }

    #[test]
    fn builds_every_strategy() {
        for n in StrategySpec::names() {
            if n.starts_with("bt") {
                continue;
            }
            if n.starts_with("lookahead") {
                for b in ["truth", "visible", "tracked"] {
                    let name = format!("lookahead:belief={b}");
                    let s: StrategySpec = name.parse().unwrap();
                    assert_eq!(s.build().unwrap().name(), name);
                }
                continue;
            }
            let s: StrategySpec = n.parse().unwrap();
            assert_eq!(s.build().unwrap().name(), n);
        }
        let e = "bt:/nonexistent/x.xml"
            .parse::<StrategySpec>()
            .unwrap()
            .build()
            .err()
            .unwrap();
        assert!(e.to_string().contains("/nonexistent/x.xml"), "{e}");
    }
}
