use super::{BtNode, Child, Status, Tick};

/// BT.CPP's Inverter: SUCCESS and FAILURE swapped, RUNNING passed through.
#[derive(Debug)]
pub(crate) struct Inverter {
    child: Child,
}

impl Inverter {
    pub(crate) fn new(child: Child) -> Self {
        Self { child }
    }
}

impl BtNode for Inverter {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        match self.child.tick(t) {
            Status::Success => Status::Failure,
            Status::Failure => Status::Success,
            s => s,
        }
    }
    fn halt(&mut self) {
        self.child.halt();
    }
    fn reset(&mut self) {
        self.child.reset();
    }
}
