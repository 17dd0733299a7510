//! Properties of every planner and option on random small maps.

use nav_global::{GlobalConfig, GlobalPlanner, GlobalPlannerKind, Plan, build_global};
use nav_world::{
    BlockedGrid, Cell, GridGeometry, OccupancyGrid, Vec2, blocked, inflate_brute, occ,
};
use proptest::prelude::*;

/// An 8 m x 8 m floor with random rectangles, inflated by 0.3 m (d^2 <= 9 cells).
fn build_map(rects: &[(usize, usize, usize, usize)]) -> BlockedGrid {
    let g = GridGeometry {
        width: 80,
        height: 80,
        resolution: 0.1,
        origin: Vec2::ZERO,
    };
    let mut m = OccupancyGrid::new_free(g);
    for &(i0, j0, w, h) in rects {
        for i in i0..(i0 + w).min(80) {
            for j in j0..(j0 + h).min(80) {
                m.set(Cell::new(i, j), occ::OCCUPIED);
            }
        }
    }
    inflate_brute(&m, 9)
}

fn occupied(map: &BlockedGrid, p: Vec2) -> bool {
    map.cells[map.geom.idx(map.geom.world_to_cell(p))] == blocked::OCCUPIED
}

fn planners(opts: &GlobalConfig, seed: u64) -> Vec<(GlobalPlannerKind, Box<dyn GlobalPlanner>)> {
    GlobalPlannerKind::ALL
        .iter()
        .map(|&k| (k, build_global(k, opts, seed)))
        .collect()
}

fn check(
    kind: GlobalPlannerKind,
    map: &BlockedGrid,
    s: Vec2,
    t: Vec2,
    plan: &Plan,
) -> Result<(), TestCaseError> {
    if !plan.success() {
        return Ok(());
    }
    let g = map.geom;
    let (first, last) = (plan.path[0], *plan.path.last().unwrap());
    match kind {
        GlobalPlannerKind::Dijkstra => {
            prop_assert_eq!(first, g.cell_center(g.world_to_cell(s)));
            prop_assert_eq!(last, g.cell_center(g.world_to_cell(t)));
        }
        GlobalPlannerKind::Prm => {
            prop_assert_eq!(first, s);
            // Down-sampling drops the goal when the last roadmap node is within 0.1 m of it.
            prop_assert!(
                last == t || last.distance(t) <= 0.1,
                "{:?} vs {:?}",
                last,
                t
            );
        }
        GlobalPlannerKind::RrtStar => {
            // The moving average [i-5, i+5) moves both ends by up to ~0.25 m along the path.
            prop_assert!(first.distance(s) < 0.5, "{:?} vs {:?}", first, s);
            prop_assert!(last.distance(t) < 0.5, "{:?} vs {:?}", last, t);
        }
    }
    for &p in &plan.path {
        prop_assert!(!occupied(map, p), "{:?} on an occupied cell", p);
    }
    Ok(())
}

fn rects() -> impl Strategy<Value = Vec<(usize, usize, usize, usize)>> {
    prop::collection::vec((0usize..80, 0usize..80, 1usize..20, 1usize..20), 0..5)
}

fn point() -> impl Strategy<Value = Vec2> {
    (0.0f64..8.0, 0.0f64..8.0).prop_map(|(x, y)| Vec2::new(x, y))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 6,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed),
        ..ProptestConfig::default()
    })]

    #[test]
    fn paths_start_end_and_avoid_obstacles(rects in rects(), s in point(), t in point(), seed in 0u64..1000, fixed in any::<bool>()) {
        let map = build_map(&rects);
        let opts = if fixed { GlobalConfig::fixed() } else { GlobalConfig::original() };
        for (kind, mut p) in planners(&opts, seed) {
            let plan = p.plan(&map, s, t);
            if kind == GlobalPlannerKind::RrtStar && !opts.rrt_fix_reconstruction {
                // QUIRK: original mode returns a path even when the goal was never reached,
                // ending with an unchecked jump to the vertex nearest the goal, which may cross
                // obstacles. Check only the occupied-cell property, and only when the goal was
                // reached (that path still skips the last vertex: its last segment is unchecked).
                let mut r = nav_global::RrtStar::new(nav_global::RrtStarConfig::default(), seed);
                let again = r.plan(&map, s, t);
                prop_assert_eq!(&again, &plan);
                if r.last_reached_goal() {
                    for &q in &plan.path {
                        prop_assert!(!occupied(&map, q));
                    }
                }
                continue;
            }
            check(kind, &map, s, t, &plan)?;
        }
    }

    #[test]
    fn vertices_avoid_the_band_unless_the_start_is_in_it(rects in rects(), s in point(), t in point(), seed in 0u64..1000, fixed in any::<bool>()) {
        let map = build_map(&rects);
        prop_assume!(!map.is_blocked_world(s) && !map.is_blocked_world(t));
        let opts = if fixed { GlobalConfig::fixed() } else { GlobalConfig::original() };
        let g = map.geom;
        // Dijkstra: every visited cell.
        let mut d = nav_global::Dijkstra::new(nav_global::DijkstraConfig { sticky_flags: opts.sticky_flags }, seed);
        d.plan(&map, s, t);
        for &c in d.last_cells() {
            prop_assert!(!map.is_blocked(c), "{:?}", c);
        }
        // PRM: the roadmap nodes of the path.
        let mut p = nav_global::Prm::new(nav_global::PrmConfig { keep_roadmap: opts.prm_keep_roadmap, ..Default::default() }, seed);
        p.plan(&map, s, t);
        for &q in p.last_waypoints() {
            prop_assert!(!map.is_blocked_world(q), "{:?}", q);
        }
        // RRT*: the tree vertices of the path (the interpolated points between them are only
        // checked at 10 points per edge, and in original mode the last segment not at all).
        let mut r = nav_global::RrtStar::new(nav_global::RrtStarConfig {
            real_rewire: opts.rrt_real_rewire,
            fix_reconstruction: opts.rrt_fix_reconstruction,
            ..Default::default()
        }, seed);
        r.plan(&map, s, t);
        for &q in r.last_waypoints() {
            prop_assert!(!map.is_blocked_world(q), "{:?}", q);
        }
        let _ = g;
    }

    #[test]
    fn same_seed_same_path(rects in rects(), s in point(), t in point(), seed in 0u64..1000, fixed in any::<bool>()) {
        let map = build_map(&rects);
        let opts = if fixed { GlobalConfig::fixed() } else { GlobalConfig::original() };
        let a: Vec<Plan> = planners(&opts, seed).into_iter().map(|(_, mut p)| p.plan(&map, s, t)).collect();
        let b: Vec<Plan> = planners(&opts, seed).into_iter().map(|(_, mut p)| p.plan(&map, s, t)).collect();
        prop_assert_eq!(a, b);
        // reseed restores the stream.
        for (_, mut p) in planners(&opts, seed) {
            let x = p.plan(&map, s, t);
            p.reseed(seed);
            prop_assert_eq!(p.plan(&map, s, t), x);
        }
    }
}
