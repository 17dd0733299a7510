//! The paper's scenarios, built in (docs/original-behaviour.md §2.1), and their documented
//! variants.
//!
//! The three main ones are also committed as `experiments/scenarios/*.toml`; a test keeps the
//! files and this code equal.

use crate::map_ref::MapRef;
use crate::obstacle::MotionModel;
use crate::scenario::{ObstacleSpec, Scenario};

/// Every name [`Scenario::builtin`] knows (the pillar-count aliases "9", "16", "25" aside).
pub const BUILTIN_SCENARIOS: [&str; 12] = [
    "nine_pillar",
    "sixteen_pillar",
    "twenty_five_pillar",
    "nine_pillar_static",
    "sixteen_pillar_static",
    "twenty_five_pillar_static",
    "nine_pillar_dynamic",
    "sixteen_pillar_dynamic",
    "twenty_five_pillar_dynamic",
    "sixteen_pillar_obs0",
    "sixteen_pillar_obs5",
    "sixteen_pillar_obs15",
];

/// The three corners shared by every goal list; the fourth goal differs per map.
const GOALS_123: [[f64; 2]; 3] = [[1.0, 1.0], [1.0, 24.0], [24.0, 1.0]];

fn paper(name: &str, pillars: u32, fourth_goal: [f64; 2]) -> Scenario {
    let mut goals = GOALS_123.to_vec();
    goals.push(fourth_goal);
    Scenario {
        name: name.to_owned(),
        map: MapRef::Pillars(pillars),
        start_candidates: vec![
            [1.0, 1.0, -0.75],
            [1.0, 24.0, -0.75],
            [24.0, 1.0, 2.25],
            [24.0, 24.0, 2.25],
        ],
        goal_candidates: goals,
        min_path_length_ratio: 1.0,
        obstacles: ObstacleSpec::paper(),
    }
}

impl Scenario {
    /// A built-in scenario by name: `nine_pillar`, `sixteen_pillar`, `twenty_five_pillar` (the
    /// paper's `random.yaml` files; also `9`, `16`, `25`), their `_static` (point-mass only) and
    /// `_dynamic` (no point-mass) variants, and `sixteen_pillar_obs{0,5,15}` (obstacle count).
    /// `None` for an unknown name.
    pub fn builtin(name: &str) -> Option<Scenario> {
        if let Ok(n) = name.parse::<u32>() {
            return Self::builtin_for_pillars(n);
        }
        let (base, variant) = match name.split_once("_pillar") {
            Some((b, rest)) => (
                format!("{b}_pillar"),
                rest.strip_prefix('_').unwrap_or(rest),
            ),
            None => return None,
        };
        let pillars = match base.as_str() {
            "nine_pillar" => 9,
            "sixteen_pillar" => 16,
            "twenty_five_pillar" => 25,
            _ => return None,
        };
        let mut s = Self::builtin_for_pillars(pillars)?;
        match variant {
            "" => {}
            "static" => s.obstacles.models = vec![MotionModel::PointMass],
            "dynamic" => {
                s.obstacles.models = vec![MotionModel::SocialForce, MotionModel::ReactiveStop]
            }
            "obs0" | "obs5" | "obs15" if pillars == 16 => {
                s.obstacles.count = variant[3..].parse().ok()?;
            }
            _ => return None,
        }
        s.name = name.to_owned();
        Some(s)
    }

    /// The paper's scenario on the `n`-pillar floor: 9, 16 or 25 (`None` otherwise). The 4th
    /// goal is (24, 24) on nine pillars and (21, 21) on sixteen and twenty-five (on sixteen it
    /// lies inside a pillar and is always rejected, docs/original-behaviour.md §2.3).
    pub fn builtin_for_pillars(n: u32) -> Option<Scenario> {
        matches!(n, 9 | 16 | 25).then(|| Scenario::paper_or_sixteen(n))
    }

    /// The paper's scenario on the `n`-pillar floor, or its 16-pillar scenario for a floor the
    /// paper has none for (the map is left as the paper's; callers set it).
    pub fn paper_or_sixteen(n: u32) -> Scenario {
        match n {
            9 => paper("nine_pillar", 9, [24.0, 24.0]),
            25 => paper("twenty_five_pillar", 25, [21.0, 21.0]),
            _ => paper("sixteen_pillar", 16, [21.0, 21.0]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_resolves_validates_and_keeps_its_name() {
        for name in BUILTIN_SCENARIOS {
            let s = Scenario::builtin(name).unwrap_or_else(|| panic!("{name}"));
            s.validate().unwrap();
            assert_eq!(s.name, name);
        }
        for bad in [
            "",
            "four_pillar",
            "nine_pillar_obs5",
            "sixteen_pillar_x",
            "4",
            "32",
            "sixteen",
        ] {
            assert!(Scenario::builtin(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn aliases_and_variants_carry_the_spec_values() {
        assert_eq!(Scenario::builtin("16"), Scenario::builtin("sixteen_pillar"));
        assert_eq!(
            Scenario::builtin("nine_pillar").unwrap().goal_candidates[3],
            [24.0, 24.0]
        );
        assert_eq!(
            Scenario::builtin("25").unwrap().goal_candidates[3],
            [21.0, 21.0]
        );
        assert_eq!(Scenario::builtin("25").unwrap().map, MapRef::Pillars(25));
        let st = Scenario::builtin("sixteen_pillar_static").unwrap();
        assert_eq!(st.obstacles.models, vec![MotionModel::PointMass]);
        let dy = Scenario::builtin("nine_pillar_dynamic").unwrap();
        assert!(!dy.obstacles.models.contains(&MotionModel::PointMass));
        assert_eq!(
            Scenario::builtin("sixteen_pillar_obs15")
                .unwrap()
                .obstacles
                .count,
            15
        );
        assert_eq!(
            Scenario::builtin("sixteen_pillar_obs0")
                .unwrap()
                .obstacles
                .count,
            0
        );
    }
}
