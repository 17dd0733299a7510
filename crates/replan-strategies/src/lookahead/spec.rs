//! The lookahead's name: `lookahead:belief=B[:key=value ...][:continue=P]`, `:` between the
//! options because strategy lists are split at commas. P's own parameters follow it
//! (`continue=stuck-based:stuck_time=5`). Keys (docs/metrics.md §6):
//!
//! - `belief=truth|visible|tracked|none`: what the predicted world holds (required); `none`
//!   holds no obstacle at all, so the branches differ only in the path each follows (what a
//!   replan's plan would be against the current path, on the static map);
//! - `model=cv|ctrv|social-force|reactive-stop|mixed`: how tracked obstacles move (tracked), or the model that
//!   replaces the true one for the obstacles in view (visible: separates model error from state
//!   error);
//! - `given=kind|velocity|motion|state|exact|real`: a diagnostic, not deployable (tracked only): each track the
//!   true obstacle it matches lends it its motion model (`kind`), with its current velocity and
//!   turn rate (`velocity`), its whole motion state but
//!   the position (`motion`), or everything (`state`; `exact` also drops the ghosts; `real` drops the ghosts only), so the ladder can say which part of the
//!   estimate costs what;
//! - `samples=K`, `risk=mean|worst`: K sampled futures of the estimate, scored by their mean or
//!   their worst (tracked only);
//! - `memory=T`: seconds an obstacle out of sight stays in the belief (visible, tracked);
//! - `merge=M`: metres within which a track the scan did not see is dropped as the stale twin
//!   of one it saw (tracked; 0 keeps every track);
//! - `join=J`, `fuse=F`, `still=S`: the tracker's association options (tracked; 0 is off):
//!   detections within J metres are fitted as one obstacle, tracks within F metres are fused
//!   into one keeping the longer velocity history, and a track whose hits stay within S metres
//!   (mean radial residual) of its anchor's circle for half a second stands still;
//! - `margin=M`: metres beyond an obstacle's collision reach that count as a collision in the
//!   predicted worlds (visible, tracked);
//! - `edge=E`: the score by which the other action must beat the continuation's to be taken;
//! - `ties=keep|replan`: the action taken when both branches score exactly the same (default:
//!   the continuation's, so `no-replan` keeps and `time-based` replans);
//! - `horizon=S`: simulated seconds per branch, or `end` (to the episode's end);
//! - `every=k`: look ahead at most every k control steps; between, P decides;
//! - `continue=P`: the continuation policy: `no-replan` for `belief=tracked` (measured cheaper
//!   and as good, docs/findings.md "The branches' continuation"), `time-based` for the other
//!   beliefs, as the oracle, so the information rungs differ only in what they know.
//!
//! The canonical form leaves out keys at their default.

use std::fmt;

use crate::oracle_spec::DEFAULT_CONTINUATION;
use crate::spec::SpecError;

/// What the predicted world knows of the obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Belief {
    /// Every obstacle with its true state and model (the oracle's information).
    Truth,
    /// The obstacles the lidar sees (or saw within `memory`), with their true state and model.
    Visible,
    /// Obstacles estimated from the robot's own scans (`Tracker`), moved by `model`.
    Tracked,
    /// No obstacle: the branches compare the current path with the one a replan would plan.
    None,
}

impl Belief {
    pub const ALL: [Belief; 4] = [
        Belief::Truth,
        Belief::Visible,
        Belief::Tracked,
        Belief::None,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Belief::Truth => "truth",
            Belief::Visible => "visible",
            Belief::Tracked => "tracked",
            Belief::None => "none",
        }
    }
}

