use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's ReactiveFallback: every tick from the first child; a RUNNING child halts the
/// children after it; the first SUCCESS succeeds.
#[derive(Debug)]
pub(crate) struct ReactiveFallback {
    children: Vec<Child>,
}

impl ReactiveFallback {
    pub(crate) fn new(children: Vec<Child>) -> Self {
        Self { children }
    }
}

impl BtNode for ReactiveFallback {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        for k in 0..self.children.len() {
            match self.children[k].tick(t) {
                Status::Running => {
                    halt_all(&mut self.children[k + 1..]);
                    return Status::Running;
                }
                Status::Success => {
                    halt_all(&mut self.children);
                    return Status::Success;
                }
                _ => {}
            }
        }
        halt_all(&mut self.children);
        Status::Failure
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
    }
}
