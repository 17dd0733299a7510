use super::throttle::Throttle;
use super::{BtNode, Child, Status, Tick, elapsed};

/// Ports of Nav2's SpeedController (rates in Hz, speeds in m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpeedConfig {
    pub min_rate: f64,
    pub max_rate: f64,
    pub min_speed: f64,
    pub max_speed: f64,
}

/// Nav2's rate for a speed: linear from `min_rate` at `min_speed` to `max_rate` at
/// `max_speed`, clamped to [min_rate, max_rate].
pub fn scaled_rate(
    speed: f64,
    min_rate: f64,
    max_rate: f64,
    min_speed: f64,
    max_speed: f64,
) -> f64 {
    let r = (speed - min_speed) / (max_speed - min_speed) * (max_rate - min_rate) + min_rate;
    r.min(max_rate).max(min_rate)
}

/// Nav2's SpeedController: ticks its child on the first tick after idle, while the child runs,
/// and whenever the current period has elapsed; only then is the period recomputed from the
/// robot's speed (hypot(vx, vy)) and the timer restarted. The first period is `1/max_rate`.
/// The goal never changes here, so the goal-change reset never happens.
#[derive(Debug)]
pub(crate) struct SpeedController {
    p: SpeedConfig,
    gate: Throttle,
    period: f64,
    start: f64,
}

impl SpeedController {
    pub(crate) fn new(p: SpeedConfig, child: Child) -> Self {
        Self {
            period: 1.0 / p.max_rate,
            p,
            gate: Throttle::new(child),
            start: 0.0,
        }
    }
}

impl BtNode for SpeedController {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        let now = t.now();
        if self.gate.activate() {
            self.period = 1.0 / self.p.max_rate;
            self.start = now;
        }
        let expired = elapsed(now, self.start, self.period);
        if !self.gate.wants(expired) {
            return Status::Running;
        }
        if expired {
            let v = t.ctx.velocity;
            let speed = libm::hypot(v.vx, v.vy);
            let p = self.p;
            self.period =
                1.0 / scaled_rate(speed, p.min_rate, p.max_rate, p.min_speed, p.max_speed);
            self.start = now;
        }
        self.gate.tick_child(t)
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
    use super::*;
    use crate::nav2::NodeSpec;
    use crate::nav2::test_util::{cptp, drive, policy};

    fn tree() -> NodeSpec {
        // Nav2's shipped tree: 0.1-1.0 Hz over 0-0.26 m/s
        NodeSpec::SpeedController {
            min_rate: 0.1,
            max_rate: 1.0,
            min_speed: 0.0,
            max_speed: 0.26,
            child: cptp(),
        }
    }

    #[test]
    fn rate_is_linear_in_speed_and_clamped() {
        assert_eq!(scaled_rate(0.0, 0.1, 1.0, 0.0, 0.26), 0.1);
        assert!((scaled_rate(0.13, 0.1, 1.0, 0.0, 0.26) - 0.55).abs() < 1e-12);
        assert_eq!(scaled_rate(0.26, 0.1, 1.0, 0.0, 0.26), 1.0);
        assert_eq!(scaled_rate(2.0, 0.1, 1.0, 0.0, 0.26), 1.0);
    }

    #[test]
    fn at_max_speed_every_second_counted_from_the_last_trigger() {
        // The first period is 1/max_rate = 1 s from the reset; the timer restarts at the tick
        // where the period has elapsed (not when the plan finishes).
        // The period also elapses while the plan runs: that tick restarts the timer.
        let mut p = policy(tree());
        assert_eq!(drive(&mut p, 40, &|_| 2.0, false), vec![10, 30, 50]);
    }

    #[test]
    fn at_zero_speed_the_period_grows_to_ten_seconds() {
        // First trigger at 1 s (the initial period); the speed there is 0, so the next
        // period is 1/0.1 = 10 s, counted from that trigger.
        let mut p = policy(tree());
        assert_eq!(drive(&mut p, 150, &|_| 0.0, false), vec![10, 110]);
    }

    #[test]
    fn at_mid_speed_the_period_is_recomputed_only_when_elapsed() {
        // 0.13 m/s -> 0.55 Hz -> 1/0.55 = 1.818 s. The speed jumps to max at step 15, inside
        // that period: the running period is kept; the next one (from step 29) is 1 s, and it
        // elapses at step 39 while that plan runs, so the third trigger is at step 49.
        let mut p = policy(tree());
        let at = drive(&mut p, 60, &|k| if k < 15 { 0.13 } else { 2.0 }, false);
        assert_eq!(at[..3], [10, 29, 49]);
    }
}
