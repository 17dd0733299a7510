//! Toy worlds shared by the counterfactual and lookahead tests.

use nav_agents::{MapRef, MotionModel, ObstacleSpec, Scenario};

/// The 4-pillar floor's middle corridor (y = 12.45 m) from x = 1 to x = 24, blocked at x = 13
/// by a static obstacle 12 m away: out of the 10 m lidar range at reset, so the reset path runs
/// straight through it.
pub fn blocked_corridor() -> Scenario {
    Scenario {
        name: "blocked_corridor".into(),
        map: MapRef::Pillars(4),
        start_candidates: vec![[1.0, 12.45, 0.0]],
        goal_candidates: vec![[24.0, 12.45]],
        min_path_length_ratio: 0.5,
        obstacles: ObstacleSpec {
            count: 1,
            radius_m: 1.5,
            x: [13.0, 13.0],
            y: [12.45, 12.45],
            yaw: [0.0, 0.0],
            vx: [0.0, 0.0],
            vy: [0.0, 0.0],
            omega: [0.0, 0.0],
            models: vec![MotionModel::PointMass],
        },
    }
}
