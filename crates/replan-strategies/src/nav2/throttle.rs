//! The gate Nav2's throttling decorators share (RateController, DistanceController,
//! SpeedController): the child is ticked on the first tick after idle, while it runs, and when
//! the decorator's own condition is due; otherwise the decorator reports RUNNING.

use super::{Child, Status, Tick};

#[derive(Debug)]
pub(crate) struct Throttle {
    child: Child,
    active: bool,
    first_time: bool,
}

impl Throttle {
    pub(crate) fn new(child: Child) -> Self {
        Self {
            child,
            active: false,
            first_time: true,
        }
    }

    /// True on the first tick after idle: the caller restarts its reference (time, pose) then.
    pub(crate) fn activate(&mut self) -> bool {
        if self.active {
            return false;
        }
        self.active = true;
        self.first_time = true;
        true
    }

    /// Whether this tick goes to the child: the first tick, a running child, or `due`.
    pub(crate) fn wants(&mut self, due: bool) -> bool {
        let go = self.first_time || self.child.status() == Status::Running || due;
        if go {
            self.first_time = false;
        }
        go
    }

    /// Ticks the child; IDLE from it counts as FAILURE, as in Nav2's decorators.
    pub(crate) fn tick_child(&mut self, t: &mut Tick<'_, '_>) -> Status {
        match self.child.tick(t) {
            Status::Running => Status::Running,
            Status::Success => Status::Success,
            _ => Status::Failure,
        }
    }

    pub(crate) fn halt(&mut self) {
        self.child.halt();
        self.active = false;
    }

    pub(crate) fn reset(&mut self) {
        self.child.reset();
        self.active = false;
        self.first_time = true;
    }
}
