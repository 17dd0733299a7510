//! Probabilistic roadmap (docs/original-behaviour.md §6.2): 2000 rejection samples, 20 valid
//! directed edges per node,
//! Dijkstra over the roadmap, then down-sampling and 0.1 m interpolation.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use nav_world::rng::{self, SimRng, stream};
use nav_world::{BlockedGrid, GridGeometry, Vec2};
use serde::{Deserialize, Serialize};

use crate::buckets::PointIndex;
use crate::planner::{GlobalPlanner, Plan};
use crate::resample::resample;
use crate::segment::segment_free;
use crate::smoothing::seg_len;

/// Bucket side of the neighbour index, metres (about 3 samples per bucket on the 25 m floor).
const BUCKET_M: f64 = 1.0;
/// Rejection sampling gives up after this many draws per requested sample (the original would
/// loop forever on a fully blocked map); the roadmap then has fewer samples.
const MAX_DRAWS_PER_SAMPLE: usize = 100;
/// `edge_count` of a node whose edges are not built yet.
const UNBUILT: u32 = u32::MAX;

/// Options of [`Prm`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PrmConfig {
    /// Free samples in the roadmap. Default 2000 (the original).
    pub samples: usize,
    /// Valid directed edges kept per node, nearest first. Default 20 (the original).
    pub k_edges: usize,
    /// Keep the roadmap's samples across plans until `reseed` (or a map of another size).
    /// Default `false`: the original's **QUIRK / PAPER!=CODE**, 2000 fresh samples at every plan
    /// (the rng keeps running), so consecutive paths differ. With `true` the samples are drawn
    /// once, on the first plan's map; each later plan drops the samples that are blocked on its
    /// map and rebuilds the edges for its map, start and goal, so two plans with the same
    /// inputs give the same path.
    pub keep_roadmap: bool,
}

impl Default for PrmConfig {
    fn default() -> Self {
        Self {
            samples: 2000,
            k_edges: 20,
            keep_roadmap: false,
        }
    }
}

/// The original's PRM planner (docs/original-behaviour.md §6.2). Nodes are the start (index 0, not
/// checked), the free
/// samples, and the goal (last, not checked); a start or goal in the band has no valid edge.
#[derive(Clone)]
pub struct Prm {
    opts: PrmConfig,
    seed: u64,
    rng: SimRng,
    /// Samples of the kept roadmap and the geometry they were drawn on.
    kept: Option<(GridGeometry, Vec<Vec2>)>,
    index: Option<PointIndex>,
    /// Directed edges, `k_edges` slots per node; `edge_count[i]` are used.
    edges: Vec<u32>,
    edge_count: Vec<u32>,
    waypoints: Vec<Vec2>,
}

impl Prm {
    /// A planner whose sampling stream is `(seed, stream::PRM)`.
    pub fn new(opts: PrmConfig, seed: u64) -> Self {
        Self {
            opts,
            seed,
            rng: rng::stream_rng(seed, stream::PRM),
            kept: None,
            index: None,
            edges: Vec::new(),
            edge_count: Vec::new(),
            waypoints: Vec::new(),
        }
    }

    pub fn options(&self) -> &PrmConfig {
        &self.opts
    }

    /// Roadmap nodes of the last path (start ... goal) before interpolation; empty on failure.
    pub fn last_waypoints(&self) -> &[Vec2] {
        &self.waypoints
    }

