use nav_world::{Vec2, math::norm};

use super::throttle::Throttle;
use super::{BtNode, Child, Status, Tick};

/// Nav2's DistanceController: ticks its child on the first tick after idle, while the child
/// runs, and once the robot is `distance` metres (Euclidean displacement, not path length)
/// from the pose stored at the start and after every child SUCCESS.
#[derive(Debug)]
pub(crate) struct DistanceController {
    distance: f64,
    gate: Throttle,
    start: Vec2,
}

impl DistanceController {
    pub(crate) fn new(distance: f64, child: Child) -> Self {
        Self {
            distance,
            gate: Throttle::new(child),
            start: Vec2::ZERO,
        }
    }
}

impl BtNode for DistanceController {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        let here = t.ctx.pose.pos();
        if self.gate.activate() {
            self.start = here;
        }
        if !self.gate.wants(norm(here - self.start) >= self.distance) {
            return Status::Running;
        }
        let s = self.gate.tick_child(t);
        if s == Status::Success {
            self.start = here;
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
    fn replans_per_metre_of_displacement_from_the_last_plan() {
        // 1.25 m/s, 0.125 m per step: 1 m from the reset pose at step 9; that plan is done at
        // step 19 (x = 2.25), so the next trigger is at x = 3.25 (step 27).
        let mut p = policy(NodeSpec::DistanceController {
            distance: 1.0,
            child: cptp(),
        });
        let at = drive(&mut p, 30, &|_| 1.25, false);
        assert_eq!(at, vec![9, 27, 45]);
        // standing still never replans
        let mut p = policy(NodeSpec::DistanceController {
            distance: 1.0,
            child: cptp(),
        });
        assert!(drive(&mut p, 60, &|_| 0.0, false).is_empty());
    }
}
