use super::{BtNode, Status, Tick};

/// Nav2's GoalUpdated: SUCCESS when the goal changed since its last tick; the goal of an
/// episode is fixed, so always FAILURE.
#[derive(Debug)]
pub(crate) struct GoalUpdated;

impl BtNode for GoalUpdated {
    fn tick(&mut self, _t: &mut Tick<'_, '_>) -> Status {
        Status::Failure
    }
    fn halt(&mut self) {}
    fn reset(&mut self) {}
}
