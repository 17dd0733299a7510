//! Planner benches on the bare 16-pillar map, (1, 24) -> (24, 1). Each bench asserts its output.

use divan::{Bencher, black_box};
use nav_global::{
    Dijkstra, DijkstraConfig, GlobalPlanner, Prm, PrmConfig, RrtStar, RrtStarConfig,
    smoothed_length,
};
use nav_world::{BlockedGrid, Vec2, inflate_brute, pillar_map};

fn main() {
    divan::main();
}

fn map16() -> BlockedGrid {
    inflate_brute(&pillar_map(16).expect("built-in map"), 120)
}

const START: Vec2 = Vec2::new(1.0, 24.0);
const GOAL: Vec2 = Vec2::new(24.0, 1.0);

#[divan::bench(args = [true, false])]
fn dijkstra_16_pillar(b: Bencher<'_, '_>, sticky_flags: bool) {
    // A fresh planner per plan: the full search (a replan to the same goal repairs instead).
    let map = map16();
    b.with_inputs(|| Dijkstra::new(DijkstraConfig { sticky_flags }, 1))
        .bench_local_refs(|p| {
            let plan = p.plan(black_box(&map), START, GOAL);
            assert!(plan.success());
            assert!((smoothed_length(&plan.path) - 35.73).abs() < 0.5);
            plan
        });
}

#[divan::bench(sample_count = 20)]
fn dijkstra_16_pillar_near_goal(b: Bencher<'_, '_>) {
    // Early termination: a start 5 m from the goal settles a fraction of the grid.
    let map = map16();
    b.with_inputs(|| Dijkstra::new(DijkstraConfig::default(), 1))
        .bench_local_refs(|p| {
            let plan = p.plan(black_box(&map), Vec2::new(19.0, 1.0), GOAL);
            assert!(plan.success());
            plan
        });
}

#[divan::bench(sample_count = 200)]
fn dijkstra_16_pillar_replan_after_scan_change(b: Bencher<'_, '_>) {
    // Replans to the same goal on maps that differ by an inflated 0.4 m obstacle near the path
    // (as new scan hits do): alternately with and without it, so every plan sees a change.
    let bare = map16();
    let mut with_hit = bare.clone();
    let g = with_hit.geom;
    for j in 115..140 {
        for i in 110..135 {
            with_hit.cells[g.idx(nav_world::Cell::new(i, j))] = nav_world::blocked::BAND;
        }
    }
    let mut p = Dijkstra::new(DijkstraConfig::default(), 1);
    let mut flip = false;
    b.bench_local(|| {
        flip = !flip;
        let map = if flip { &with_hit } else { &bare };
        let plan = p.plan(black_box(map), START, GOAL);
        assert!(plan.success());
        plan
    });
}

#[divan::bench(sample_count = 20)]
fn prm_16_pillar(b: Bencher<'_, '_>) {
    let map = map16();
    let mut p = Prm::new(PrmConfig::default(), 1);
    b.bench_local(|| {
        let plan = p.plan(black_box(&map), START, GOAL);
        assert!(plan.success());
        assert_eq!(plan.path[0], START);
        assert!(plan.path.last().unwrap().distance(GOAL) <= 0.1);
        assert!(p.last_waypoints().iter().all(|q| !map.is_blocked_world(*q)));
        plan
    });
}

#[divan::bench(sample_count = 20, args = [false, true])]
fn rrt_star_16_pillar(b: Bencher<'_, '_>, real_rewire: bool) {
    let map = map16();
    let mut p = RrtStar::new(
        RrtStarConfig {
            real_rewire,
            ..RrtStarConfig::default()
        },
        1,
    );
    b.bench_local(|| {
        let plan = p.plan(black_box(&map), START, GOAL);
        assert!(plan.success());
        assert!(p.last_reached_goal());
        plan
    });
}