/// How a tracked obstacle moves in the predicted world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrackModel {
    /// Constant velocity, straight on.
    Cv,
    /// Constant speed and turn rate (the scenarios' point-mass model, fitted).
    Ctrv,
    /// The social-force model (docs/original-behaviour.md §3.3) from the estimated state: it
    /// relaxes towards its constant-turn target and is pushed by the robot.
    SocialForce,
    /// The reactive-stop model (docs/original-behaviour.md §3.4): constant turn, frozen while its
    /// short prediction nears the robot.
    ReactiveStop,
    /// Each moving track is social-force or reactive-stop (the scenarios' two moving models),
    /// drawn anew in every sampled world: the lookahead averages over which one it is.
    Mixed,
    /// Each track's model as its behaviour near the robot revealed it (a frozen reactive-stop,
    /// a pushed social-force); a moving track not yet identified is social-force.
    Auto,
}

impl TrackModel {
    pub const ALL: [TrackModel; 6] = [
        TrackModel::Cv,
        TrackModel::Ctrv,
        TrackModel::SocialForce,
        TrackModel::ReactiveStop,
        TrackModel::Mixed,
        TrackModel::Auto,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TrackModel::Cv => "cv",
            TrackModel::Ctrv => "ctrv",
            TrackModel::SocialForce => "social-force",
            TrackModel::ReactiveStop => "reactive-stop",
            TrackModel::Mixed => "mixed",
            TrackModel::Auto => "auto",
        }
    }
}

/// What a diagnostic tracked rung takes from the true obstacle each track matches
/// (`given=`): it reads the hidden state, so it is a measuring device, not a deployable rung.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Given {
    /// The true motion model (static, social-force or reactive-stop); the state is estimated.
    Kind,
    /// The true model, current velocity and turn rate (what a perfect velocity estimate would
    /// measure now), not the intent behind them: a social-force obstacle's target is taken
    /// along its (perhaps pushed) velocity; a reactive-stop track the tracker sees standing
    /// (frozen, or too young for a velocity) keeps the tracker's reading.
    Velocity,
    /// The true model and motion state (heading, velocities, turn rate); the position is
    /// estimated.
    Motion,
    /// The true obstacle itself: only which obstacles the tracker holds is its own, ghosts
    /// (tracks of no obstacle) included.
    State,
    /// The true obstacles of the matched tracks, and no ghost.
    Exact,
    /// The matched tracks with their own estimates, and no ghost: a perfect ghost filter.
    Real,
}

impl Given {
    pub const ALL: [Given; 6] = [
        Given::Kind,
        Given::Velocity,
        Given::Motion,
        Given::State,
        Given::Exact,
        Given::Real,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Given::Kind => "kind",
            Given::Velocity => "velocity",
            Given::Motion => "motion",
            Given::State => "state",
            Given::Exact => "exact",
            Given::Real => "real",
        }
    }
}

/// How the K sampled futures of one action make its score.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Risk {
    Mean,
    Worst,
}

impl Risk {
    pub const ALL: [Risk; 2] = [Risk::Mean, Risk::Worst];

    pub fn name(self) -> &'static str {
        match self {
            Risk::Mean => "mean",
            Risk::Worst => "worst",
        }
    }
}

/// The action a tie of the two branches' scores takes (`ties=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tie {
    Keep,
    Replan,
}

impl Tie {
    pub fn action(self) -> replan_pomdp::Action {
        match self {
            Tie::Keep => replan_pomdp::Action::Keep,
            Tie::Replan => replan_pomdp::Action::Replan,
        }
    }
}