    /// The seed given to `new` or the last `reseed`.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    fn draw_samples(&mut self, map: &BlockedGrid) -> Vec<Vec2> {
        let g = map.geom;
        let ext = g.extent_m();
        let mut out = Vec::with_capacity(self.opts.samples);
        let max_draws = self.opts.samples.saturating_mul(MAX_DRAWS_PER_SAMPLE);
        let mut draws = 0;
        while out.len() < self.opts.samples && draws < max_draws {
            draws += 1;
            let x = g.origin.x + rng::uniform(&mut self.rng, 0.0, ext.x);
            let y = g.origin.y + rng::uniform(&mut self.rng, 0.0, ext.y);
            let p = Vec2::new(x, y);
            if !map.is_blocked_world(p) {
                out.push(p);
            }
        }
        out
    }

    /// Node positions for this plan: start, samples, goal.
    fn nodes(&mut self, map: &BlockedGrid, start: Vec2, goal: Vec2) -> Vec<Vec2> {
        let mut nodes = vec![start];
        if self.opts.keep_roadmap {
            if !matches!(&self.kept, Some((g, _)) if *g == map.geom) {
                let s = self.draw_samples(map);
                self.kept = Some((map.geom, s));
            }
            let (_, s) = self.kept.as_ref().expect("kept roadmap was just set");
            nodes.extend(s.iter().copied().filter(|&p| !map.is_blocked_world(p)));
        } else {
            nodes.extend(self.draw_samples(map));
        }
        nodes.push(goal);
        nodes
    }

    /// Indexes this plan's nodes; every node's edge list starts unbuilt.
    fn index_nodes(&mut self, map: &BlockedGrid, nodes: &[Vec2]) {
        let g = map.geom;
        let (origin, ext) = (g.origin, g.extent_m());
        let mut index = match self.index.take() {
            Some(mut ix) if ix.fits(origin, ext, BUCKET_M) => {
                ix.clear();
                ix
            }
            _ => PointIndex::new(origin, ext, BUCKET_M),
        };
        for &p in nodes {
            index.insert(p);
        }
        self.index = Some(index);
        self.edges.clear();
        self.edges.resize(nodes.len() * self.opts.k_edges, 0);
        self.edge_count.clear();
        self.edge_count.resize(nodes.len(), UNBUILT);
    }

    /// Node i's first `k_edges` valid edges in (distance, index) order, built on first use.
    /// An edge list depends only on the nodes and the map, so building it when the search
    /// first expands the node gives the roadmap the original builds for every node; nodes the
    /// search never expands are never connected.
    fn edges_of(&mut self, map: &BlockedGrid, nodes: &[Vec2], i: usize) -> &[u32] {
        let k = self.opts.k_edges;
        if self.edge_count[i] == UNBUILT {
            let index = self
                .index
                .as_mut()
                .expect("index_nodes runs before the search");
            let slots = &mut self.edges[i * k..(i + 1) * k];
            let mut kept = 0usize;
            if k > 0 {
                index.sorted_from(nodes[i], |j| {
                    if j != i && segment_free(map, nodes[i], nodes[j]) {
                        slots[kept] = j as u32;
                        kept += 1;
                    }
                    kept < k
                });
            }
            self.edge_count[i] = kept as u32;
        }
        &self.edges[i * k..i * k + self.edge_count[i] as usize]
    }

    /// Dijkstra from node 0 to the last node. The open-set minimum is the first in insertion
    /// order among equal costs (the original's dict), hence the (cost, first-insertion) key.
    fn search(&mut self, map: &BlockedGrid, nodes: &[Vec2]) -> Option<Vec<usize>> {
        let n = nodes.len();
        let goal = n - 1;
        let mut cost = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut seq = vec![u32::MAX; n];
        let mut closed = vec![false; n];
        let mut heap: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::new();
        let mut next_seq = 0u32;
        cost[0] = 0.0;
        seq[0] = next_seq;
        next_seq += 1;
        heap.push(Reverse((0f64.to_bits(), 0, 0)));
        while let Some(Reverse((cb, _, c))) = heap.pop() {
            let c = c as usize;
            if closed[c] || cb != cost[c].to_bits() {
                continue; // stale
            }
            if c == goal {
                let mut path = vec![goal];
                let mut v = goal;
                while parent[v] != usize::MAX {
                    v = parent[v];
                    path.push(v);
                }
                path.reverse();
                return Some(path);
            }
            closed[c] = true;
            for &j in self.edges_of(map, nodes, c) {
                let j = j as usize;
                if closed[j] {
                    continue;
                }
                let new = cost[c] + seg_len(nodes[c], nodes[j]);
                if seq[j] == u32::MAX {
                    seq[j] = next_seq;
                    next_seq += 1;
                } else if new >= cost[j] {
                    continue;
                }
                cost[j] = new;
                parent[j] = c;
                heap.push(Reverse((new.to_bits(), seq[j], j as u32)));
            }
        }
        None
    }
}

