//! RRT* as the original runs it (docs/original-behaviour.md §6.3): uniform samples without goal
//! bias, a fixed 0.5 m
//! steer, best-parent choice over the near set, a rewire step that never fires (QUIRK), the
//! original's path reconstruction (QUIRK), 0.1 m interpolation and moving-average smoothing.

use nav_world::rng::{self, SimRng, stream};
use nav_world::{BlockedGrid, Vec2};
use serde::{Deserialize, Serialize};

use crate::buckets::PointIndex;
use crate::planner::{GlobalPlanner, Plan};
use crate::resample::resample;
use crate::segment::segment_free;
use crate::smoothing::{seg_len, smooth};

/// Bucket side of the vertex index, metres (the steer length).
const BUCKET_M: f64 = 0.5;
/// The near-set radius is `NEAR_GAMMA * sqrt(ln n / n)` metres, n = vertex count.
pub const NEAR_GAMMA: f64 = 5.0;
const NONE: usize = usize::MAX;

/// Options of [`RrtStar`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RrtStarConfig {
    /// Sampling iterations per plan. Default 10 000 (the original).
    pub iterations: usize,
    /// Steer length and goal-connection distance, metres. Default 0.5 (the original).
    pub step: f64,
    /// Textbook RRT*: the parent choice starts from the nearest vertex (whose edge is known to
    /// be valid) and near vertices are rewired through the new vertex when that is cheaper,
    /// with the subtree costs updated. Default `false`: the original's **QUIRK**, where the
    /// rewire test also requires the new vertex not to coincide with a tree vertex, which the
    /// just-added vertex always does, so no rewire ever happens (best-parent RRT), and where
    /// a new vertex whose near set has no valid edge takes the first near vertex as parent
    /// with infinite cost.
    pub real_rewire: bool,
    /// Reconstruct the path as goal <- last vertex <- ancestors <- start, and fail when the
    /// goal was never connected. Default `false`: the original's **QUIRK**, which starts from
    /// the goal, skips the last vertex (its parent is connected to the goal by an unchecked
    /// segment of up to 1 m), lists the start twice, and when the goal was never reached
    /// replaces it with the vertex nearest to the goal (so a failed search may return a path).
    pub fix_reconstruction: bool,
}

impl Default for RrtStarConfig {
    fn default() -> Self {
        Self {
            iterations: 10_000,
            step: 0.5,
            real_rewire: false,
            fix_reconstruction: false,
        }
    }
}

/// The tree of one plan.
struct Tree {
    parent: Vec<usize>,
    cost: Vec<f64>,
    children: Vec<Vec<u32>>,
}

/// The original's RRT* planner (docs/original-behaviour.md §6.3).
#[derive(Clone)]
pub struct RrtStar {
    opts: RrtStarConfig,
    rng: SimRng,
    index: Option<PointIndex>,
    near: Vec<usize>,
    waypoints: Vec<Vec2>,
    last_vertices: usize,
    last_reached: bool,
}

impl RrtStar {
    /// A planner whose sampling stream is `(seed, stream::RRT_STAR)`.
    pub fn new(opts: RrtStarConfig, seed: u64) -> Self {
        Self {
            opts,
            rng: rng::stream_rng(seed, stream::RRT_STAR),
            index: None,
            near: Vec::new(),
            waypoints: Vec::new(),
            last_vertices: 0,
            last_reached: false,
        }
    }

    pub fn options(&self) -> &RrtStarConfig {
        &self.opts
    }

    /// The reconstructed vertex chain of the last plan (start ... goal), before
    /// interpolation and smoothing.
    pub fn last_waypoints(&self) -> &[Vec2] {
        &self.waypoints
    }

    /// Tree size of the last plan.
    pub fn last_vertex_count(&self) -> usize {
        self.last_vertices
    }

    /// Whether the last plan connected the goal.
    pub fn last_reached_goal(&self) -> bool {
        self.last_reached
    }

