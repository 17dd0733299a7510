//! Integration tests of the replanning POMDP on the built-in maps.

mod bt_import;
mod common;
mod env_episode;
mod feasibility;
mod fork;
mod golden;
mod nav2_episodes;
mod numpy;
mod timing;
