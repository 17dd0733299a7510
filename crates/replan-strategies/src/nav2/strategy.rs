//! The `nav2-*` strategies: Nav2's shipped replanning trees as [`NodeSpec`]s, with their
//! parameters and defaults.

use super::NodeSpec;

/// One of the `nav2-*` strategies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Nav2Kind {
    Rate,
    Distance,
    Speed,
    PathExpiring,
    PathInvalid,
    Consistent,
}

/// How a parameter is validated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// A rate or a period: finite and > 0 (Nav2 refuses rates <= 0).
    Positive,
    /// A distance, a speed or a duration: finite and >= 0.
    NonNegative,
}

/// A parameter: its name (Nav2's port name), default and bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    pub name: &'static str,
    pub default: f64,
    pub bound: Bound,
    /// What it is, with its unit (for messages and docs).
    pub about: &'static str,
}

const fn p(name: &'static str, default: f64, bound: Bound, about: &'static str) -> Param {
    Param {
        name,
        default,
        bound,
        about,
    }
}

use Bound::{NonNegative, Positive};
const RATE: [Param; 1] = [p("hz", 1.0, Positive, "replanning rate, Hz")];
const DISTANCE: [Param; 1] = [p(
    "distance",
    1.0,
    NonNegative,
    "displacement between plans, m",
)];
const SPEED: [Param; 4] = [
    p("min_rate", 0.1, Positive, "rate at min_speed, Hz"),
    p("max_rate", 1.0, Positive, "rate at max_speed, Hz"),
    p("min_speed", 0.0, NonNegative, "speed of min_rate, m/s"),
    p("max_speed", 0.26, NonNegative, "speed of max_rate, m/s"),
];
const PATH_EXPIRING: [Param; 1] = [p(
    "seconds",
    10.0,
    NonNegative,
    "path age that triggers a plan, s",
)];
const PATH_INVALID: [Param; 1] = [p("hz", 1.0, Positive, "rate of the validity check, Hz")];
const CONSISTENT: [Param; 2] = [
    p("hz", 2.0, Positive, "rate of the checks, Hz"),
    p(
        "seconds",
        10.0,
        NonNegative,
        "path age that triggers a plan, s",
    ),
];

