use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's Sequence and Fallback, one algorithm with the outcomes swapped: children in order
/// from the one that was running; the first child returning `decisive` (FAILURE for a Sequence,
/// SUCCESS for a Fallback) ends the node with it and restarts it; the other outcome when every
/// child returned it.
#[derive(Debug)]
pub(crate) struct Ordered {
    children: Vec<Child>,
    current: usize,
    decisive: Status,
    exhausted: Status,
}

impl Ordered {
    pub(crate) fn sequence(children: Vec<Child>) -> Self {
        Self::new(children, Status::Failure, Status::Success)
    }
    pub(crate) fn fallback(children: Vec<Child>) -> Self {
        Self::new(children, Status::Success, Status::Failure)
    }
    fn new(children: Vec<Child>, decisive: Status, exhausted: Status) -> Self {
        Self {
            children,
            current: 0,
            decisive,
            exhausted,
        }
    }
}

impl BtNode for Ordered {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        while self.current < self.children.len() {
            match self.children[self.current].tick(t) {
                Status::Running => return Status::Running,
                s if s == self.decisive => {
                    self.halt();
                    return s;
                }
                _ => self.current += 1,
            }
        }
        self.halt();
        self.exhausted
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

#[cfg(test)]
mod tests {
    use crate::nav2::NodeSpec;
    use crate::nav2::test_util::{cptp, drive, policy};

    #[test]
    fn plans_only_when_the_first_child_fails() {
        // Fallback(Inverter(PathExpiringTimer 2 s), ComputePathToPose): replan once the path
        // is 2 s old. The timer restarts when it first sees the new path: the Fallback resumes
        // at the running ComputePathToPose, so that is the tick after the plan is done.
        let spec = NodeSpec::Fallback(vec![
            NodeSpec::Inverter(Box::new(NodeSpec::PathExpiringTimer { seconds: 2.0 })),
            *cptp(),
        ]);
        let mut p = policy(spec);
        assert_eq!(drive(&mut p, 70, &|_| 1.0, false), vec![20, 51, 82]);
    }
}
