use super::{BtNode, Child, Status, Tick, halt_all};

/// Nav2's PipelineSequence: every tick re-ticks the children before the furthest one reached,
/// so earlier children keep running beside later ones; a FAILURE halts all and fails.
#[derive(Debug)]
pub(crate) struct PipelineSequence {
    children: Vec<Child>,
    last_ticked: usize,
}

impl PipelineSequence {
    pub(crate) fn new(children: Vec<Child>) -> Self {
        Self {
            children,
            last_ticked: 0,
        }
    }
}

impl BtNode for PipelineSequence {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        for k in 0..self.children.len() {
            match self.children[k].tick(t) {
                Status::Failure => {
                    self.halt();
                    return Status::Failure;
                }
                Status::Running if k >= self.last_ticked => {
                    self.last_ticked = k;
                    return Status::Running;
                }
                _ => {}
            }
        }
        self.halt();
        Status::Success
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
        self.last_ticked = 0;
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
        self.last_ticked = 0;
    }
}