/// A parsed `lookahead:...` strategy name.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LookaheadSpec {
    pub belief: Belief,
    /// How believed obstacles move: always set for `tracked`; for `visible`, `None` keeps the
    /// true model; never set for `truth`.
    pub model: Option<TrackModel>,
    /// A diagnostic's borrowed truth (tracked only); `None` for every deployable rung.
    pub given: Option<Given>,
    /// Sampled futures per action, >= 1.
    pub samples: u32,
    pub risk: Risk,
    /// Seconds an unseen obstacle stays in the belief.
    pub memory_s: f64,
    /// The tracker's duplicate distance, metres (tracked only; 0: off).
    pub merge_m: f64,
    /// Metres beyond an obstacle's collision reach that count as a collision in the predicted
    /// worlds (`margin=M`).
    pub margin_m: f64,
    /// The tracker estimates turn rates (`turn=on`, the default) or moves tracks straight.
    pub turn_rate: bool,
    /// The tracker takes in the scan of every control step, not only the decisions' (`scans=all`).
    pub every_scan: bool,
    /// Score by which the other action must beat the continuation's to be taken (`edge=E`).
    pub edge: f64,
    /// The action of an exact tie of the two branches (`ties=`); `None`: the continuation's.
    pub ties: Option<Tie>,
    /// Mean rim residual (metres) within which a detection is its track standing still (`still=S`).
    pub still_m: f64,
    /// Metres within which two detections are fitted as one obstacle (`join=J`).
    pub join_m: f64,
    /// Metres within which two tracks are fused into one (`fuse=F`).
    pub fuse_m: f64,
    /// Simulated seconds per branch; `None`: to the episode's end.
    pub horizon_s: Option<f64>,
    /// Look ahead at most every this many control steps, >= 1.
    pub every: u32,
    /// The continuation policy's strategy name.
    pub continuation: String,
}

/// The defaults, chosen by the measurements in docs/findings.md ("The ladder").
pub const DEFAULT_MODEL: TrackModel = TrackModel::SocialForce;
pub const DEFAULT_SAMPLES: u32 = 1;
pub const DEFAULT_RISK: Risk = Risk::Mean;
pub const DEFAULT_MEMORY_S: f64 = 2.0;
pub const DEFAULT_MERGE_M: f64 = 0.0;
pub const DEFAULT_JOIN_M: f64 = 0.0;
pub const DEFAULT_EDGE: f64 = 0.0;
pub const DEFAULT_EVERY_SCAN: bool = false;
pub const DEFAULT_TURN_RATE: bool = true;
pub const DEFAULT_STILL_M: f64 = 0.0;
pub const DEFAULT_MARGIN_M: f64 = 0.0;
pub const DEFAULT_FUSE_M: f64 = 0.0;
const MAX_MERGE_M: f64 = 10.0;
pub const DEFAULT_HORIZON_S: Option<f64> = Some(8.0);
pub const DEFAULT_EVERY: u32 = 1;
/// The deployable rung's continuation when none is named: its branches plan at most once,
/// which costs 0.58x (Dijkstra) and 0.16x (RRT*) the time-based continuation's decision for
/// the same or a better SR (docs/findings.md).
pub const TRACKED_CONTINUATION: &str = "no-replan";

impl Belief {
    /// The continuation a lookahead of this belief plays when `continue=` is not given.
    pub fn default_continuation(self) -> &'static str {
        match self {
            Belief::Tracked => TRACKED_CONTINUATION,
            Belief::Truth | Belief::Visible | Belief::None => DEFAULT_CONTINUATION,
        }
    }
}

/// The keys of the name, in canonical order.
const KEYS: [&str; 18] = [
    "belief", "model", "given", "samples", "risk", "memory", "merge", "join", "fuse", "still",
    "margin", "edge", "ties", "scans", "turn", "horizon", "every", "continue",
];

/// Most sampled futures, horizon seconds and period (a decision must stay affordable).
const MAX_SAMPLES: u32 = 64;
const MAX_HORIZON_S: f64 = 600.0;
const MAX_EVERY: u32 = 10_000;

fn bad(message: impl Into<String>) -> SpecError {
    SpecError::Param {
        strategy: "lookahead".to_owned(),
        message: message.into(),
    }
}

fn pick<T: Copy>(
    key: &str,
    value: &str,
    all: &[T],
    name: fn(T) -> &'static str,
) -> Result<T, SpecError> {
    all.iter()
        .copied()
        .find(|v| name(*v) == value)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|v| name(*v)).collect();
            bad(format!(
                "{key}={value:?}: expected one of {}",
                names.join(", ")
            ))
        })
}

fn number(key: &str, value: &str, what: &str, ok: impl Fn(f64) -> bool) -> Result<f64, SpecError> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() && ok(v) => Ok(v),
        _ => Err(bad(format!("{key}={value:?}: expected {what}"))),
    }
}

