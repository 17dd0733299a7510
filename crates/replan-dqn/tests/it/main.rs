//! Integration tests of replan-dqn (one test binary).

mod chain_env;
mod controls;
mod models;
mod training;
