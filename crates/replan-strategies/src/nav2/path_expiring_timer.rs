use super::{BtNode, Status, Tick, elapsed};

/// Nav2's PathExpiringTimer: FAILURE on its first tick; the timer restarts whenever the path
/// changes (a new plan), and once it reaches `seconds` the node returns SUCCESS and restarts
/// it. Halting keeps the timer, as in Nav2.
#[derive(Debug)]
pub(crate) struct PathExpiringTimer {
    seconds: f64,
    first_time: bool,
    /// `PolicyContext::plans` of the path being timed.
    path_id: u32,
    start: f64,
}

impl PathExpiringTimer {
    pub(crate) fn new(seconds: f64) -> Self {
        Self {
            seconds,
            first_time: true,
            path_id: 0,
            start: 0.0,
        }
    }
}

impl BtNode for PathExpiringTimer {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        let now = t.now();
        if self.first_time {
            self.first_time = false;
            self.path_id = t.ctx.plans;
            self.start = now;
            return Status::Failure;
        }
        if t.ctx.plans != self.path_id {
            self.path_id = t.ctx.plans;
            self.start = now;
        }
        if !elapsed(now, self.start, self.seconds) {
            return Status::Failure;
        }
        self.start = now;
        Status::Success
    }
    fn halt(&mut self) {}
    fn reset(&mut self) {
        self.first_time = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav2::test_util::Moment;

    fn tick(n: &mut PathExpiringTimer, step: u32, plans: u32) -> Status {
        let ctx = Moment {
            step,
            x: 0.0,
            speed: 0.0,
            plans,
            replans: 0,
        }
        .ctx();
        n.tick(&mut Tick {
            ctx: &ctx,
            prime: false,
            replan: false,
        })
    }

    #[test]
    fn expires_after_seconds_and_restarts() {
        let mut n = PathExpiringTimer::new(2.0);
        assert_eq!(tick(&mut n, 0, 1), Status::Failure); // first tick
        assert_eq!(tick(&mut n, 19, 1), Status::Failure);
        assert_eq!(tick(&mut n, 20, 1), Status::Success);
        assert_eq!(tick(&mut n, 21, 1), Status::Failure); // restarted
        assert_eq!(tick(&mut n, 40, 1), Status::Success);
    }

    #[test]
    fn a_new_path_resets_the_timer() {
        let mut n = PathExpiringTimer::new(2.0);
        assert_eq!(tick(&mut n, 0, 1), Status::Failure);
        assert_eq!(tick(&mut n, 15, 2), Status::Failure); // new path at 1.5 s
        assert_eq!(tick(&mut n, 20, 2), Status::Failure);
        assert_eq!(tick(&mut n, 34, 2), Status::Failure);
        assert_eq!(tick(&mut n, 35, 2), Status::Success);
        n.reset();
        assert_eq!(tick(&mut n, 99, 2), Status::Failure); // first tick again
    }
}
