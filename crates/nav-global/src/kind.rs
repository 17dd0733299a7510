//! Choosing a global planner by name and building it with the fidelity options.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::dijkstra::{Dijkstra, DijkstraConfig};
use crate::planner::GlobalPlanner;
use crate::prm::{Prm, PrmConfig};
use crate::rrt_star::{RrtStar, RrtStarConfig};

/// The global planners. Serde names are snake_case (`dijkstra`, `prm`, `rrt_star`, and the CLI
/// spelling `rrt-star` is accepted too); `FromStr`/`Display` use the CLI names. The default
/// (Dijkstra, the paper's) is the one default global planner of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlobalPlannerKind {
    #[default]
    Dijkstra,
    Prm,
    #[serde(alias = "rrt-star")]
    RrtStar,
}

impl GlobalPlannerKind {
    pub const ALL: [GlobalPlannerKind; 3] = [Self::Dijkstra, Self::Prm, Self::RrtStar];

    /// The CLI name: `dijkstra`, `prm` or `rrt-star`.
    pub fn cli_name(self) -> &'static str {
        match self {
            Self::Dijkstra => "dijkstra",
            Self::Prm => "prm",
            Self::RrtStar => "rrt-star",
        }
    }
}

impl fmt::Display for GlobalPlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.cli_name())
    }
}

/// An unknown planner name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("nav-global: unknown global planner {name:?}; expected one of: dijkstra, prm, rrt-star")]
pub struct UnknownPlanner {
    pub name: String,
}

impl FromStr for GlobalPlannerKind {
    type Err = UnknownPlanner;

    /// Accepts the CLI names and `rrt_star`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "dijkstra" => Ok(Self::Dijkstra),
            "prm" => Ok(Self::Prm),
            "rrt-star" | "rrt_star" => Ok(Self::RrtStar),
            _ => Err(UnknownPlanner {
                name: s.to_string(),
            }),
        }
    }
}

/// The fidelity switches of the global planners. Every default is the original's behaviour;
/// see each planner's options for details.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GlobalConfig {
    /// Dijkstra descent keeps its blocked-direction flags for the whole path (QUIRK). Default `true`.
    pub sticky_flags: bool,
    /// PRM keeps its samples across plans until reseed. Default `false` (QUIRK: a new roadmap
    /// at every plan).
    pub prm_keep_roadmap: bool,
    /// RRT* really rewires (textbook RRT*). Default `false` (QUIRK: the rewire is a no-op).
    pub rrt_real_rewire: bool,
    /// RRT* reconstructs goal <- last vertex <- ... <- start and fails when the goal was never
    /// reached. Default `false` (QUIRK: skips the last vertex, doubles the start, and returns a
    /// path to the vertex nearest the goal when the goal was never reached).
    pub rrt_fix_reconstruction: bool,
}

impl GlobalConfig {
    /// The original's behaviour, bugs included (the default).
    pub const fn original() -> Self {
        Self {
            sticky_flags: true,
            prm_keep_roadmap: false,
            rrt_real_rewire: false,
            rrt_fix_reconstruction: false,
        }
    }

    /// Every planner bug fixed, every constant unchanged.
    pub const fn fixed() -> Self {
        Self {
            sticky_flags: false,
            prm_keep_roadmap: true,
            rrt_real_rewire: true,
            rrt_fix_reconstruction: true,
        }
    }
}

impl Default for GlobalConfig {
    fn default() -> Self {
        Self::original()
    }
}

/// Builds a planner of `kind` with the original's constants and the given switches. `seed`
/// keys the planner's own random stream (Dijkstra ties, PRM or RRT* sampling).
pub fn build_global(
    kind: GlobalPlannerKind,
    opts: &GlobalConfig,
    seed: u64,
) -> Box<dyn GlobalPlanner> {
    match kind {
        GlobalPlannerKind::Dijkstra => Box::new(Dijkstra::new(
            DijkstraConfig {
                sticky_flags: opts.sticky_flags,
            },
            seed,
        )),
        GlobalPlannerKind::Prm => Box::new(Prm::new(
            PrmConfig {
                keep_roadmap: opts.prm_keep_roadmap,
                ..PrmConfig::default()
            },
            seed,
        )),
        GlobalPlannerKind::RrtStar => Box::new(RrtStar::new(
            RrtStarConfig {
                real_rewire: opts.rrt_real_rewire,
                fix_reconstruction: opts.rrt_fix_reconstruction,
                ..RrtStarConfig::default()
            },
            seed,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in GlobalPlannerKind::ALL {
            assert_eq!(k.cli_name().parse::<GlobalPlannerKind>(), Ok(k));
            assert_eq!(
                build_global(k, &GlobalConfig::original(), 0).name(),
                k.cli_name()
            );
        }
        let e = "astar".parse::<GlobalPlannerKind>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "nav-global: unknown global planner \"astar\"; expected one of: dijkstra, prm, rrt-star"
        );
        assert_eq!(
            serde_json::to_string(&GlobalPlannerKind::RrtStar).unwrap(),
            "\"rrt_star\""
        );
        let k: GlobalPlannerKind = serde_json::from_str("\"rrt-star\"").unwrap();
        assert_eq!(k, GlobalPlannerKind::RrtStar);
        assert!(serde_json::from_str::<GlobalPlannerKind>("\"rrt\"").is_err());
    }

    #[test]
    fn options_presets_and_serde() {
        assert_eq!(GlobalConfig::default(), GlobalConfig::original());
        let o: GlobalConfig = serde_json::from_str("{\"sticky_flags\": false}").unwrap();
        assert_eq!(
            o,
            GlobalConfig {
                sticky_flags: false,
                ..GlobalConfig::original()
            }
        );
        assert!(serde_json::from_str::<GlobalConfig>("{\"sticky\": false}").is_err());
        let f = GlobalConfig::fixed();
        assert!(
            !f.sticky_flags && f.prm_keep_roadmap && f.rrt_real_rewire && f.rrt_fix_reconstruction
        );
    }
}
