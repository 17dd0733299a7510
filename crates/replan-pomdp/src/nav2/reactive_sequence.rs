use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's ReactiveSequence: every tick from the first child; a RUNNING child halts the
/// children after it; the first FAILURE fails the sequence.
#[derive(Debug)]
pub(crate) struct ReactiveSequence {
    children: Vec<Child>,
}

impl ReactiveSequence {
    pub(crate) fn new(children: Vec<Child>) -> Self {
        Self { children }
    }
}

impl BtNode for ReactiveSequence {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        for k in 0..self.children.len() {
            match self.children[k].tick(t) {
                Status::Running => {
                    halt_all(&mut self.children[k + 1..]);
                    return Status::Running;
                }
                Status::Failure => {
                    halt_all(&mut self.children);
                    return Status::Failure;
                }
                _ => {}
            }
        }
        halt_all(&mut self.children);
        Status::Success
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
    }
}
