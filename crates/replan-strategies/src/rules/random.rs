use nav_world::rng::{self, SimRng, stream};
use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Replans with probability 1/2 at every decision, from the episode's policy stream.
#[derive(Debug, Clone)]
pub struct RandomReplan {
    rng: SimRng,
}

impl Default for RandomReplan {
    fn default() -> Self {
        Self {
            rng: rng::stream_rng(0, stream::POLICY),
        }
    }
}

impl ReplanPolicy for RandomReplan {
    fn name(&self) -> String {
        "random".into()
    }
    fn reset(&mut self, seed: u64) {
        self.rng = rng::stream_rng(seed, stream::POLICY);
    }
    fn act(&mut self, _ctx: &PolicyContext<'_>) -> Action {
        if rng::below(&mut self.rng, 2) == 1 {
            Action::Replan
        } else {
            Action::Keep
        }
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(self.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::test_util::ctx;

    #[test]
    fn about_half_and_reproducible() {
        let mut p = RandomReplan::default();
        p.reset(5);
        let a: Vec<Action> = (0..1000).map(|k| p.act(&ctx(k, 0.0, 0.0, 9.0))).collect();
        p.reset(5);
        let b: Vec<Action> = (0..1000).map(|k| p.act(&ctx(k, 0.0, 0.0, 9.0))).collect();
        assert_eq!(a, b);
        let n = a.iter().filter(|&&x| x == Action::Replan).count();
        assert!((440..560).contains(&n), "{n}");
    }
}