impl Nav2Kind {
    /// Every kind, in the order of the docs' tables.
    pub const ALL: [Nav2Kind; 6] = [
        Nav2Kind::Rate,
        Nav2Kind::Distance,
        Nav2Kind::Speed,
        Nav2Kind::PathExpiring,
        Nav2Kind::PathInvalid,
        Nav2Kind::Consistent,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Nav2Kind::Rate => "nav2-rate",
            Nav2Kind::Distance => "nav2-distance",
            Nav2Kind::Speed => "nav2-speed",
            Nav2Kind::PathExpiring => "nav2-path-expiring",
            Nav2Kind::PathInvalid => "nav2-path-invalid",
            Nav2Kind::Consistent => "nav2-consistent",
        }
    }

    pub fn from_name(name: &str) -> Option<Nav2Kind> {
        Nav2Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The parameters; defaults are the values of Nav2's shipped trees.
    pub fn params(self) -> &'static [Param] {
        match self {
            Nav2Kind::Rate => &RATE,
            Nav2Kind::Distance => &DISTANCE,
            Nav2Kind::Speed => &SPEED,
            Nav2Kind::PathExpiring => &PATH_EXPIRING,
            Nav2Kind::PathInvalid => &PATH_INVALID,
            Nav2Kind::Consistent => &CONSISTENT,
        }
    }

    /// Checks across parameters (values in [`Nav2Kind::params`] order); a message on failure.
    pub fn check(self, v: &[f64]) -> Result<(), String> {
        if self == Nav2Kind::Speed {
            if v[0] > v[1] {
                return Err(format!(
                    "min_rate={} must not exceed max_rate={}",
                    v[0], v[1]
                ));
            }
            if v[2] >= v[3] {
                return Err(format!(
                    "min_speed={} must be below max_speed={}",
                    v[2], v[3]
                ));
            }
        }
        Ok(())
    }

    /// The tree (values in [`Nav2Kind::params`] order, validated).
    pub fn tree(self, v: &[f64]) -> NodeSpec {
        let cptp = || Box::new(NodeSpec::ComputePathToPose);
        // Fallback(ReactiveSequence(conditions...), ComputePathToPose): plan when a condition
        // for keeping the path fails.
        let keep_or_plan = |conditions: Vec<NodeSpec>| {
            NodeSpec::Fallback(vec![
                NodeSpec::ReactiveSequence(conditions),
                NodeSpec::ComputePathToPose,
            ])
        };
        let not = |n: NodeSpec| NodeSpec::Inverter(Box::new(n));
        match self {
            Nav2Kind::Rate => NodeSpec::RateController {
                hz: v[0],
                child: cptp(),
            },
            Nav2Kind::Distance => NodeSpec::DistanceController {
                distance: v[0],
                child: cptp(),
            },
            Nav2Kind::Speed => NodeSpec::SpeedController {
                min_rate: v[0],
                max_rate: v[1],
                min_speed: v[2],
                max_speed: v[3],
                child: cptp(),
            },
            // checked at every decision
            Nav2Kind::PathExpiring => NodeSpec::Fallback(vec![
                not(NodeSpec::PathExpiringTimer { seconds: v[0] }),
                NodeSpec::ComputePathToPose,
            ]),
            // navigate_w_replanning_only_if_path_becomes_invalid.xml
            Nav2Kind::PathInvalid => NodeSpec::RateController {
                hz: v[0],
                child: Box::new(keep_or_plan(vec![
                    not(NodeSpec::GlobalUpdatedGoal),
                    NodeSpec::IsPathValid,
                ])),
            },
            // nav_to_pose_with_consistent_replanning_and_if_path_becomes_invalid.xml
            Nav2Kind::Consistent => NodeSpec::RateController {
                hz: v[0],
                child: Box::new(NodeSpec::RecoveryNode {
                    number_of_retries: 1,
                    children: vec![
                        keep_or_plan(vec![
                            not(NodeSpec::PathExpiringTimer { seconds: v[1] }),
                            not(NodeSpec::GlobalUpdatedGoal),
                            NodeSpec::IsPathValid,
                        ]),
                        NodeSpec::NoOp("ClearEntireCostmap".into()),
                    ],
                }),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav2::test_util::{drive, policy};

    fn defaults(k: Nav2Kind) -> Vec<f64> {
        k.params().iter().map(|p| p.default).collect()
    }

    #[test]
    fn names_round_trip_and_defaults_pass_their_checks() {
        for k in Nav2Kind::ALL {
            assert_eq!(Nav2Kind::from_name(k.name()), Some(k));
            assert!(k.check(&defaults(k)).is_ok());
        }
        assert!(Nav2Kind::Speed.check(&[1.0, 0.5, 0.0, 1.0]).is_err());
        assert!(Nav2Kind::Speed.check(&[0.1, 1.0, 0.5, 0.5]).is_err());
    }

    #[test]
    fn consistent_replans_when_the_path_expires_and_path_invalid_never_on_a_free_map() {
        // On the free test map the path stays valid: the consistent tree replans only when the
        // 10-s timer expires (checked at 2 Hz), the invalid-path tree never.
        let mut p = policy(Nav2Kind::Consistent.tree(&[2.0, 10.0]));
        let at = drive(&mut p, 300, &|_| 1.0, false);
        assert_eq!(at[..2], [100, 215]);
        let mut p = policy(Nav2Kind::PathInvalid.tree(&[1.0]));
        assert!(drive(&mut p, 300, &|_| 1.0, false).is_empty());
    }
}