    fn reparent(
        &self,
        tree: &mut Tree,
        pts: &PointIndex,
        v: usize,
        new_parent: usize,
        new_cost: f64,
    ) {
        let old = tree.parent[v];
        if old != NONE {
            let ch = &mut tree.children[old];
            if let Some(pos) = ch.iter().position(|&c| c as usize == v) {
                ch.swap_remove(pos);
            }
        }
        tree.parent[v] = new_parent;
        tree.children[new_parent].push(v as u32);
        tree.cost[v] = new_cost;
        // Costs below v follow their parents.
        let mut stack = vec![v];
        while let Some(u) = stack.pop() {
            for ci in 0..tree.children[u].len() {
                let c = tree.children[u][ci] as usize;
                tree.cost[c] = tree.cost[u] + seg_len(pts.point(u), pts.point(c));
                stack.push(c);
            }
        }
    }
}

impl GlobalPlanner for RrtStar {
    fn plan(&mut self, map: &BlockedGrid, start: Vec2, goal: Vec2) -> Plan {
        let g = map.geom;
        let (origin, ext) = (g.origin, g.extent_m());
        let mut pts = match self.index.take() {
            Some(mut ix) if ix.fits(origin, ext, BUCKET_M) => {
                ix.clear();
                ix
            }
            _ => PointIndex::new(origin, ext, BUCKET_M),
        };
        let mut near = std::mem::take(&mut self.near);
        let step = self.opts.step;
        let mut tree = Tree {
            parent: vec![NONE],
            cost: vec![0.0],
            children: vec![Vec::new()],
        };
        pts.insert(start);
        let mut last = 0usize;
        let mut reached = false;
        for _ in 0..self.opts.iterations {
            let x = origin.x + rng::uniform(&mut self.rng, 0.0, ext.x);
            let y = origin.y + rng::uniform(&mut self.rng, 0.0, ext.y);
            let sample = Vec2::new(x, y);
            let nearest = pts.nearest(sample).expect("the tree holds the start");
            let pn = pts.point(nearest);
            let d = seg_len(pn, sample);
            if d == 0.0 {
                continue; // no direction to steer in
            }
            let new = pn + (sample - pn) / d * step;
            if !segment_free(map, pn, new) || pts.contains_exact(new) {
                continue;
            }
            let n = pts.len() as f64;
            let radius = NEAR_GAMMA * libm::sqrt(libm::log(n) / n);
            pts.within(new, radius, &mut near);
            if near.is_empty() {
                near.push(nearest);
            }
            let (mut best, mut best_cost) = if self.opts.real_rewire {
                (nearest, tree.cost[nearest] + seg_len(pn, new))
            } else {
                (near[0], f64::INFINITY)
            };
            for &c in &near {
                let pc = pts.point(c);
                if c == best && self.opts.real_rewire {
                    continue;
                }
                if segment_free(map, pc, new) {
                    let cc = tree.cost[c] + seg_len(pc, new);
                    if cc < best_cost {
                        best = c;
                        best_cost = cc;
                    }
                }
            }
            let k = pts.insert(new);
            tree.parent.push(best);
            tree.cost.push(best_cost);
            tree.children.push(Vec::new());
            tree.children[best].push(k as u32);
            last = k;
            // QUIRK: the original's rewire also requires `new` not to be a tree vertex, which it
            // now is, so only the real rewire does anything.
            if self.opts.real_rewire {
                for &v in &near {
                    if v == best {
                        continue;
                    }
                    let pv = pts.point(v);
                    let c_new = tree.cost[k] + seg_len(new, pv);
                    if c_new < tree.cost[v] && segment_free(map, new, pv) {
                        self.reparent(&mut tree, &pts, v, k, c_new);
                    }
                }
            }
            if seg_len(goal, new) <= step && segment_free(map, new, goal) {
                reached = true;
                break;
            }
        }
        self.last_vertices = pts.len();
        self.last_reached = reached;
        self.waypoints.clear();
        let plan = if self.opts.fix_reconstruction {
            if reached {
                let mut v = last;
                self.waypoints.push(goal);
                while v != NONE {
                    self.waypoints.push(pts.point(v));
                    v = tree.parent[v];
                }
                self.waypoints.reverse();
                Plan {
                    path: smooth(&resample(&self.waypoints)),
                }
            } else {
                Plan::default()
            }
        } else {
            // QUIRK: goal (or the vertex nearest to it), then the parent of the last vertex and
            // its ancestors, then the start again.
            let target = if reached {
                goal
            } else {
                pts.point(pts.nearest(goal).expect("the tree holds the start"))
            };
            self.waypoints.push(target);
            let mut v = tree.parent[last];
            while v != NONE {
                self.waypoints.push(pts.point(v));
                v = tree.parent[v];
            }
            self.waypoints.push(start);
            self.waypoints.reverse();
            let path = smooth(&resample(&self.waypoints));
            // One point (a start in the band: no vertex was ever added) is a failure as is.
            Plan { path }
        };
        self.index = Some(pts);
        self.near = near;
        plan
    }

