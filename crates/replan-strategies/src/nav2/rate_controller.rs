use super::throttle::Throttle;
use super::{BtNode, Child, Status, Tick, elapsed};

/// Nav2's RateController on simulated time: ticks its child on the first tick after idle, while
/// the child runs, and once `1/hz` seconds have passed since the child last succeeded (the
/// timer restarts on SUCCESS only, not on FAILURE).
#[derive(Debug)]
pub(crate) struct RateController {
    period: f64,
    gate: Throttle,
    start: f64,
}

impl RateController {
    pub(crate) fn new(hz: f64, child: Child) -> Self {
        Self {
            period: 1.0 / hz,
            gate: Throttle::new(child),
            start: 0.0,
        }
    }
}

impl BtNode for RateController {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        let now = t.now();
        if self.gate.activate() {
            self.start = now;
        }
        if !self.gate.wants(elapsed(now, self.start, self.period)) {
            return Status::Running;
        }
        let s = self.gate.tick_child(t);
        if s == Status::Success {
            self.start = now;
        }
        s
    }
    fn halt(&mut self) {
        self.gate.halt();
    }
    fn reset(&mut self) {
        self.gate.reset();
    }
}

#[cfg(test)]
mod tests {
    use crate::nav2::NodeSpec;
    use crate::nav2::test_util::{cptp, drive, policy};

    #[test]
    fn period_counts_from_the_finished_plan() {
        // 1 Hz: the reset plan at t = 0 -> first replan at 1.0 s (step 10 or the first
        // decision after it); the plan finishes 1 s later, the next one 1 s after that.
        let mut p = policy(NodeSpec::RateController {
            hz: 1.0,
            child: cptp(),
        });
        let at = drive(&mut p, 40, &|_| 1.0, false);
        assert_eq!(at, vec![10, 30, 50]);
        // 10 Hz: as soon as the previous plan is seen to be done (0.1 s later).
        let mut p = policy(NodeSpec::RateController {
            hz: 10.0,
            child: cptp(),
        });
        let at = drive(&mut p, 12, &|_| 1.0, false);
        assert_eq!(at, vec![1, 12, 23, 34, 45, 56]);
    }

    #[test]
    fn a_failed_plan_does_not_restart_the_timer() {
        // After a failure the branch is halted (as its PipelineSequence does) and the
        // controller's first tick after idle plans again at once.
        let mut p = policy(NodeSpec::RateController {
            hz: 1.0,
            child: cptp(),
        });
        let at = drive(&mut p, 30, &|_| 1.0, true);
        assert_eq!(at[..3], [10, 21, 32]);
    }
}
