//! The identity of a summary group: (map, global planner, local planner, strategy).

use serde::{Deserialize, Serialize};

use crate::episode::EpisodeRecord;

/// The identity of a summary group.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct GroupKey {
    /// Map name.
    pub map: String,
    /// Global planner name.
    pub global: String,
    /// Local planner name.
    pub local: String,
    /// Strategy name.
    pub strategy: String,
}

impl GroupKey {
    /// The key of a record.
    pub fn of(r: &EpisodeRecord) -> GroupKey {
        GroupKey {
            map: r.map.clone(),
            global: r.global.clone(),
            local: r.local.clone(),
            strategy: r.strategy.clone(),
        }
    }

    pub(crate) fn matches(&self, r: &EpisodeRecord) -> bool {
        self.holds(r, &self.strategy)
    }

    /// `r` belongs to this key's block (map, planner pair) with strategy `label`.
    pub(crate) fn holds(&self, r: &EpisodeRecord, label: &str) -> bool {
        self.map == r.map && self.global == r.global && self.local == r.local && r.strategy == label
    }
}
