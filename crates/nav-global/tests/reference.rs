//! Reference numbers of the original on the bare pillar maps (docs/original-behaviour.md §2.3,
//! 12.11): smoothed
//! Dijkstra lengths of the corner pairs.

use nav_global::{Dijkstra, DijkstraConfig, GlobalPlanner, smoothed_length};
use nav_world::{Vec2, inflate_brute, pillar_map};

const STARTS: [(f64, f64); 4] = [(1.0, 1.0), (1.0, 24.0), (24.0, 1.0), (24.0, 24.0)];

type Xy = (f64, f64);
/// An accepted (start, goal, smoothed length L in metres).
type Pair = (Xy, Xy, f64);

/// (map, 4th goal candidate, accepted pairs).
fn table() -> Vec<(u32, Xy, Vec<Pair>)> {
    vec![
        (
            9,
            (24.0, 24.0),
            vec![
                ((1.0, 1.0), (24.0, 24.0), 35.11),
                ((24.0, 24.0), (1.0, 1.0), 35.42),
                ((1.0, 24.0), (24.0, 1.0), 35.75),
                ((24.0, 1.0), (1.0, 24.0), 35.65),
            ],
        ),
        (
            16,
            (21.0, 21.0),
            vec![
                ((24.0, 24.0), (1.0, 1.0), 35.39),
                ((1.0, 24.0), (24.0, 1.0), 35.73),
                ((24.0, 1.0), (1.0, 24.0), 35.74),
            ],
        ),
        (
            25,
            (21.0, 21.0),
            vec![
                ((1.0, 1.0), (21.0, 21.0), 29.15),
                ((24.0, 24.0), (1.0, 1.0), 33.88),
                ((1.0, 24.0), (24.0, 1.0), 34.11),
                ((24.0, 1.0), (1.0, 24.0), 34.04),
            ],
        ),
    ]
}

#[test]
fn corner_pair_smoothed_lengths_match_the_original() {
    for (n, fourth, accepted) in table() {
        let map = inflate_brute(&pillar_map(n).unwrap(), 120);
        let goals = [(1.0, 1.0), (1.0, 24.0), (24.0, 1.0), fourth];
        let mut planner = Dijkstra::new(DijkstraConfig::default(), u64::from(n));
        let mut n_accepted = 0;
        for s in STARTS {
            for t in goals {
                let plan = planner.plan(&map, Vec2::new(s.0, s.1), Vec2::new(t.0, t.1));
                let want = accepted.iter().find(|(a, b, _)| *a == s && *b == t);
                match want {
                    Some(&(_, _, l_ref)) => {
                        assert!(plan.success(), "{n} pillars {s:?} -> {t:?} failed");
                        let l = smoothed_length(&plan.path);
                        assert!(
                            (l - l_ref).abs() < 0.2,
                            "{n} pillars {s:?} -> {t:?}: {l:.2} vs {l_ref}"
                        );
                        n_accepted += 1;
                    }
                    None => {
                        // Rejected by the 25 m rule, or a planner failure (start == goal, goal
                        // inside a pillar).
                        let l = if plan.success() {
                            smoothed_length(&plan.path)
                        } else {
                            0.0
                        };
                        assert!(
                            l < 25.0,
                            "{n} pillars {s:?} -> {t:?} should be rejected: {l:.2}"
                        );
                    }
                }
            }
        }
        assert_eq!(n_accepted, accepted.len());
    }
}

#[test]
fn goal_inside_a_sixteen_pillar_fails_and_start_equal_goal_fails() {
    let map = inflate_brute(&pillar_map(16).unwrap(), 120);
    let mut p = Dijkstra::new(DijkstraConfig::default(), 0);
    assert_eq!(
        p.plan(&map, Vec2::new(1.0, 1.0), Vec2::new(21.0, 21.0))
            .path
            .len(),
        1
    );
    assert_eq!(
        p.plan(&map, Vec2::new(1.0, 1.0), Vec2::new(1.0, 1.0))
            .path
            .len(),
        1
    );
}
