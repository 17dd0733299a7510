//! Integration tests of the strategies on the built-in maps: the behaviour-tree importer and
//! Nav2's triggers in whole episodes.

mod bt_import;
mod bt_limits;
mod common;
mod nav2_episodes;
