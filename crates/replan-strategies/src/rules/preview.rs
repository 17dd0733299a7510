use nav_global::path_length;
use nav_world::math::norm;
use replan_pomdp::observation::nearest_index;
use replan_pomdp::{Action, PolicyContext, ReplanPolicy};

use crate::lookahead::{Screen, Tracker, TrackerConfig};
use crate::nav2::{path_is_valid, remaining_length};

/// `preview` (not one of the paper's rules; docs/metrics.md §6.3): at every decision it asks
/// the robot's own global planner which path a replan now would give
/// (`EnvAccess::preview_plan`: its planner and random stream as they stand, on its own scan)
/// and replans when the current path is blocked by the scan (Nav2's IsPathValid check), or
/// when the previewed path is shorter than what is left of the current one by more than
/// `gain_m`. A replan then plans exactly the previewed path. Outside an environment (no planner
/// to ask) it keeps.
///
/// With a screen (`screen` > 0 seconds) it also tracks the obstacles in its scans (the tracked
/// rung's tracker, nothing hidden) and adds `penalty_m` to a path a track is predicted to meet
/// within the screen's horizon. With `base` = 1 it replans at every decision, as time-based,
/// except when the previewed path meets a track and the current one does not (without a screen
/// that is time-based itself).
#[derive(Debug, Clone)]
pub struct Preview {
    gain_m: f64,
    screen: Option<Screen>,
    penalty_m: f64,
    time_base: bool,
    tracker: Tracker,
}

/// How [`Preview`] screens paths against tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewScreen {
    pub horizon_s: f64,
    pub speed: f64,
    pub margin_m: f64,
    pub penalty_m: f64,
}

impl Preview {
    pub fn new(gain_m: f64) -> Self {
        Self::screened(gain_m, false, None)
    }

    /// `time_base`: replan at every decision unless the screen refuses (see the type's docs).
    pub fn screened(gain_m: f64, time_base: bool, screen: Option<PreviewScreen>) -> Self {
        Self {
            gain_m,
            screen: screen.map(|s| Screen {
                horizon_s: s.horizon_s,
                speed: s.speed,
                contact_m: nav_world::ROBOT_RADIUS_M + nav_world::OBSTACLE_RADIUS_M + s.margin_m,
            }),
            penalty_m: screen.map_or(0.0, |s| s.penalty_m),
            time_base,
            tracker: Tracker::new(TrackerConfig::default()),
        }
    }

    /// Whether a track is predicted to meet the robot on `path` (false without a screen).
    fn meets(&self, ctx: &PolicyContext<'_>, path: &[nav_world::Vec2]) -> bool {
        let Some(screen) = &self.screen else {
            return false;
        };
        if path.is_empty() {
            return false;
        }
        let pos = ctx.pose.pos();
        screen
            .first_conflict(
                self.tracker.tracks(),
                ctx.time_s,
                pos,
                path,
                nearest_index(path, pos),
            )
            .is_some()
    }
}

/// What is left of `path` from its point nearest `pos`, reached from `pos`, metres (Nav2's
/// remaining length plus the way to the path).
fn left_of(path: &[nav_world::Vec2], pos: nav_world::Vec2) -> f64 {
    if path.is_empty() {
        return f64::INFINITY;
    }
    norm(path[nearest_index(path, pos)] - pos) + remaining_length(path, pos, -1.0)
}

/// A path as the preview weighs it: its length (what is left of it, for the current path) and
/// whether a track is predicted to meet the robot on it.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    length_m: f64,
    meets: bool,
}

impl Preview {
    /// The decision between the previewed path and the current one (both valid).
    fn choose(&self, new: Candidate, current: Candidate) -> Action {
        let replan = if self.time_base {
            !new.meets || current.meets
        } else {
            let cost = |c: Candidate| c.length_m + if c.meets { self.penalty_m } else { 0.0 };
            cost(new) + self.gain_m < cost(current)
        };
        if replan { Action::Replan } else { Action::Keep }
    }
}

