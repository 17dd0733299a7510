use super::{BtNode, Child, Status, Tick, halt_all};

/// BT.CPP's Fallback: children in order from the one that was running; the first SUCCESS
/// succeeds; FAILURE when every child failed.
#[derive(Debug)]
pub(crate) struct Fallback {
    children: Vec<Child>,
    current: usize,
}

impl Fallback {
    pub(crate) fn new(children: Vec<Child>) -> Self {
        Self {
            children,
            current: 0,
        }
    }
}

impl BtNode for Fallback {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        while self.current < self.children.len() {
            match self.children[self.current].tick(t) {
                Status::Running => return Status::Running,
                Status::Success => {
                    self.halt();
                    return Status::Success;
                }
                _ => self.current += 1,
            }
        }
        self.halt();
        Status::Failure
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