impl GlobalPlanner for Prm {
    fn plan(&mut self, map: &BlockedGrid, start: Vec2, goal: Vec2) -> Plan {
        let nodes = self.nodes(map, start, goal);
        self.index_nodes(map, &nodes);
        self.waypoints.clear();
        let Some(ids) = self.search(map, &nodes) else {
            return Plan::default();
        };
        self.waypoints.extend(ids.iter().map(|&i| nodes[i]));
        Plan {
            path: resample(&self.waypoints),
        }
    }

    fn reseed(&mut self, seed: u64) {
        self.seed = seed;
        self.rng = rng::stream_rng(seed, stream::PRM);
        self.kept = None;
    }

    fn name(&self) -> &'static str {
        "prm"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::buckets::dist2;
    use crate::testutil::ascii_map;
    use nav_world::{inflate_brute, pillar_map};

    fn map16() -> BlockedGrid {
        inflate_brute(&pillar_map(16).unwrap(), 120)
    }

    #[test]
    fn plans_from_start_to_goal_through_free_nodes() {
        let map = map16();
        let (s, t) = (Vec2::new(1.0, 24.0), Vec2::new(24.0, 1.0));
        let mut p = Prm::new(PrmConfig::default(), 4);
        let plan = p.plan(&map, s, t);
        assert!(plan.success());
        assert_eq!(plan.path[0], s);
        assert_eq!(*plan.path.last().unwrap(), t);
        assert!(p.last_waypoints().iter().all(|&q| !map.is_blocked_world(q)));
        // Interpolated spacing is >= 0.1 m and < 0.2 m.
        for w in plan.path.windows(2) {
            let d = w[0].distance(w[1]);
            assert!((0.1 - 1e-9..0.2).contains(&d), "{d}");
        }
        let l = crate::path_length(&plan.path);
        assert!(l > 32.6 && l < 45.0, "{l}");
    }

    #[test]
    fn knn_edges_match_a_full_sort() {
        let map = map16();
        let mut p = Prm::new(
            PrmConfig {
                samples: 400,
                ..PrmConfig::default()
            },
            8,
        );
        let nodes = p.nodes(&map, Vec2::new(1.0, 1.0), Vec2::new(12.4, 12.4));
        p.index_nodes(&map, &nodes);
        for i in 0..nodes.len() {
            let mut order: Vec<usize> = (0..nodes.len()).filter(|&j| j != i).collect();
            order.sort_by(|&a, &b| {
                dist2(nodes[a], nodes[i])
                    .total_cmp(&dist2(nodes[b], nodes[i]))
                    .then(a.cmp(&b))
            });
            let want: Vec<u32> = order
                .into_iter()
                .filter(|&j| segment_free(&map, nodes[i], nodes[j]))
                .take(p.opts.k_edges)
                .map(|j| j as u32)
                .collect();
            assert_eq!(p.edges_of(&map, &nodes, i), &want[..], "node {i}");
        }
    }

