use thiserror::Error;

/// Errors of building or resetting the environment.
#[derive(Debug, Error)]
pub enum EnvError {
    #[error("scenario: {0}")]
    Scenario(#[from] nav_agents::ScenarioError),
    #[error(
        "no feasible scenario for seed {seed} after {attempts} draws (start/goal clearance, a plan, and the minimum path length must all pass; check the map and the scenario's candidates)"
    )]
    Infeasible { seed: u64, attempts: u32 },
    #[error("environment: {0}")]
    Build(String),
}
