use thiserror::Error;

/// Errors of building or resetting the environment.
#[derive(Debug, Error)]
pub enum EnvError {
    #[error("scenario: {0}")]
    Scenario(#[from] nav_agents::ScenarioError),
    #[error(
        "the input cannot give a scenario: seed {seed}: all {attempts} draws rejected, mostly by rule \"{}\" ({rejections}; minimum path {required_m:.2} m); check the map and the scenario's start/goal candidates", .rejections.main_rule().describe()
    )]
    Infeasible {
        seed: u64,
        attempts: u32,
        rejections: Rejections,
        required_m: f64,
    },
    #[error("rng numpy: episode seed {seed} is out of range (NumPy seeds are 0 to 2^32 - 1)")]
    NumpySeed { seed: u64 },
    #[error("scenario set: no entry for episode seed {seed}")]
    NotInSet { seed: u64 },
    #[error(
        "scenario set: the entry of seed {seed} fails the feasibility test \"{}\" in this simulator", .rule.describe()
    )]
    SetInfeasible { seed: u64, rule: RejectRule },
    #[error("environment: {0}")]
    Build(String),
}

/// The feasibility rule that rejected a scenario draw (docs/original-behaviour.md §2.4), in test
/// order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RejectRule {
    /// The start is within the spawn clearance of a pillar or obstacle.
    StartBlocked,
    /// The goal is within the spawn clearance of a pillar or obstacle.
    GoalBlocked,
    /// The global planner found no path (also start = goal).
    NoPath,
    /// The optimal path is shorter than the scenario's minimum.
    TooShort,
}

impl RejectRule {
    /// A short description for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Self::StartBlocked => "no free start",
            Self::GoalBlocked => "no free goal",
            Self::NoPath => "goal unreachable",
            Self::TooShort => "path shorter than the minimum",
        }
    }
}

/// Rejected draws of one feasibility loop, counted by rule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rejections {
    pub start_blocked: u32,
    pub goal_blocked: u32,
    pub no_path: u32,
    pub too_short: u32,
}

impl Rejections {
    pub fn add(&mut self, rule: RejectRule) {
        *self.count_mut(rule) += 1;
    }

    fn count_mut(&mut self, rule: RejectRule) -> &mut u32 {
        match rule {
            RejectRule::StartBlocked => &mut self.start_blocked,
            RejectRule::GoalBlocked => &mut self.goal_blocked,
            RejectRule::NoPath => &mut self.no_path,
            RejectRule::TooShort => &mut self.too_short,
        }
    }

    pub fn count(&self, rule: RejectRule) -> u32 {
        match rule {
            RejectRule::StartBlocked => self.start_blocked,
            RejectRule::GoalBlocked => self.goal_blocked,
            RejectRule::NoPath => self.no_path,
            RejectRule::TooShort => self.too_short,
        }
    }

    pub fn total(&self) -> u32 {
        self.start_blocked + self.goal_blocked + self.no_path + self.too_short
    }

    /// The rule with the most rejections (the first in test order on a tie).
    pub fn main_rule(&self) -> RejectRule {
        let mut best = RejectRule::StartBlocked;
        for r in Self::RULES {
            if self.count(r) > self.count(best) {
                best = r;
            }
        }
        best
    }

    const RULES: [RejectRule; 4] = [
        RejectRule::StartBlocked,
        RejectRule::GoalBlocked,
        RejectRule::NoPath,
        RejectRule::TooShort,
    ];
}

impl std::fmt::Display for Rejections {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = Self::RULES
            .iter()
            .map(|&r| format!("{} {}", r.describe(), self.count(r)))
            .collect();
        f.write_str(&parts.join(", "))
    }
}
