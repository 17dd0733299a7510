//! The rule-based replanning strategies of the paper (docs/original-behaviour.md §8), as
//! `ReplanPolicy` implementations.

mod distance;
mod no_replan;
mod patience;
mod random;
mod stuck;
mod time;

pub use distance::DistanceBased;
pub use no_replan::NoReplan;
pub use patience::TimeWithPatience;
pub use random::RandomReplan;
pub use stuck::StuckBased;
pub use time::TimeBased;

use crate::policy::ReplanPolicy;

/// Strategy names accepted by the CLI (`--strategy`), in Table I's row order.
pub const RULE_STRATEGIES: [&str; 5] = [
    "no-replan",
    "distance-based",
    "stuck-based",
    "time-based",
    "time-with-patience",
];

/// Every built-in non-learned strategy name.
pub const ALL_BUILTIN: [&str; 6] = [
    "no-replan",
    "distance-based",
    "stuck-based",
    "time-based",
    "time-with-patience",
    "random",
];

/// Builds a rule-based strategy with the original's parameters, or `None` for an unknown name.
pub fn build_rule(name: &str) -> Option<Box<dyn ReplanPolicy>> {
    Some(match name {
        "no-replan" => Box::new(NoReplan),
        "distance-based" => Box::new(DistanceBased::new(1.0)),
        "stuck-based" => Box::new(StuckBased::new(3.0)),
        "time-based" => Box::new(TimeBased::new(10)),
        "time-with-patience" => Box::new(TimeWithPatience::new(10, 3.0, 5.0)),
        "random" => Box::new(RandomReplan::default()),
        _ => return None,
    })
}

#[cfg(test)]
pub(crate) mod test_util {
    use crate::env_api::OBS_DIM;
    use crate::policy::PolicyContext;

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
