use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Replans whenever the robot has travelled `threshold_m` since the last trigger
/// (`distance_replan_threshold`, 1.0 m).
#[derive(Debug, Clone)]
pub struct DistanceBased {
    threshold_m: f64,
    at_last_trigger: f64,
}

impl DistanceBased {
    pub fn new(threshold_m: f64) -> Self {
        Self {
            threshold_m,
            at_last_trigger: 0.0,
        }
    }
}

impl ReplanPolicy for DistanceBased {
    fn name(&self) -> String {
        "distance-based".into()
    }
    fn reset(&mut self, _seed: u64) {
        self.at_last_trigger = 0.0;
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        if ctx.travelled - self.at_last_trigger >= self.threshold_m {
            self.at_last_trigger = ctx.travelled;
            Action::Replan
        } else {
            Action::Keep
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

    #[test]
    fn triggers_per_metre_and_remembers_the_trigger_point() {
        let mut p = DistanceBased::new(1.0);
        p.reset(0);
        assert_eq!(p.act(&ctx(1, 0.0, 0.99, 9.0)), Action::Keep);
        assert_eq!(p.act(&ctx(2, 0.0, 1.0, 9.0)), Action::Replan);
        assert_eq!(p.act(&ctx(3, 0.0, 1.9, 9.0)), Action::Keep);
        assert_eq!(p.act(&ctx(4, 0.0, 2.05, 9.0)), Action::Replan);
        p.reset(1);
        assert_eq!(p.act(&ctx(1, 0.0, 1.2, 9.0)), Action::Replan);
    }
}