fn count(key: &str, value: &str, max: u32) -> Result<u32, SpecError> {
    match value.parse::<u32>() {
        Ok(v) if (1..=max).contains(&v) => Ok(v),
        _ => Err(bad(format!(
            "{key}={value:?}: expected a whole number from 1 to {max}"
        ))),
    }
}

impl LookaheadSpec {
    /// `None` when `name` is not a lookahead name; `Some(Err(reason))` when it is one but
    /// malformed.
    pub fn parse(name: &str) -> Option<Result<LookaheadSpec, SpecError>> {
        let mut parts = name.trim().split(':');
        if parts.next().map(str::trim) != Some("lookahead") {
            return None;
        }
        Some(Self::parse_options(parts))
    }

    fn parse_options<'a>(parts: impl Iterator<Item = &'a str>) -> Result<LookaheadSpec, SpecError> {
        let mut spec = LookaheadSpec {
            belief: Belief::Tracked,
            model: None,
            given: None,
            samples: DEFAULT_SAMPLES,
            risk: DEFAULT_RISK,
            memory_s: DEFAULT_MEMORY_S,
            merge_m: DEFAULT_MERGE_M,
            join_m: DEFAULT_JOIN_M,
            edge: DEFAULT_EDGE,
            ties: None,
            every_scan: DEFAULT_EVERY_SCAN,
            turn_rate: DEFAULT_TURN_RATE,
            still_m: DEFAULT_STILL_M,
            margin_m: DEFAULT_MARGIN_M,
            fuse_m: DEFAULT_FUSE_M,
            horizon_s: DEFAULT_HORIZON_S,
            every: DEFAULT_EVERY,
            continuation: String::new(),
        };
        let mut seen: Vec<&str> = Vec::new();
        let mut parts = parts.map(str::trim).peekable();
        while let Some(part) = parts.next() {
            let Some((key, value)) = part.split_once('=') else {
                return Err(bad(format!(
                    "{part:?}: expected key=value with a key of {}",
                    KEYS.join(", ")
                )));
            };
            let (key, value) = (key.trim(), value.trim());
            let Some(&key) = KEYS.iter().find(|k| **k == key) else {
                return Err(bad(format!(
                    "unknown option {key:?} (expected one of {})",
                    KEYS.join(", ")
                )));
            };
            if seen.contains(&key) {
                return Err(bad(format!("{key} given twice")));
            }
            seen.push(key);
            match key {
                "belief" => spec.belief = pick(key, value, &Belief::ALL, Belief::name)?,
                "model" => {
                    spec.model = Some(pick(key, value, &TrackModel::ALL, TrackModel::name)?);
                }
                "given" => spec.given = Some(pick(key, value, &Given::ALL, Given::name)?),
                "risk" => spec.risk = pick(key, value, &Risk::ALL, Risk::name)?,
                "samples" => spec.samples = count(key, value, MAX_SAMPLES)?,
                "every" => spec.every = count(key, value, MAX_EVERY)?,
                "memory" => {
                    spec.memory_s = number(key, value, "seconds >= 0", |v| v >= 0.0)?;
                }
                "merge" => {
                    let what = format!("metres from 0 to {MAX_MERGE_M}");
                    spec.merge_m = number(key, value, &what, |v| (0.0..=MAX_MERGE_M).contains(&v))?;
                }
                "margin" => {
                    spec.margin_m = number(key, value, "metres from 0 to 2", |v| {
                        (0.0..=2.0).contains(&v)
                    })?;
                }
                "turn" => {
                    spec.turn_rate = match value {
                        "on" => true,
                        "off" => false,
                        _ => return Err(bad(format!("turn=\"{value}\": expected on or off"))),
                    };
                }
                "scans" => {
                    spec.every_scan = match value {
                        "all" => true,
                        "decisions" => false,
                        _ => {
                            return Err(bad(format!(
                                "scans=\"{value}\": expected all or decisions"
                            )));
                        }
                    };
                }
                "ties" => {
                    spec.ties = Some(match value {
                        "keep" => Tie::Keep,
                        "replan" => Tie::Replan,
                        _ => return Err(bad(format!("ties={value:?}: expected keep or replan"))),
                    });
                }
                "edge" => {
                    spec.edge = number(key, value, "a score from 0 to 20", |v| {
                        (0.0..=20.0).contains(&v)
                    })?;
                }
                "still" => {
                    spec.still_m = number(key, value, "metres from 0 to 1", |v| {
                        (0.0..=1.0).contains(&v)
                    })?;
                }
                "join" | "fuse" => {
                    let what = format!("metres from 0 to {MAX_MERGE_M}");
                    let v = number(key, value, &what, |v| (0.0..=MAX_MERGE_M).contains(&v))?;
                    if key == "join" {
                        spec.join_m = v;
                    } else {
                        spec.fuse_m = v;
                    }
                }
                "horizon" if value == "end" => spec.horizon_s = None,
                "horizon" => {
                    let what = format!("seconds > 0 and <= {MAX_HORIZON_S}, or end");
                    spec.horizon_s = Some(number(key, value, &what, |v| {
                        v > 0.0 && v <= MAX_HORIZON_S
                    })?);
                }
                _ => {
                    // continue=P, P's own parameters following it up to the next lookahead key.
                    if value.is_empty()
                        || value.starts_with("oracle")
                        || value.starts_with("lookahead")
                    {
                        return Err(bad(
                            "continue= expects a strategy name other than an oracle or a lookahead",
                        ));
                    }
                    let mut p = value.to_owned();
                    while let Some(q) = parts.next_if(|q| !is_key(q)) {
                        p.push(':');
                        p.push_str(q);
                    }
                    spec.continuation = p;
                }
            }
        }
        if !seen.contains(&"belief") {
            return Err(bad(format!(
                "needs belief= (one of {})",
                Belief::ALL.map(Belief::name).join(", ")
            )));
        }
        if spec.continuation.is_empty() {
            spec.continuation = spec.belief.default_continuation().to_owned();
        }
        if spec.belief == Belief::Tracked && spec.model.is_none() {
            spec.model = Some(DEFAULT_MODEL);
        }
        if matches!(spec.belief, Belief::Truth | Belief::None) && spec.model.is_some() {
            return Err(bad("model= applies to belief=visible or tracked only"));
        }
        if spec.belief != Belief::Tracked {
            for key in [
                "samples", "risk", "given", "merge", "join", "fuse", "still", "scans", "turn",
            ] {
                if seen.contains(&key) {
                    return Err(bad(format!(
                        "{key}= applies to belief=tracked only (belief={})",
                        spec.belief.name()
                    )));
                }
            }
        }
        for key in ["margin", "memory"] {
            if matches!(spec.belief, Belief::Truth | Belief::None) && seen.contains(&key) {
                return Err(bad(format!(
                    "{key}= applies to belief=visible or tracked only"
                )));
            }
        }
        Ok(spec)
    }

    /// The canonical name (tables and CSV).
    pub fn name(&self) -> String {
        self.to_string()
    }
}

