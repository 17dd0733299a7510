//! Lookahead strategies (docs/metrics.md §6): the rungs of an information ladder between the
//! hindsight oracle and a trigger a robot can run. Each plays keep and replan in a predicted
//! world and takes the better; the rungs differ in what that world holds: every obstacle's true
//! state (`belief=truth`), the true state of the obstacles the lidar sees (`belief=visible`),
//! or the robot's own estimates from its scans (`belief=tracked`, which reads nothing hidden).

mod belief;
mod policy;
mod screen;
mod spec;
mod track_features;
mod tracker;

pub use belief::{Sightings, lend_truth, match_truth, sampled_world, seen_by_scan, tracked_world};
pub use policy::{LOOKAHEAD_STREAM, Lookahead, LookaheadDecision};
pub use screen::Screen;
pub use spec::{
    Belief, DEFAULT_EVERY, DEFAULT_HORIZON_S, DEFAULT_MEMORY_S, DEFAULT_MERGE_M, DEFAULT_MODEL,
    DEFAULT_RISK, DEFAULT_SAMPLES, Given, LookaheadSpec, Risk, TRACKED_CONTINUATION, Tie,
    TrackModel,
};
pub use track_features::{PER_SLOT, SLOTS, TRACK_FEATURES, TrackFeatures, summarise};
pub use tracker::{Detection, Track, Tracker, TrackerConfig, detect};
