use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Replans while the accumulated stuck time is at least `threshold_s`
/// (`stuck_replan_time_threshold`, 3 s). Stuck time is not reset by a replan, so a stuck robot
/// replans at every decision until it moves.
#[derive(Debug, Clone)]
pub struct StuckBased {
    threshold_s: f64,
}

impl StuckBased {
    pub fn new(threshold_s: f64) -> Self {
        Self { threshold_s }
    }
}

impl ReplanPolicy for StuckBased {
    fn name(&self) -> String {
        "stuck-based".into()
    }
    fn reset(&mut self, _seed: u64) {}
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        if ctx.stuck_time >= self.threshold_s {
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
    fn replans_at_three_seconds_of_stuck_time() {
        let mut p = StuckBased::new(3.0);
        assert_eq!(p.act(&ctx(30, 2.0, 0.0, 9.0)), Action::Keep);
        assert_eq!(p.act(&ctx(40, 3.0, 0.0, 9.0)), Action::Replan);
        assert_eq!(p.act(&ctx(41, 4.0, 0.0, 9.0)), Action::Replan);
    }
}
