//! The rule-based replanning strategies of the paper (docs/original-behaviour.md §8), as
//! `ReplanPolicy` implementations.

mod distance;
mod no_replan;
mod patience;
mod preview;
mod random;
mod stuck;
mod time;

pub use distance::DistanceBased;
pub use no_replan::NoReplan;
pub use patience::TimeWithPatience;
pub use preview::{Preview, PreviewScreen};
pub use random::RandomReplan;
pub use stuck::StuckBased;
pub use time::TimeBased;

use crate::nav2::{Bound, Param};
use replan_pomdp::ReplanPolicy;

/// Strategy names accepted by the CLI (`--strategy`), in Table I's row order.
pub const RULE_STRATEGIES: [&str; 5] = [
    "no-replan",
    "distance-based",
    "stuck-based",
    "time-based",
    "time-with-patience",
];

/// Every built-in non-learned strategy name (`random` and `preview` are not the paper's).
pub const ALL_BUILTIN: [&str; 7] = [
    "no-replan",
    "distance-based",
    "stuck-based",
    "time-based",
    "time-with-patience",
    "random",
    "preview",
];

const fn param(name: &'static str, default: f64, about: &'static str) -> Param {
    Param {
        name,
        default,
        bound: Bound::NonNegative,
        about,
    }
}

const DISTANCE: Param = param(
    "distance",
    1.0,
    "metres travelled since the last trigger (distance_replan_threshold)",
);
const STUCK_TIME: Param = param(
    "stuck_time",
    3.0,
    "seconds of accumulated stuck time (stuck_replan_time_threshold)",
);
const PREVIEW_GAIN: Param = param(
    "gain",
    0.0,
    "metres by which the previewed path must be shorter than the rest of the current one",
);
const PREVIEW_SCREEN: Param = param(
    "screen",
    0.0,
    "seconds ahead a path is screened against the robot's own tracks (0: no screen)",
);
const PREVIEW_SPEED: Param = Param {
    bound: Bound::Positive,
    ..param(
        "speed",
        1.5,
        "robot speed along a path when it is screened, m/s",
    )
};
const PREVIEW_MARGIN: Param = param(
    "margin",
    0.0,
    "metres beyond touching at which a track meets the robot",
);
const PREVIEW_PENALTY: Param = param(
    "penalty",
    20.0,
    "metres added to the length of a path a track meets",
);
const PREVIEW_BASE: Param = param(
    "base",
    0.0,
    "0: replan for a shorter path; 1: replan at every decision unless only the new path meets a track",
);
const PATIENCE_DISTANCE: Param = param(
    "distance",
    3.0,
    "metres to the goal inside which only stuck time triggers",
);
const PATIENCE_STUCK_TIME: Param = param(
    "stuck_time",
    5.0,
    "seconds of stuck time that trigger near the goal",
);

/// The parameters a rule takes, with the original's values as defaults
/// (docs/original-behaviour.md §8). Empty for an unknown name.
pub fn rule_params(name: &str) -> &'static [Param] {
    match name {
        "distance-based" => &[DISTANCE],
        "stuck-based" => &[STUCK_TIME],
        "time-with-patience" => &[PATIENCE_DISTANCE, PATIENCE_STUCK_TIME],
        "preview" => &[
            PREVIEW_GAIN,
            PREVIEW_SCREEN,
            PREVIEW_SPEED,
            PREVIEW_MARGIN,
            PREVIEW_PENALTY,
            PREVIEW_BASE,
        ],
        _ => &[],
    }
}

/// Builds a rule-based strategy with the original's parameters, or `None` for an unknown name.
pub fn build_rule(name: &str) -> Option<Box<dyn ReplanPolicy>> {
    let defaults: Vec<f64> = rule_params(name).iter().map(|p| p.default).collect();
    build_rule_with(name, &defaults)
}

/// Builds a rule with `values` in the order of [`rule_params`]; `None` for an unknown name or
/// the wrong number of values.
pub fn build_rule_with(name: &str, values: &[f64]) -> Option<Box<dyn ReplanPolicy>> {
    if values.len() != rule_params(name).len() {
        return None;
    }
    Some(match name {
        "no-replan" => Box::new(NoReplan),
        "distance-based" => Box::new(DistanceBased::new(values[0])),
        "stuck-based" => Box::new(StuckBased::new(values[0])),
        "time-based" => Box::new(TimeBased::new(10)),
        "time-with-patience" => Box::new(TimeWithPatience::new(10, values[0], values[1])),
        "random" => Box::new(RandomReplan::default()),
        "preview" => Box::new(Preview::screened(
            values[0],
            values[5] > 0.0,
            (values[1] > 0.0).then(|| PreviewScreen {
                horizon_s: values[1],
                speed: values[2],
                margin_m: values[3],
                penalty_m: values[4],
            }),
        )),
        _ => return None,
    })
}

#[cfg(test)]
pub(crate) mod test_util {
    use replan_pomdp::OBS_DIM;
    use replan_pomdp::PolicyContext;

    pub(crate) static OBS: [f32; OBS_DIM] = [0.0; OBS_DIM];

    pub(crate) fn ctx(
        step_count: u32,
        stuck: f64,
        travelled: f64,
        dist: f64,
    ) -> PolicyContext<'static> {
        PolicyContext {
            step_count,
            stuck_time: stuck,
            travelled,
            dist_to_goal: dist,
            ..PolicyContext::minimal(&OBS)
        }
    }
}
