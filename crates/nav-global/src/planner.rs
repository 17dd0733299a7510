use nav_world::{BlockedGrid, Vec2};

/// The result of one planning call.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// World points from the start to the goal, in the order the local planner walks them.
    /// Fewer than two points means the planner failed (docs/original-behaviour.md §6).
    pub path: Vec<Vec2>,
}

impl Plan {
    pub fn success(&self) -> bool {
        self.path.len() >= 2
    }
}

/// A global planner. `&mut self` lets sampling planners keep their RNG (and optionally their
/// roadmap) across calls.
pub trait GlobalPlanner: Send + GlobalPlannerClone {
    /// Plans from `start` to `goal` on `map`.
    fn plan(&mut self, map: &BlockedGrid, start: Vec2, goal: Vec2) -> Plan;
    /// Restarts the planner's random stream (and forgets any roadmap) for a new episode.
    fn reseed(&mut self, seed: u64);
    /// Restarts the planner's streams as the original's NumPy streams of episode `seed`
    /// (`rng = "numpy"`). Default: [`GlobalPlanner::reseed`] (the planner keeps ChaCha).
    fn reseed_numpy(&mut self, seed: u64) {
        self.reseed(seed);
    }
    /// Legacy NumPy words drawn since [`GlobalPlanner::reseed_numpy`], if the planner draws
    /// from that stream.
    fn numpy_tie_words(&self) -> Option<u64> {
        None
    }
    /// Skips `words` legacy NumPy words (the ties of searches run elsewhere).
    fn skip_numpy_ties(&mut self, _words: u64) {}
    /// The CLI name: `dijkstra`, `prm` or `rrt-star`.
    fn name(&self) -> &'static str;
}

/// Cloning a boxed planner with its random stream and scratch state, so a forked episode plans
/// exactly as its parent would. Implemented for every `Clone` planner.
pub trait GlobalPlannerClone {
    fn box_clone(&self) -> Box<dyn GlobalPlanner>;
}

impl<T: GlobalPlanner + Clone + 'static> GlobalPlannerClone for T {
    fn box_clone(&self) -> Box<dyn GlobalPlanner> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn GlobalPlanner> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}
