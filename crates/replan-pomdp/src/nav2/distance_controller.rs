use nav_world::{Vec2, math::norm};

use super::{BtNode, Child, Status, Tick};

/// Nav2's DistanceController: ticks its child on the first tick after idle, while the child
/// runs, and once the robot is `distance` metres (Euclidean displacement, not path length)
/// from the pose stored at the start and after every child SUCCESS.
#[derive(Debug)]
pub(crate) struct DistanceController {
    distance: f64,
    child: Child,
    active: bool,
    first_time: bool,
    start: Vec2,
}

impl DistanceController {
    pub(crate) fn new(distance: f64, child: Child) -> Self {
        Self {
            distance,
            child,
            active: false,
            first_time: true,
            start: Vec2::ZERO,
        }
    }
}

impl BtNode for DistanceController {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        let here = t.ctx.pose.pos();
        if !self.active {
            self.active = true;
            self.start = here;
            self.first_time = true;
        }
        if self.first_time
            || self.child.status() == Status::Running
            || norm(here - self.start) >= self.distance
        {
            self.first_time = false;
            match self.child.tick(t) {
                Status::Running => Status::Running,
                Status::Success => {
                    self.start = here;
                    Status::Success
                }
                _ => Status::Failure,
            }
        } else {
            Status::Running
        }
    }
    fn halt(&mut self) {
        self.child.halt();
        self.active = false;
    }
    fn reset(&mut self) {
        self.child.reset();
        self.active = false;
        self.first_time = true;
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
