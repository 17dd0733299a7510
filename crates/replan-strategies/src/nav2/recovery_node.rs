use super::{BtNode, Child, Status, Tick, halt_all};

/// Nav2's RecoveryNode: ticks the first child; on its FAILURE ticks the second (the
/// recovery) and, if that succeeds, retries the first, up to `number_of_retries` times.
#[derive(Debug)]
pub(crate) struct RecoveryNode {
    retries: u32,
    children: Vec<Child>,
    current: usize,
    retry_count: u32,
}

impl RecoveryNode {
    pub(crate) fn new(retries: u32, children: Vec<Child>) -> Self {
        Self {
            retries,
            children,
            current: 0,
            retry_count: 0,
        }
    }
}

impl BtNode for RecoveryNode {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        while self.current < self.children.len() && self.retry_count <= self.retries {
            let s = self.children[self.current].tick(t);
            if self.current == 0 {
                match s {
                    Status::Success => {
                        self.halt();
                        return Status::Success;
                    }
                    Status::Failure if self.retry_count < self.retries => {
                        self.children[0].halt();
                        self.current = 1;
                    }
                    Status::Failure => {
                        self.halt();
                        return Status::Failure;
                    }
                    _ => return Status::Running,
                }
            } else {
                match s {
                    Status::Success => {
                        self.children[1].halt();
                        self.retry_count += 1;
                        self.current = 0;
                    }
                    Status::Failure => {
                        self.halt();
                        return Status::Failure;
                    }
                    _ => return Status::Running,
                }
            }
        }
        self.halt();
        Status::Failure
    }
    fn halt(&mut self) {
        halt_all(&mut self.children);
        self.current = 0;
        self.retry_count = 0;
    }
    fn reset(&mut self) {
        self.children.iter_mut().for_each(Child::reset);
        self.current = 0;
        self.retry_count = 0;
    }
}

#[cfg(test)]
mod tests {
    use crate::nav2::NodeSpec;
    use crate::nav2::test_util::{cptp, drive, policy};

    #[test]
    fn a_failed_plan_is_retried_at_once_after_the_recovery() {
        // RateController 1 Hz > RecoveryNode(1) [ComputePathToPose, ClearEntireCostmap]: a
        // failed plan is retried in the same tick, then the branch fails and starts over.
        let spec = NodeSpec::RateController {
            hz: 1.0,
            child: Box::new(NodeSpec::RecoveryNode {
                number_of_retries: 1,
                children: vec![*cptp(), NodeSpec::NoOp("ClearEntireCostmap".into())],
            }),
        };
        let mut p = policy(spec);
        // 10: plan; 20: failed -> recovery -> retry; 30: failed again -> branch fails;
        // 31: the rate controller starts over and plans at once.
        assert_eq!(drive(&mut p, 20, &|_| 1.0, true)[..4], [10, 20, 31, 41]);
        let mut p2 = policy(NodeSpec::RateController {
            hz: 1.0,
            child: Box::new(NodeSpec::RecoveryNode {
                number_of_retries: 1,
                children: vec![*cptp(), NodeSpec::NoOp("ClearEntireCostmap".into())],
            }),
        });
        assert_eq!(drive(&mut p2, 40, &|_| 1.0, false), vec![10, 30, 50]);
    }
}