impl ReplanPolicy for Preview {
    fn name(&self) -> String {
        "preview".into()
    }
    fn reset(&mut self, _seed: u64) {
        self.tracker.reset();
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let Some(env) = ctx.env else {
            return Action::Keep;
        };
        if self.screen.is_some() {
            self.tracker.update(
                ctx.time_s,
                ctx.pose.pos(),
                ctx.costmap.hits,
                &ctx.costmap.layer.grid,
            );
        }
        // Without a screen nothing can refuse on the time base: no preview to plan.
        if !path_is_valid(ctx.path, ctx.pose.pos(), &ctx.costmap)
            || (self.time_base && self.screen.is_none())
        {
            return Action::Replan;
        }
        let Some(p) = env.preview_plan() else {
            return if self.time_base {
                Action::Replan
            } else {
                Action::Keep
            };
        };
        let new = Candidate {
            length_m: path_length(&p),
            meets: self.meets(ctx, &p),
        };
        let current = Candidate {
            length_m: left_of(ctx.path, ctx.pose.pos()),
            meets: self.meets(ctx, ctx.path),
        };
        self.choose(new, current)
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(self.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::test_util::ctx;
    use nav_world::Vec2;

    #[test]
    fn what_is_left_of_a_path_is_measured_from_the_robot() {
        let path: Vec<Vec2> = (0..=10).map(|k| Vec2::new(f64::from(k), 0.0)).collect();
        assert!((left_of(&path, Vec2::new(3.0, 1.0)) - 8.0).abs() < 1e-12);
        assert!((left_of(&path, Vec2::new(-1.0, 0.0)) - 11.0).abs() < 1e-12);
        assert_eq!(left_of(&[], Vec2::ZERO), f64::INFINITY);
    }

    fn screened(penalty_m: f64, time_base: bool) -> Preview {
        Preview::screened(
            0.0,
            time_base,
            Some(PreviewScreen {
                horizon_s: 4.0,
                speed: 1.5,
                margin_m: 0.0,
                penalty_m,
            }),
        )
    }

    fn cand(length_m: f64, meets: bool) -> Candidate {
        Candidate { length_m, meets }
    }

    #[test]
    fn a_path_a_track_meets_pays_the_penalty() {
        let p = screened(5.0, false);
        // shorter wins when neither or both are met
        assert_eq!(
            p.choose(cand(9.0, false), cand(10.0, false)),
            Action::Replan
        );
        assert_eq!(p.choose(cand(9.0, true), cand(10.0, true)), Action::Replan);
        assert_eq!(p.choose(cand(11.0, false), cand(10.0, false)), Action::Keep);
        // a met current path is left for one up to the penalty longer, not more
        assert_eq!(
            p.choose(cand(14.0, false), cand(10.0, true)),
            Action::Replan
        );
        assert_eq!(p.choose(cand(16.0, false), cand(10.0, true)), Action::Keep);
        // a shorter path that is met is not taken
        assert_eq!(p.choose(cand(9.0, true), cand(10.0, false)), Action::Keep);
    }

    #[test]
    fn on_the_time_base_only_a_met_new_path_beside_a_clear_one_is_refused() {
        let p = screened(5.0, true);
        assert_eq!(
            p.choose(cand(30.0, false), cand(10.0, false)),
            Action::Replan
        );
        assert_eq!(p.choose(cand(30.0, true), cand(10.0, true)), Action::Replan);
        assert_eq!(
            p.choose(cand(30.0, false), cand(10.0, true)),
            Action::Replan
        );
        assert_eq!(p.choose(cand(5.0, true), cand(10.0, false)), Action::Keep);
    }

    #[test]
    fn without_a_planner_to_ask_it_keeps() {
        let mut p = Preview::new(0.0);
        p.reset(0);
        assert_eq!(p.act(&ctx(1, 0.0, 0.0, 9.0)), Action::Keep);
    }
}
