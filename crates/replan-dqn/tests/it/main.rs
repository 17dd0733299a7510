//! Integration tests of replan-dqn (one test binary).

mod chain_env;
mod models;
mod training;