    /// The search builds edge lists only for the nodes it expands; the path must be the one of
    /// the full roadmap (every node connected first, as the original does).
    #[test]
    fn lazy_edges_give_the_full_roadmaps_path() {
        let map = map16();
        let cases = [
            (Vec2::new(1.0, 24.0), Vec2::new(24.0, 1.0)),
            (Vec2::new(12.4, 12.4), Vec2::new(24.0, 24.0)),
            (Vec2::new(6.0, 1.2), Vec2::new(7.0, 9.0)),
        ];
        for seed in 0..4 {
            for &(s, t) in &cases {
                let mut lazy = Prm::new(PrmConfig::default(), seed);
                let mut full = lazy.clone();
                let nodes = lazy.nodes(&map, s, t);
                assert_eq!(full.nodes(&map, s, t), nodes);
                lazy.index_nodes(&map, &nodes);
                full.index_nodes(&map, &nodes);
                for i in 0..nodes.len() {
                    full.edges_of(&map, &nodes, i);
                }
                let got = lazy.search(&map, &nodes);
                assert_eq!(got, full.search(&map, &nodes), "seed {seed}, {s} -> {t}");
                assert!(got.is_some());
                let unbuilt = lazy.edge_count.iter().filter(|&&c| c == UNBUILT).count();
                assert!(unbuilt > 0, "the search expanded every node (seed {seed})");
            }
        }
    }

    #[test]
    fn search_ties_go_to_the_first_inserted_node() {
        // Two equal-cost routes 0 -> 1 -> 3 and 0 -> 2 -> 3: the node inserted first into the
        // open set is expanded first and becomes the goal's parent.
        let nodes = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(2.0, 0.0),
        ];
        for (first, second) in [(1u32, 2u32), (2, 1)] {
            let mut p = Prm::new(
                PrmConfig {
                    k_edges: 2,
                    ..PrmConfig::default()
                },
                0,
            );
            p.edges = vec![first, second, 3, 0, 3, 0, 0, 0];
            p.edge_count = vec![2, 1, 1, 0];
            let map = BlockedGrid::new_free(GridGeometry {
                width: 30,
                height: 30,
                resolution: 0.1,
                origin: Vec2::new(-1.0, -1.5),
            });
            assert_eq!(p.search(&map, &nodes), Some(vec![0, first as usize, 3]));
        }
    }

    #[test]
    fn quirk_prm_resamples_every_plan() {
        let map = map16();
        let (s, t) = (Vec2::new(1.0, 24.0), Vec2::new(24.0, 1.0));
        let mut fresh = Prm::new(PrmConfig::default(), 2);
        let a = fresh.plan(&map, s, t);
        let b = fresh.plan(&map, s, t);
        assert!(a.success() && b.success());
        assert_ne!(a, b, "the original draws a new roadmap at every plan");
        let mut kept = Prm::new(
            PrmConfig {
                keep_roadmap: true,
                ..PrmConfig::default()
            },
            2,
        );
        let c = kept.plan(&map, s, t);
        let d = kept.plan(&map, s, t);
        assert_eq!(c, d);
        // The first kept plan draws exactly what a fresh planner draws.
        assert_eq!(c, a);
        // A reseed forgets the roadmap.
        kept.reseed(3);
        assert_ne!(kept.plan(&map, s, t), c);
    }

    #[test]
    fn start_in_the_band_fails() {
        let map = map16();
        // 1.0 m left of the pillar at x in [2.1, 4.2], y in [2.2, 4.3]: inside the band.
        let s = Vec2::new(1.15, 3.0);
        assert!(map.is_blocked_world(s));
        let mut p = Prm::new(PrmConfig::default(), 0);
        assert!(p.plan(&map, s, Vec2::new(24.0, 1.0)).path.is_empty());
        assert!(p.last_waypoints().is_empty());
    }

    #[test]
    fn sampling_gives_up_on_a_blocked_map() {
        let map = ascii_map("ooo\nooo");
        let mut p = Prm::new(
            PrmConfig {
                samples: 50,
                ..PrmConfig::default()
            },
            0,
        );
        assert!(
            !p.plan(&map, Vec2::new(0.05, 0.05), Vec2::new(0.25, 0.15))
                .success()
        );
    }
}
