use nav_world::{NO_SOURCE, inflation_max_d2};

use super::{BtNode, Status, Tick};
use replan_pomdp::CostmapView;

/// Nav2's IsPathValid with the planner server's check (Jazzy): from the path pose nearest the
/// robot onward, a pose is invalid when it lies off the map or on a lethal or inscribed cell of
/// the current costmap. With a circular footprint ("use radius"), a cell is inscribed when an
/// obstacle cell (static, or a current scan hit) is within the robot radius of it, cell centre
/// to cell centre. An empty path is invalid.
pub fn path_is_valid(
    path: &[nav_world::Vec2],
    robot: nav_world::Vec2,
    costmap: &CostmapView<'_>,
) -> bool {
    if path.is_empty() {
        return false;
    }
    let mut nearest = 0;
    let mut best = f64::INFINITY;
    for (k, p) in path.iter().enumerate() {
        let d = (*p - robot).length_squared();
        if d < best {
            best = d;
            nearest = k;
        }
    }
    let layer = costmap.layer;
    let g = layer.grid.geom;
    let max_d2 = inflation_max_d2(g.resolution, costmap.robot_radius_m);
    path[nearest..].iter().all(|&p| {
        let Some(c) = g.world_to_cell_checked(p) else {
            return false;
        };
        let d2 = layer.dist.d2[g.idx(c)];
        if d2 != NO_SOURCE && u64::from(d2) <= max_d2 {
            return false;
        }
        !costmap.hits.iter().any(|h| {
            let (di, dj) = (h.i as i64 - c.i as i64, h.j as i64 - c.j as i64);
            ((di * di + dj * dj) as u64) <= max_d2
        })
    })
}

/// The condition node: SUCCESS while the current path is valid.
#[derive(Debug)]
pub(crate) struct IsPathValid;

impl BtNode for IsPathValid {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        if path_is_valid(t.ctx.path, t.ctx.pose.pos(), &t.ctx.costmap) {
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
    use nav_world::{Cell, GridGeometry, OccupancyGrid, StaticLayer, Vec2, occ};

    /// 5 m x 5 m, 0.1 m cells, one static obstacle cell at (40, 10) (x = 4.05, y = 1.05).
    fn layer() -> StaticLayer {
        let mut g = OccupancyGrid::new_free(GridGeometry {
            width: 50,
            height: 50,
            resolution: 0.1,
            origin: Vec2::ZERO,
        });
        g.set(Cell::new(40, 10), occ::OCCUPIED);
        StaticLayer::new(g)
    }

    fn line(y: f64, x0: f64, x1: f64) -> Vec<Vec2> {
        (0..=((x1 - x0) / 0.1).round() as usize)
            .map(|k| Vec2::new(x0 + 0.1 * k as f64 + 0.05, y))
            .collect()
    }

    #[test]
    fn static_obstacles_and_scan_hits_within_the_robot_radius_invalidate() {
        let l = layer();
        let view = |hits: &'static [Cell]| CostmapView {
            layer: &l,
            hits,
            robot_radius_m: 1.0,
        };
        // y = 3.05 passes 2 m from the pillar cell: valid
        let far = line(3.05, 0.0, 4.8);
        assert!(path_is_valid(&far, Vec2::new(0.1, 3.0), &view(&[])));
        // y = 2.05 passes exactly 1.0 m (10 cells) from it: inscribed, invalid
        let edge = line(2.05, 0.0, 4.8);
        assert!(!path_is_valid(&edge, Vec2::new(0.1, 2.0), &view(&[])));
        // y = 2.15: 11 cells, valid
        let past = line(2.15, 0.0, 4.8);
        assert!(path_is_valid(&past, Vec2::new(0.1, 2.1), &view(&[])));
        // a scan hit 0.5 m below the far path invalidates it
        static HIT: [Cell; 1] = [Cell::new(20, 25)];
        assert!(!path_is_valid(&far, Vec2::new(0.1, 3.0), &view(&HIT)));
    }

    #[test]
    fn only_the_part_from_the_nearest_pose_on_counts() {
        let l = layer();
        static HIT: [Cell; 1] = [Cell::new(5, 25)]; // x = 0.55, near the start of the path
        let v = CostmapView {
            layer: &l,
            hits: &HIT,
            robot_radius_m: 1.0,
        };
        let far = line(3.05, 0.0, 4.8);
        assert!(!path_is_valid(&far, Vec2::new(0.1, 3.0), &v));
        // the robot has passed it: the part behind is ignored
        assert!(path_is_valid(&far, Vec2::new(2.5, 3.0), &v));
        // empty paths and poses off the map are invalid
        assert!(!path_is_valid(&[], Vec2::new(2.5, 3.0), &v));
        let off = vec![Vec2::new(2.5, 3.05), Vec2::new(6.0, 3.05)];
        assert!(!path_is_valid(
            &off,
            Vec2::new(2.5, 3.0),
            &CostmapView { hits: &[], ..v }
        ));
    }
}
