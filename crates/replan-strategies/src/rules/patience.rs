use super::time::Countdown;
use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Time-based replanning, except near the goal: within `patience_dist_m` (3 m) it replans only
/// when stuck for at least `patience_stuck_s` (5 s; the paper says the stuck-based 3 s).
#[derive(Debug, Clone)]
pub struct TimeWithPatience {
    countdown: Countdown,
    patience_dist_m: f64,
    patience_stuck_s: f64,
}

impl TimeWithPatience {
    pub fn new(threshold_steps: u32, patience_dist_m: f64, patience_stuck_s: f64) -> Self {
        Self {
            countdown: Countdown::new(threshold_steps),
            patience_dist_m,
            patience_stuck_s,
        }
    }
}

impl ReplanPolicy for TimeWithPatience {
    fn name(&self) -> String {
        "time-with-patience".into()
    }
    fn reset(&mut self, _seed: u64) {
        self.countdown.reset();
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let replan = if ctx.dist_to_goal < self.patience_dist_m {
            ctx.stuck_time >= self.patience_stuck_s
        } else {
            self.countdown.trigger(ctx.step_count)
        };
        if replan { Action::Replan } else { Action::Keep }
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
    fn near_the_goal_waits_for_five_seconds_of_stuck() {
        let mut p = TimeWithPatience::new(10, 3.0, 5.0);
        p.reset(0);
        assert_eq!(p.act(&ctx(1, 0.0, 0.0, 10.0)), Action::Replan);
        assert_eq!(p.act(&ctx(11, 0.0, 0.0, 2.9)), Action::Keep);
        assert_eq!(p.act(&ctx(12, 4.0, 0.0, 2.9)), Action::Keep);
        assert_eq!(p.act(&ctx(13, 5.0, 0.0, 2.9)), Action::Replan);
        assert_eq!(p.act(&ctx(23, 0.0, 0.0, 3.0)), Action::Replan);
    }
}
