//! The per-step world work on the 16-pillar map with 10 obstacles at seeded positions: one lidar
//! scan, one costmap update after the obstacles move a step, one `set_obstacles`.
//! Budget (docs/design.md §5): lidar + costmap update <= 30 us on one core. Outputs are asserted.

use std::sync::Arc;

use nav_world::rng::{rng_from_u64, uniform};
use nav_world::{Cell, Costmap, Lidar, MergedMap, StaticLayer, Vec2, pillar_map};

fn main() {
    divan::main();
}

struct Scene {
    layer: Arc<StaticLayer>,
    lidar: Lidar,
    robot: Vec2,
    /// Obstacle centres before and after one step (up to 0.1 m each, like 1 m/s at 0.1 s).
    before: Vec<Vec2>,
    after: Vec<Vec2>,
}

fn scene() -> Scene {
    let layer = Arc::new(StaticLayer::new(pillar_map(16).unwrap()));
    let mut r = rng_from_u64(2024);
    let before: Vec<Vec2> = (0..10)
        .map(|_| Vec2::new(uniform(&mut r, 1.0, 24.0), uniform(&mut r, 1.0, 24.0)))
        .collect();
    let after = before
        .iter()
        .map(|p| *p + Vec2::new(uniform(&mut r, -0.1, 0.1), uniform(&mut r, -0.1, 0.1)))
        .collect();
    Scene {
        layer,
        lidar: Lidar::default(),
        robot: Vec2::new(12.4, 6.2),
        before,
        after,
    }
}

fn hits_for(s: &Scene, centres: &[Vec2]) -> Vec<Cell> {
    let mut m = MergedMap::new(s.layer.clone());
    m.set_obstacles(centres);
    let mut hits = Vec::new();
    s.lidar.scan(&m, s.robot, &mut hits);
    let mut plain = Vec::new();
    s.lidar.scan_plain(&m, s.robot, &mut plain);
    assert_eq!(hits, plain);
    hits
}

#[divan::bench]
fn lidar_scan(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let mut m = MergedMap::new(s.layer.clone());
    m.set_obstacles(&s.before);
    let expect = hits_for(&s, &s.before);
    let mut hits = Vec::with_capacity(256);
    b.bench_local(|| {
        s.lidar.scan(divan::black_box(&m), s.robot, &mut hits);
        hits.len()
    });
    assert_eq!(hits, expect);
}

#[divan::bench]
fn lidar_scan_plain(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let mut m = MergedMap::new(s.layer.clone());
    m.set_obstacles(&s.before);
    let mut hits = Vec::with_capacity(256);
    b.bench_local(|| {
        s.lidar.scan_plain(divan::black_box(&m), s.robot, &mut hits);
        hits.len()
    });
    assert_eq!(hits, hits_for(&s, &s.before));
}

#[divan::bench]
fn costmap_update_one_step(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let (ha, hb) = (hits_for(&s, &s.before), hits_for(&s, &s.after));
    let mut cm = Costmap::new(s.layer.clone());
    cm.update(&ha);
    let mut flip = false;
    // Each call applies one step of obstacle motion (before -> after or back).
    b.bench_local(|| {
        flip = !flip;
        cm.update(divan::black_box(if flip { &hb } else { &ha }));
    });
    let last = if flip { &hb } else { &ha };
    assert_eq!(cm.grid(), &Costmap::rebuild_from_scratch(&s.layer, last));
}

#[divan::bench]
fn lidar_then_costmap_update(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let mut ma = MergedMap::new(s.layer.clone());
    ma.set_obstacles(&s.before);
    let mut mb = MergedMap::new(s.layer.clone());
    mb.set_obstacles(&s.after);
    let mut cm = Costmap::new(s.layer.clone());
    let mut hits = Vec::with_capacity(256);
    s.lidar.scan(&ma, s.robot, &mut hits);
    cm.update(&hits);
    let mut flip = false;
    b.bench_local(|| {
        flip = !flip;
        s.lidar
            .scan(if flip { &mb } else { &ma }, s.robot, &mut hits);
        cm.update(&hits);
    });
    assert_eq!(cm.grid(), &Costmap::rebuild_from_scratch(&s.layer, &hits));
}

#[divan::bench]
fn merged_set_obstacles(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let mut m = MergedMap::new(s.layer.clone());
    m.set_obstacles(&s.before);
    let mut flip = false;
    b.bench_local(|| {
        flip = !flip;
        m.set_obstacles(divan::black_box(if flip { &s.after } else { &s.before }));
    });
    let mut fresh = MergedMap::new(s.layer.clone());
    fresh.set_obstacles(if flip { &s.after } else { &s.before });
    assert_eq!(m.cells(), fresh.cells());
}

#[divan::bench]
fn collision_check(b: divan::Bencher<'_, '_>) {
    let s = scene();
    let mut m = MergedMap::new(s.layer.clone());
    m.set_obstacles(&s.before);
    b.bench_local(|| m.collision(divan::black_box(s.robot), 1.0));
}
