use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's ReactiveSequence and ReactiveFallback, one algorithm with the outcomes swapped:
/// every tick from the first child; a RUNNING child halts the children after it; the first
/// child returning `decisive` (FAILURE for a sequence, SUCCESS for a fallback) ends the node
/// with it; the other outcome when every child returned it.
#[derive(Debug)]
pub(crate) struct Reactive {
    children: Vec<Child>,
    decisive: Status,
    exhausted: Status,
}

impl Reactive {
    pub(crate) fn sequence(children: Vec<Child>) -> Self {
        Self {
            children,
            decisive: Status::Failure,
            exhausted: Status::Success,
        }
    }
    pub(crate) fn fallback(children: Vec<Child>) -> Self {
        Self {
            children,
            decisive: Status::Success,
            exhausted: Status::Failure,
        }
    }
}

impl BtNode for Reactive {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        for k in 0..self.children.len() {
            match self.children[k].tick(t) {
                Status::Running => {
                    halt_all(&mut self.children[k + 1..]);
                    return Status::Running;
                }
                s if s == self.decisive => {
                    halt_all(&mut self.children);
                    return s;
                }
                _ => {}
            }
        }
        halt_all(&mut self.children);
        self.exhausted
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
    }
}