    fn reseed(&mut self, seed: u64) {
        self.rng = rng::stream_rng(seed, stream::RRT_STAR);
    }

    fn name(&self) -> &'static str {
        "rrt-star"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::buckets::dist2;
    use crate::smoothing::path_length;
    use nav_world::{Cell, GridGeometry, OccupancyGrid, inflate_brute, occ, pillar_map};

    /// A 10 m floor with one 2 m square pillar in the middle, inflated by 0.3 m.
    fn small_map() -> BlockedGrid {
        let g = GridGeometry {
            width: 100,
            height: 100,
            resolution: 0.1,
            origin: Vec2::ZERO,
        };
        let mut m = OccupancyGrid::new_free(g);
        for i in 40..60 {
            for j in 40..60 {
                m.set(Cell::new(i, j), occ::OCCUPIED);
            }
        }
        inflate_brute(&m, 9)
    }

    /// Best-parent RRT written plainly (brute-force nearest and near set, no rewire): the
    /// original's RRT* with its no-op rewire. Returns the waypoints of the quirky reconstruction.
    fn reference_best_parent_rrt(
        map: &BlockedGrid,
        start: Vec2,
        goal: Vec2,
        iters: usize,
        seed: u64,
    ) -> Vec<Vec2> {
        let mut rng = rng::stream_rng(seed, stream::RRT_STAR);
        let ext = map.geom.extent_m();
        let (mut pts, mut parent, mut cost) = (vec![start], vec![NONE], vec![0.0f64]);
        let nearest_of = |pts: &[Vec2], q: Vec2| {
            (0..pts.len())
                .min_by(|&a, &b| {
                    dist2(pts[a], q)
                        .total_cmp(&dist2(pts[b], q))
                        .then(a.cmp(&b))
                })
                .unwrap()
        };
        let mut reached = false;
        for _ in 0..iters {
            let x = rng::uniform(&mut rng, 0.0, ext.x);
            let y = rng::uniform(&mut rng, 0.0, ext.y);
            let s = Vec2::new(x, y);
            let nn = nearest_of(&pts, s);
            let d = seg_len(pts[nn], s);
            if d == 0.0 {
                continue;
            }
            let new = pts[nn] + (s - pts[nn]) / d * 0.5;
            if !segment_free(map, pts[nn], new) || pts.contains(&new) {
                continue;
            }
            let n = pts.len() as f64;
            let r = 5.0 * (n.ln() / n).sqrt();
            let mut near: Vec<usize> = (0..pts.len())
                .filter(|&k| seg_len(pts[k], new) < r)
                .collect();
            if near.is_empty() {
                near.push(nn);
            }
            let costs: Vec<f64> = near
                .iter()
                .map(|&c| {
                    if segment_free(map, pts[c], new) {
                        cost[c] + seg_len(pts[c], new)
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            let mut bi = 0;
            for (k, &c) in costs.iter().enumerate() {
                if c < costs[bi] {
                    bi = k;
                }
            }
            pts.push(new);
            parent.push(near[bi]);
            cost.push(costs[bi]);
            if seg_len(goal, new) <= 0.5 && segment_free(map, new, goal) {
                reached = true;
                break;
            }
        }
        let mut out = vec![if reached {
            goal
        } else {
            pts[nearest_of(&pts, goal)]
        }];
        let mut v = parent[pts.len() - 1];
        while v != NONE {
            out.push(pts[v]);
            v = parent[v];
        }
        out.push(start);
        out.reverse();
        out
    }

    #[test]
    fn default_equals_best_parent_rrt() {
        let map = small_map();
        for seed in 0..4 {
            let (s, t) = (Vec2::new(1.0, 1.0), Vec2::new(9.0, 9.0));
            let mut p = RrtStar::new(
                RrtStarConfig {
                    iterations: 3000,
                    ..RrtStarConfig::default()
                },
                seed,
            );
            let plan = p.plan(&map, s, t);
            assert_eq!(
                p.last_waypoints(),
                &reference_best_parent_rrt(&map, s, t, 3000, seed)[..],
                "seed {seed}"
            );
            assert!(plan.success());
        }
    }

    #[test]
    fn quirk_rrt_reconstruction_doubles_the_start_and_skips_the_last_vertex() {
        let map = small_map();
        let (s, t) = (Vec2::new(1.0, 1.0), Vec2::new(9.0, 9.0));
        let mut q = RrtStar::new(RrtStarConfig::default(), 1);
        q.plan(&map, s, t);
        assert!(q.last_reached_goal());
        let w = q.last_waypoints();
        assert_eq!((w[0], w[1]), (s, s), "the start appears twice");
        assert_eq!(*w.last().unwrap(), t);
        let mut f = RrtStar::new(
            RrtStarConfig {
                fix_reconstruction: true,
                ..RrtStarConfig::default()
            },
            1,
        );
        f.plan(&map, s, t);
        let wf = f.last_waypoints();
        // Same tree (same stream): the fixed chain has the last vertex that the quirk skipped.
        assert_eq!(wf.len(), w.len());
        assert_ne!(wf[1], s);
        assert!(wf[wf.len() - 2].distance(t) <= 0.5);
        assert_eq!(&wf[..wf.len() - 2], &w[1..w.len() - 1]);
    }

    #[test]
    fn unreached_goal_returns_a_path_only_in_original_mode() {
        let map = small_map();
        let (s, t) = (Vec2::new(1.0, 1.0), Vec2::new(9.0, 9.0));
        let opts = RrtStarConfig {
            iterations: 30,
            ..RrtStarConfig::default()
        };
        let mut q = RrtStar::new(opts, 1);
        let plan = q.plan(&map, s, t);
        assert!(!q.last_reached_goal());
        assert!(
            plan.success(),
            "QUIRK: a path towards the vertex nearest the goal"
        );
        let mut f = RrtStar::new(
            RrtStarConfig {
                fix_reconstruction: true,
                ..opts
            },
            1,
        );
        assert!(!f.plan(&map, s, t).success());
    }

    #[test]
    fn real_rewire_lowers_the_median_cost() {
        let map = small_map();
        let (s, t) = (Vec2::new(1.0, 1.0), Vec2::new(9.0, 9.0));
        let median = |real_rewire: bool| {
            let mut costs: Vec<f64> = (0..50)
                .map(|seed| {
                    let opts = RrtStarConfig {
                        real_rewire,
                        fix_reconstruction: true,
                        ..RrtStarConfig::default()
                    };
                    let mut p = RrtStar::new(opts, seed);
                    p.plan(&map, s, t);
                    assert!(p.last_reached_goal());
                    path_length(p.last_waypoints())
                })
                .collect();
            costs.sort_by(f64::total_cmp);
            costs[25]
        };
        let (plain, real) = (median(false), median(true));
        assert!(real < plain - 0.2, "rewired {real} vs best-parent {plain}");
    }

    #[test]
    fn start_in_the_band_fails() {
        let map = inflate_brute(&pillar_map(16).unwrap(), 120);
        let s = Vec2::new(1.15, 3.0);
        assert!(map.is_blocked_world(s));
        let mut p = RrtStar::new(
            RrtStarConfig {
                iterations: 500,
                ..RrtStarConfig::default()
            },
            0,
        );
        assert_eq!(p.plan(&map, s, Vec2::new(24.0, 1.0)).path.len(), 1);
        assert_eq!(p.last_vertex_count(), 1);
    }
}
