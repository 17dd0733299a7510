use nav_global::path_length;
use nav_world::math::norm;
use replan_pomdp::observation::nearest_index;
use replan_pomdp::{Action, PolicyContext, ReplanPolicy};

use crate::nav2::{path_is_valid, remaining_length};

/// `preview` (not one of the paper's rules; docs/metrics.md §6.3): at every decision it asks
/// the robot's own global planner which path a replan now would give
/// (`EnvAccess::preview_plan`: its planner and random stream as they stand, on its own scan)
/// and replans when the current path is blocked by the scan (Nav2's IsPathValid check), or
/// when the previewed path is shorter than what is left of the current one by more than
/// `gain_m`. A replan then plans exactly the previewed path. Outside an environment (no planner
/// to ask) it keeps.
#[derive(Debug, Clone)]
pub struct Preview {
    gain_m: f64,
}

impl Preview {
    pub fn new(gain_m: f64) -> Self {
        Self { gain_m }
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

impl ReplanPolicy for Preview {
    fn name(&self) -> String {
        "preview".into()
    }
    fn reset(&mut self, _seed: u64) {}
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let Some(env) = ctx.env else {
            return Action::Keep;
        };
        if !path_is_valid(ctx.path, ctx.pose.pos(), &ctx.costmap) {
            return Action::Replan;
        }
        match env.preview_plan() {
            Some(p) if path_length(&p) + self.gain_m < left_of(ctx.path, ctx.pose.pos()) => {
                Action::Replan
            }
            _ => Action::Keep,
        }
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

    #[test]
    fn without_a_planner_to_ask_it_keeps() {
        let mut p = Preview::new(0.0);
        p.reset(0);
        assert_eq!(p.act(&ctx(1, 0.0, 0.0, 9.0)), Action::Keep);
    }
}
