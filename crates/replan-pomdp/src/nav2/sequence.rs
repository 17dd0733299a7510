use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's Sequence: children in order from the one that was running; a FAILURE fails the
/// sequence and restarts it; SUCCESS when every child succeeded.
#[derive(Debug)]
pub(crate) struct Sequence {
    children: Vec<Child>,
    current: usize,
}

impl Sequence {
    pub(crate) fn new(children: Vec<Child>) -> Self {
        Self {
            children,
            current: 0,
        }
    }
}

impl BtNode for Sequence {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        while self.current < self.children.len() {
            match self.children[self.current].tick(t) {
                Status::Running => return Status::Running,
                Status::Failure => {
                    self.halt();
                    return Status::Failure;
                }
                _ => self.current += 1,
            }
        }
        self.halt();
        Status::Success
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
        self.current = 0;
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
        self.current = 0;
    }
}
