use super::{BtNode, Status, Tick};

/// Nav2's ComputePathToPose as seen by the replanning decision: the first tick asks the
/// environment for a plan and returns RUNNING; the tick after the plan was made returns
/// SUCCESS, or FAILURE when the planner found no path (the old path is kept).
#[derive(Debug, Default)]
pub(crate) struct ComputePathToPose {
    /// (replans requested, successful plans) when the plan was asked for.
    pending: Option<(u32, u32)>,
}

impl BtNode for ComputePathToPose {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        if t.prime {
            self.pending = None;
            return Status::Success;
        }
        let (replans, plans) = (t.ctx.replans, t.ctx.plans);
        match self.pending {
            Some((r, p)) if replans > r => {
                self.pending = None;
                if plans > p {
                    Status::Success
                } else {
                    Status::Failure
                }
            }
            Some(_) => {
                // Not made yet (cannot happen with ReplanEnv): ask again.
                t.replan = true;
                Status::Running
            }
            None => {
                self.pending = Some((replans, plans));
                t.replan = true;
                Status::Running
            }
        }
    }
    fn halt(&mut self) {
        self.pending = None;
    }
    fn reset(&mut self) {
        self.pending = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav2::test_util::Moment;

    #[test]
    fn running_until_the_plan_is_made_then_success_or_failure() {
        let mut n = ComputePathToPose::default();
        let m = Moment {
            step: 1,
            x: 0.0,
            speed: 0.0,
            plans: 1,
            replans: 0,
        };
        let ctx = m.ctx();
        let mut t = Tick {
            ctx: &ctx,
            prime: false,
            replan: false,
        };
        assert_eq!(n.tick(&mut t), Status::Running);
        assert!(t.replan);
        let ok = Moment {
            step: 11,
            plans: 2,
            replans: 1,
            ..m
        }
        .ctx();
        let mut t = Tick {
            ctx: &ok,
            prime: false,
            replan: false,
        };
        assert_eq!(n.tick(&mut t), Status::Success);
        assert!(!t.replan);
        // a second request whose plan fails
        let mut t = Tick {
            ctx: &ok,
            prime: false,
            replan: false,
        };
        assert_eq!(n.tick(&mut t), Status::Running);
        let failed = Moment {
            step: 21,
            plans: 2,
            replans: 2,
            ..m
        }
        .ctx();
        let mut t = Tick {
            ctx: &failed,
            prime: false,
            replan: false,
        };
        assert_eq!(n.tick(&mut t), Status::Failure);
        // priming: the reset plan, no request
        let mut t = Tick {
            ctx: &failed,
            prime: true,
            replan: false,
        };
        assert_eq!(n.tick(&mut t), Status::Success);
        assert!(!t.replan);
    }
}
