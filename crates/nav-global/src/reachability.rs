//! Whether any plan can exist between two points of a map: the connected regions of its free
//! cells, 8-connected, with the start and goal cells themselves exempt from the mask as in the
//! Dijkstra search (a blocked endpoint reaches the regions of its free neighbours). It is never
//! stricter than a planner: "unreachable" here means Dijkstra cannot find a path on this map or
//! on any map with more blocked cells (the static map plus obstacles), so callers may refuse a
//! goal without drawing or planning anything (docs/limits.md).

use nav_world::{BlockedGrid, Cell, Vec2};

/// The connected free regions of a map, labelled once; queries are then O(1).
#[derive(Debug, Clone)]
pub struct Regions {
    width: usize,
    height: usize,
    geom: nav_world::GridGeometry,
    /// Region of each cell (`geom.idx` order), 0 for a blocked cell.
    label: Vec<u32>,
}

impl Regions {
    /// Labels the free cells of `map` by 8-connected flood fill.
    pub fn of(map: &BlockedGrid) -> Self {
        let g = map.geom;
        let (w, h) = (g.width, g.height);
        let mut label = vec![0u32; w * h];
        let mut next = 0u32;
        let mut stack: Vec<usize> = Vec::new();
        for start in 0..w * h {
            if label[start] != 0 || map.cells[start] != nav_world::blocked::FREE {
                continue;
            }
            next += 1;
            label[start] = next;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (i, j) = (k % w, k / w);
                for (ni, nj) in neighbours(i, j, w, h) {
                    let n = nj * w + ni;
                    if label[n] == 0 && map.cells[n] == nav_world::blocked::FREE {
                        label[n] = next;
                        stack.push(n);
                    }
                }
            }
        }
        Self {
            width: w,
            height: h,
            geom: g,
            label,
        }
    }

    /// The regions a point reaches: its cell's, or for a blocked cell those of its free
    /// neighbours (the point is clipped to the grid as the planners clip it).
    fn of_point(&self, p: Vec2) -> (Cell, Vec<u32>) {
        let c = self.geom.world_to_cell(p);
        let own = self.label[c.j * self.width + c.i];
        if own != 0 {
            return (c, vec![own]);
        }
        let mut out: Vec<u32> = neighbours(c.i, c.j, self.width, self.height)
            .map(|(i, j)| self.label[j * self.width + i])
            .filter(|&l| l != 0)
            .collect();
        out.sort_unstable();
        out.dedup();
        (c, out)
    }

    /// Whether a path from `from` to `to` may exist: the same or adjacent cells, or a free
    /// region both reach.
    pub fn connected(&self, from: Vec2, to: Vec2) -> bool {
        let (a, ra) = self.of_point(from);
        let (b, rb) = self.of_point(to);
        if a.i.abs_diff(b.i) <= 1 && a.j.abs_diff(b.j) <= 1 {
            return true;
        }
        ra.iter().any(|r| rb.contains(r))
    }
}

/// Whether a path from `from` to `to` may exist on `map` (see [`Regions`]).
pub fn reachable(map: &BlockedGrid, from: Vec2, to: Vec2) -> bool {
    Regions::of(map).connected(from, to)
}

/// The up to 8 neighbours of cell (i, j) inside a w x h grid.
fn neighbours(i: usize, j: usize, w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> {
    const OFFSETS: [(isize, isize); 8] = [
        (-1, -1),
        (0, -1),
        (1, -1),
        (-1, 0),
        (1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
    ];
    OFFSETS.into_iter().filter_map(move |(di, dj)| {
        let (ni, nj) = (i.checked_add_signed(di)?, j.checked_add_signed(dj)?);
        (ni < w && nj < h).then_some((ni, nj))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GlobalConfig, GlobalPlannerKind, build_global};
    use nav_world::{GridGeometry, blocked};

    /// A free 10 m floor with a closed square wall (one cell thick) around (7.5, 7.5).
    fn walled() -> BlockedGrid {
        let mut m = BlockedGrid::new_free(GridGeometry {
            width: 100,
            height: 100,
            resolution: 0.1,
            origin: Vec2::ZERO,
        });
        for k in 60..=90 {
            for c in [
                Cell::new(k, 60),
                Cell::new(k, 90),
                Cell::new(60, k),
                Cell::new(90, k),
            ] {
                let idx = m.geom.idx(c);
                m.cells[idx] = blocked::OCCUPIED;
            }
        }
        m
    }

    #[test]
    fn a_walled_goal_is_unreachable_and_dijkstra_agrees() {
        let m = walled();
        let (out, inside) = (Vec2::new(1.0, 1.0), Vec2::new(7.5, 7.5));
        assert!(!reachable(&m, out, inside));
        assert!(!reachable(&m, inside, out));
        assert!(reachable(&m, out, Vec2::new(9.5, 1.0)));
        assert!(reachable(&m, inside, Vec2::new(8.5, 8.5)));
        let mut d = build_global(GlobalPlannerKind::Dijkstra, &GlobalConfig::original(), 0);
        assert!(!d.plan(&m, out, inside).success());
        assert!(d.plan(&m, out, Vec2::new(9.5, 1.0)).success());
        // one gap in the wall: reachable, and Dijkstra finds the way in
        let mut open = m.clone();
        let gap = open.geom.idx(Cell::new(75, 60));
        open.cells[gap] = blocked::FREE;
        assert!(reachable(&open, out, inside));
        assert!(d.plan(&open, out, inside).success());
    }

    #[test]
    fn a_blocked_endpoint_reaches_its_free_neighbours_regions() {
        let m = walled();
        // on the wall itself: the wall's cell is blocked, its neighbours are inside and outside
        let on_wall = Vec2::new(6.05, 7.55);
        assert!(reachable(&m, on_wall, Vec2::new(1.0, 1.0)));
        assert!(reachable(&m, on_wall, Vec2::new(7.5, 7.5)));
    }
}
