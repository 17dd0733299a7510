use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// The original's countdown (`time_triggered_replan_threshold`, 10 control steps): it is set to
/// the threshold at a trigger and drops by one per control step, floored at 0.
#[derive(Debug, Clone)]
pub(crate) struct Countdown {
    threshold: u32,
    set_at_step: Option<u32>,
}

impl Countdown {
    pub(crate) fn new(threshold: u32) -> Self {
        Self {
            threshold,
            set_at_step: None,
        }
    }

    pub(crate) fn reset(&mut self) {
        self.set_at_step = None;
    }

    /// The counter's value at a decision taken after `step_count` control steps.
    pub(crate) fn value(&self, step_count: u32) -> u32 {
        match self.set_at_step {
            None => 0,
            Some(s) => self.threshold.saturating_sub(step_count.saturating_sub(s)),
        }
    }

    /// The time-based rule: a zero counter triggers and restarts it.
    pub(crate) fn trigger(&mut self, step_count: u32) -> bool {
        if self.value(step_count) != 0 {
            return false;
        }
        self.set_at_step = Some(step_count);
        true
    }
}

/// Replans whenever the countdown is zero. A replan lasts 10 control steps, so with the
/// original's threshold of 10 it replans at every POMDP step, i.e. every 1.0 s.
#[derive(Debug, Clone)]
pub struct TimeBased {
    countdown: Countdown,
}

impl TimeBased {
    pub fn new(threshold_steps: u32) -> Self {
        Self {
            countdown: Countdown::new(threshold_steps),
        }
    }
}

impl ReplanPolicy for TimeBased {
    fn name(&self) -> String {
        "time-based".into()
    }
    fn reset(&mut self, _seed: u64) {
        self.countdown.reset();
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        if self.countdown.trigger(ctx.step_count) {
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
    fn replans_every_ten_control_steps() {
        let mut p = TimeBased::new(10);
        p.reset(0);
        // after reset (1 control step), then replan steps of 10 control steps each
        assert_eq!(p.act(&ctx(1, 0.0, 0.0, 9.0)), Action::Replan);
        assert_eq!(p.act(&ctx(11, 0.0, 0.0, 9.0)), Action::Replan);
        assert_eq!(p.act(&ctx(21, 0.0, 0.0, 9.0)), Action::Replan);
        // a threshold longer than a replan step leaves keep decisions in between
        let mut p = TimeBased::new(15);
        assert_eq!(p.act(&ctx(1, 0.0, 0.0, 9.0)), Action::Replan);
        assert_eq!(p.act(&ctx(11, 0.0, 0.0, 9.0)), Action::Keep);
        assert_eq!(p.act(&ctx(15, 0.0, 0.0, 9.0)), Action::Keep);
        assert_eq!(p.act(&ctx(16, 0.0, 0.0, 9.0)), Action::Replan);
    }
}