fn is_key(part: &str) -> bool {
    part.split_once('=')
        .is_some_and(|(k, _)| KEYS.contains(&k.trim()))
}

impl fmt::Display for LookaheadSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "lookahead:belief={}", self.belief.name())?;
        match self.model {
            Some(m) if self.belief != Belief::Tracked || m != DEFAULT_MODEL => {
                write!(f, ":model={}", m.name())?;
            }
            _ => {}
        }
        if let Some(g) = self.given {
            write!(f, ":given={}", g.name())?;
        }
        if self.belief == Belief::Tracked {
            if self.samples != DEFAULT_SAMPLES {
                write!(f, ":samples={}", self.samples)?;
            }
            if self.risk != DEFAULT_RISK {
                write!(f, ":risk={}", self.risk.name())?;
            }
        }
        let obstacles = matches!(self.belief, Belief::Visible | Belief::Tracked);
        if obstacles && self.memory_s != DEFAULT_MEMORY_S {
            write!(f, ":memory={}", self.memory_s)?;
        }
        if self.belief == Belief::Tracked && self.merge_m != DEFAULT_MERGE_M {
            write!(f, ":merge={}", self.merge_m)?;
        }
        if self.belief == Belief::Tracked && self.every_scan != DEFAULT_EVERY_SCAN {
            let v = if self.every_scan { "all" } else { "decisions" };
            write!(f, ":scans={v}")?;
        }
        if self.belief == Belief::Tracked && self.turn_rate != DEFAULT_TURN_RATE {
            write!(f, ":turn={}", if self.turn_rate { "on" } else { "off" })?;
        }
        if self.belief == Belief::Tracked {
            for (key, v, default) in [
                ("join", self.join_m, DEFAULT_JOIN_M),
                ("fuse", self.fuse_m, DEFAULT_FUSE_M),
                ("still", self.still_m, DEFAULT_STILL_M),
            ] {
                if v != default {
                    write!(f, ":{key}={v}")?;
                }
            }
        }
        if obstacles && self.margin_m != DEFAULT_MARGIN_M {
            write!(f, ":margin={}", self.margin_m)?;
        }
        if self.edge != DEFAULT_EDGE {
            write!(f, ":edge={}", self.edge)?;
        }
        match self.ties {
            Some(Tie::Keep) => f.write_str(":ties=keep")?,
            Some(Tie::Replan) => f.write_str(":ties=replan")?,
            None => {}
        }
        if self.horizon_s != DEFAULT_HORIZON_S {
            match self.horizon_s {
                Some(h) => write!(f, ":horizon={h}")?,
                None => f.write_str(":horizon=end")?,
            }
        }
        if self.every != DEFAULT_EVERY {
            write!(f, ":every={}", self.every)?;
        }
        if self.continuation != self.belief.default_continuation() {
            write!(f, ":continue={}", self.continuation)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> LookaheadSpec {
        LookaheadSpec::parse(s).unwrap().unwrap()
    }

    fn err(s: &str) -> String {
        LookaheadSpec::parse(s).unwrap().unwrap_err().to_string()
    }

    #[test]
    fn names_parse_and_round_trip() {
        assert!(LookaheadSpec::parse("oracle").is_none());
        assert!(LookaheadSpec::parse("lookaheads:belief=truth").is_none());
        let s = parse("lookahead:belief=visible");
        assert_eq!(s.belief, Belief::Visible);
        assert_eq!(s.horizon_s, DEFAULT_HORIZON_S);
        assert_eq!(s.to_string(), "lookahead:belief=visible");
        for name in [
            "lookahead:belief=truth:horizon=end",
            "lookahead:belief=visible:memory=0:horizon=2.5",
            "lookahead:belief=visible:model=ctrv",
            "lookahead:belief=tracked:model=cv:samples=8:risk=worst:every=5",
            "lookahead:belief=tracked:model=ctrv:continue=stuck-based:stuck_time=5",
            "lookahead:belief=tracked:given=kind",
            "lookahead:belief=tracked:memory=3:merge=2.5",
            "lookahead:belief=tracked:join=1.5:fuse=2:still=0.05:margin=0.3:edge=0.1",
            "lookahead:belief=tracked:scans=all:fuse=2",
            "lookahead:belief=tracked:scans=all:turn=off",
            "lookahead:belief=visible:margin=0.5",
            "lookahead:belief=truth:edge=1",
            "lookahead:belief=tracked:edge=0.1:ties=replan",
            "lookahead:belief=visible:ties=keep",
            "lookahead:belief=tracked:model=auto:given=motion:samples=2",
            "lookahead:belief=none",
            "lookahead:belief=none:edge=0.1:horizon=4:every=2:continue=stuck-based",
            "lookahead:belief=tracked:continue=time-based",
            "lookahead:belief=visible:continue=no-replan",
        ] {
            let s = parse(name);
            assert_eq!(s.to_string(), name);
            assert_eq!(parse(&s.to_string()), s);
        }
        // Defaults are left out; P's parameters stop at the next lookahead key.
        let s = parse("lookahead:continue=stuck-based:stuck_time=5:belief=tracked:every=1");
        assert_eq!(s.continuation, "stuck-based:stuck_time=5");
        assert_eq!(
            s.to_string(),
            "lookahead:belief=tracked:continue=stuck-based:stuck_time=5"
        );
        // The deployable rung's branches do not replan after their first step unless told;
        // the information rungs continue as the oracle.
        assert_eq!(parse("lookahead:belief=tracked").continuation, "no-replan");
        assert_eq!(parse("lookahead:belief=visible").continuation, "time-based");
        assert_eq!(parse("lookahead:belief=truth").continuation, "time-based");
        assert_eq!(
            parse("lookahead:belief=tracked:continue=no-replan").to_string(),
            "lookahead:belief=tracked"
        );
    }

    #[test]
    fn bad_names_say_what_is_expected() {
        assert!(err("lookahead").contains("needs belief="));
        assert!(
            err("lookahead:belief=psychic")
                .contains("expected one of truth, visible, tracked, none")
        );
        assert!(
            err("lookahead:belief=tracked:model=kalman")
                .contains("cv, ctrv, social-force, reactive-stop, mixed, auto")
        );
        assert!(err("lookahead:belief=tracked:samples=0").contains("samples=\"0\""));
        assert!(err("lookahead:belief=tracked:horizon=-1").contains("horizon=\"-1\""));
        assert!(err("lookahead:belief=tracked:every=0").contains("every=\"0\""));
        assert!(err("lookahead:belief=tracked:every=-2").contains("every"));
        assert!(err("lookahead:belief=tracked:memory=-1").contains("memory"));
        assert!(err("lookahead:belief=truth:model=cv").contains("visible or tracked only"));
        assert!(err("lookahead:belief=visible:samples=2").contains("belief=tracked only"));
        assert!(err("lookahead:belief=visible:given=kind").contains("belief=tracked only"));
        assert!(err("lookahead:belief=visible:merge=2").contains("belief=tracked only"));
        assert!(err("lookahead:belief=tracked:merge=-1").contains("metres from 0 to 10"));
        assert!(err("lookahead:belief=visible:fuse=2").contains("belief=tracked only"));
        assert!(err("lookahead:belief=tracked:join=11").contains("metres from 0 to 10"));
        assert!(err("lookahead:belief=tracked:still=2").contains("metres from 0 to 1"));
        assert!(err("lookahead:belief=truth:margin=0.3").contains("visible or tracked only"));
        assert!(err("lookahead:belief=tracked:margin=3").contains("metres from 0 to 2"));
        assert!(err("lookahead:belief=tracked:edge=-1").contains("a score from 0 to 20"));
        assert!(err("lookahead:belief=tracked:ties=both").contains("expected keep or replan"));
        assert!(err("lookahead:belief=tracked:scans=some").contains("expected all or decisions"));
        assert!(err("lookahead:belief=visible:scans=all").contains("belief=tracked only"));
        assert!(err("lookahead:belief=tracked:turn=maybe").contains("expected on or off"));
        assert!(
            err("lookahead:belief=tracked:given=all")
                .contains("expected one of kind, velocity, motion, state, exact, real")
        );
        assert!(err("lookahead:belief=truth:memory=1").contains("visible or tracked"));
        // A world of no obstacles has none to move, remember, track or keep clear of.
        assert!(err("lookahead:belief=none:model=cv").contains("visible or tracked only"));
        assert!(err("lookahead:belief=none:memory=1").contains("visible or tracked only"));
        assert!(err("lookahead:belief=none:margin=0.3").contains("visible or tracked only"));
        assert!(err("lookahead:belief=none:samples=2").contains("belief=tracked only"));
        assert!(err("lookahead:belief=tracked:belief=truth").contains("given twice"));
        assert!(err("lookahead:belief=tracked:depth=2").contains("unknown option \"depth\""));
        assert!(err("lookahead:belief=tracked:continue=oracle").contains("continue="));
        assert!(err("lookahead:belief=tracked:horizon").contains("key=value"));
    }
}
