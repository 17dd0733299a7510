use nav_world::math::norm;

use super::{BtNode, Status, Tick};

/// Nav2's IsGoalNearby: SUCCESS when the path length from the pose nearest the robot to the
/// path's end is below `proximity_threshold`. A positive `max_robot_pose_search_dist` limits
/// the nearest-pose search to that path length from the path's start (-1: the whole path).
#[derive(Debug)]
pub(crate) struct IsGoalNearby {
    proximity: f64,
    max_search: f64,
}

impl IsGoalNearby {
    pub(crate) fn new(proximity: f64, max_search: f64) -> Self {
        Self {
            proximity,
            max_search,
        }
    }
}

/// Remaining path length from the pose nearest `robot`.
pub(crate) fn remaining_length(
    path: &[nav_world::Vec2],
    robot: nav_world::Vec2,
    max_search: f64,
) -> f64 {
    let mut nearest = 0;
    let mut best = f64::INFINITY;
    let mut along = 0.0;
    for (k, p) in path.iter().enumerate() {
        if k > 0 {
            along += norm(*p - path[k - 1]);
        }
        if max_search > 0.0 && along > max_search {
            break;
        }
        let d = norm(*p - robot);
        if d < best {
            best = d;
            nearest = k;
        }
    }
    path.windows(2)
        .skip(nearest)
        .map(|w| norm(w[1] - w[0]))
        .sum()
}

impl BtNode for IsGoalNearby {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        if t.ctx.path.is_empty() {
            return Status::Failure;
        }
        if remaining_length(t.ctx.path, t.ctx.pose.pos(), self.max_search) < self.proximity {
            Status::Success
        } else {
            Status::Failure
        }
    }
    fn halt(&mut self) {}
    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::Vec2;

    #[test]
    fn remaining_length_from_the_nearest_pose() {
        let path: Vec<Vec2> = (0..=10).map(|k| Vec2::new(k as f64, 0.0)).collect();
        assert_eq!(remaining_length(&path, Vec2::new(0.1, 0.5), -1.0), 10.0);
        assert_eq!(remaining_length(&path, Vec2::new(7.2, 0.5), -1.0), 3.0);
        // the search stops 2 m along the path
        assert_eq!(remaining_length(&path, Vec2::new(7.2, 0.5), 2.0), 8.0);
    }
}
