use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Never replans: the only plan is the one made at reset.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoReplan;

impl ReplanPolicy for NoReplan {
    fn name(&self) -> String {
        "no-replan".into()
    }
    fn reset(&mut self, _seed: u64) {}
    fn act(&mut self, _ctx: &PolicyContext<'_>) -> Action {
        Action::Keep
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(*self))
    }
}
