//! Choosing a local planner by name (`--local dwa|mpc`).

use std::fmt;
use std::str::FromStr;

use crate::dwa::Dwa;
use crate::error::UnknownLocalPlanner;
use crate::mpc::{Mpc, MpcConfig};
use crate::planner::LocalPlanner;

/// The local planners the CLI knows. The default (DWA, the paper's) is the one default local
/// planner of the workspace.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Default,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum LocalPlannerKind {
    /// Dynamic Window Approach (docs/original-behaviour.md §7.1).
    #[default]
    Dwa,
    /// Sampling-based MPC (docs/original-behaviour.md §7.2).
    Mpc,
}

impl LocalPlannerKind {
    /// Every kind, in CLI order.
    pub const ALL: [Self; 2] = [Self::Dwa, Self::Mpc];

    /// The CLI name: `dwa` or `mpc`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Dwa => "dwa",
            Self::Mpc => "mpc",
        }
    }
}

impl fmt::Display for LocalPlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LocalPlannerKind {
    type Err = UnknownLocalPlanner;

    /// Exact CLI names (`dwa`, `mpc`), case-sensitive like the other CLI names.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownLocalPlanner(s.to_owned()))
    }
}

/// The original's planner of `kind` with default parameters. `seed` keys the MPC's random
/// stream (the DWA is deterministic and ignores it).
pub fn build_local(kind: LocalPlannerKind, seed: u64) -> Box<dyn LocalPlanner> {
    match kind {
        LocalPlannerKind::Dwa => Box::new(Dwa::default()),
        LocalPlannerKind::Mpc => {
            Box::new(Mpc::new(MpcConfig::default(), seed).expect("the default MPC config is valid"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_rejected() {
        for k in LocalPlannerKind::ALL {
            assert_eq!(k.to_string().parse::<LocalPlannerKind>(), Ok(k));
            assert_eq!(build_local(k, 3).name(), k.name());
        }
        let err = "DWA".parse::<LocalPlannerKind>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown local planner `DWA`: expected `dwa` or `mpc`"
        );
        assert!("pure-pursuit".parse::<LocalPlannerKind>().is_err());
    }

    #[test]
    fn max_speeds_are_the_original_bounds() {
        let dwa = build_local(LocalPlannerKind::Dwa, 0).max_speed();
        let mpc = build_local(LocalPlannerKind::Mpc, 0).max_speed();
        assert!((dwa - 2.002_498_439_450_078).abs() < 1e-12, "{dwa}");
        assert!((mpc - 4.001_249_804_748_512).abs() < 1e-12, "{mpc}");
    }
}
