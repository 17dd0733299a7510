use super::{BtNode, Status, Tick};

/// An action that does not take part in the replanning decision (PlannerSelector,
/// ControllerSelector, recovery actions such as ClearEntireCostmap: the costmap is rebuilt
/// from the scan at every plan anyway): SUCCESS at once.
#[derive(Debug)]
pub(crate) struct NoOp;

impl BtNode for NoOp {
    fn tick(&mut self, _t: &mut Tick<'_, '_>) -> Status {
        Status::Success
    }
    fn halt(&mut self) {}
    fn reset(&mut self) {}
}
