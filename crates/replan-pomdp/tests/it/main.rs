//! Integration tests of the replanning POMDP on the built-in maps.

mod common;
mod env_episode;
mod feasibility;
mod fork;
mod golden;
mod numpy;
mod timing;
