use super::{BtNode, Status, Tick};

/// Nav2's GlobalUpdatedGoal: SUCCESS when the goal changed. Nav2 also returns SUCCESS on its
/// very first tick (to force the first plan); here the reset plan is that first plan and the
/// goal is fixed, so always FAILURE.
#[derive(Debug)]
pub(crate) struct GlobalUpdatedGoal;

impl BtNode for GlobalUpdatedGoal {
    fn tick(&mut self, _t: &mut Tick<'_, '_>) -> Status {
        Status::Failure
    }
    fn halt(&mut self) {}
    fn reset(&mut self) {}
}
