//! What an episode figure shows, independent of the output format: the world-to-pixel view,
//! the map's cells merged into rectangles, the obstacles split into static and moving, and the
//! palette. The SVG writer and the bitmap renderer both draw from this, so the two agree.

use nav_world::{Cell, GridGeometry, StaticLayer, Vec2, blocked};
use replan_pomdp::EpisodeTrace;

/// An RGB colour.
pub(crate) type Rgb = (u8, u8, u8);

/// The palette of the episode figures (close to the paper's Fig. 3).
pub(crate) mod palette {
    use super::Rgb;
    pub(crate) const BACKGROUND: Rgb = (255, 255, 255);
    /// Around the floor (the figure's margin).
    pub(crate) const OUTSIDE: Rgb = (236, 236, 236);
    pub(crate) const BAND: Rgb = (222, 222, 222);
    pub(crate) const PILLAR: Rgb = (60, 60, 60);
    pub(crate) const STATIC_OBSTACLE: Rgb = (150, 110, 80);
    pub(crate) const MOVING_OBSTACLE: Rgb = (230, 140, 30);
    pub(crate) const ROBOT: Rgb = (30, 90, 200);
    // Earlier paths pale and thin, the final one dark and thick: told apart at a glance.
    pub(crate) const PATH: Rgb = (150, 205, 160);
    pub(crate) const PATH_CURRENT: Rgb = (0, 110, 30);
    pub(crate) const REPLAN: Rgb = (210, 30, 40);
    pub(crate) const START: Rgb = (30, 90, 200);
    pub(crate) const GOAL: Rgb = (200, 0, 160);
}

/// `#rrggbb` for SVG attributes.
pub(crate) fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Space drawn around the floor, metres: an obstacle ring (radius 1.5 m) centred on the edge
/// stays whole.
pub(crate) const MARGIN_M: f64 = 2.0;

/// Maps world metres to image pixels: x to the right, y up in the world and down in the image.
/// The view is the floor plus [`MARGIN_M`] on every side.
#[derive(Debug, Clone, Copy)]
pub(crate) struct View {
    /// World point at the image's bottom-left corner (the floor's origin less the margin).
    origin: Vec2,
    height_m: f64,
    /// Pixels per metre.
    pub(crate) scale: f64,
    pub(crate) width_px: f64,
    pub(crate) height_px: f64,
}

impl View {
    /// A view of the whole floor of `geom` and its margin at `scale` pixels per metre.
    pub(crate) fn new(geom: &GridGeometry, scale: f64) -> Self {
        let ext = geom.extent_m();
        let m = MARGIN_M;
        Self {
            origin: Vec2::new(geom.origin.x - m, geom.origin.y - m),
            height_m: ext.y + 2.0 * m,
            scale,
            width_px: (ext.x + 2.0 * m) * scale,
            height_px: (ext.y + 2.0 * m) * scale,
        }
    }

    /// A view whose larger side is `size_px` pixels.
    pub(crate) fn fit(geom: &GridGeometry, size_px: u32) -> Self {
        let ext = geom.extent_m();
        Self::new(
            geom,
            f64::from(size_px) / (ext.x.max(ext.y) + 2.0 * MARGIN_M),
        )
    }

    /// The world point at fractional pixel (`x`, `y`).
    pub(crate) fn world(&self, (x, y): (f64, f64)) -> Vec2 {
        Vec2::new(
            self.origin.x + x / self.scale,
            self.origin.y + self.height_m - y / self.scale,
        )
    }

    /// Pixel coordinates (fractional) of a world point.
    pub(crate) fn px(&self, p: Vec2) -> (f64, f64) {
        (
            (p.x - self.origin.x) * self.scale,
            (self.height_m - (p.y - self.origin.y)) * self.scale,
        )
    }

    /// Rounded pixel coordinates for raster backends.
    pub(crate) fn px_i32(&self, p: Vec2) -> (i32, i32) {
        let (x, y) = self.px(p);
        (x.round() as i32, y.round() as i32)
    }
}

/// A rectangle of cells `[i0, i1) x [j0, j1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct CellRect {
    pub(crate) j0: usize,
    pub(crate) i0: usize,
    pub(crate) i1: usize,
    pub(crate) j1: usize,
}

/// Merges the cells where `pick(i, j)` holds into rectangles: runs along each row, and a run
/// identical to one in the row below extends that rectangle. Pillars become one rectangle each,
/// which keeps the SVG small; the order (by first row, then column) is deterministic.
pub(crate) fn cell_rects(
    width: usize,
    height: usize,
    pick: impl Fn(usize, usize) -> bool,
) -> Vec<CellRect> {
    let mut done = Vec::new();
    let mut open: Vec<CellRect> = Vec::new();
    for j in 0..height {
        let mut runs = Vec::new();
        let mut i = 0;
        while i < width {
            if pick(i, j) {
                let i0 = i;
                while i < width && pick(i, j) {
                    i += 1;
                }
                runs.push((i0, i));
            } else {
                i += 1;
            }
        }
        let mut next = Vec::with_capacity(runs.len());
        for (i0, i1) in runs {
            match open.iter().position(|r| r.i0 == i0 && r.i1 == i1) {
                Some(k) => {
                    let mut r = open.swap_remove(k);
                    r.j1 = j + 1;
                    next.push(r);
                }
                None => next.push(CellRect {
                    j0: j,
                    i0,
                    i1,
                    j1: j + 1,
                }),
            }
        }
        done.append(&mut open);
        open = next;
    }
    done.append(&mut open);
    done.sort_unstable();
    done
}

/// The map's obstacle cells (occupied and unknown), as rectangles.
pub(crate) fn pillar_rects(layer: &StaticLayer) -> Vec<CellRect> {
    let g = &layer.grid;
    cell_rects(g.geom.width, g.geom.height, |i, j| {
        g.is_obstacle(Cell::new(i, j))
    })
}

/// The planners' inflated map (band and occupied cells), as rectangles: drawn under the
/// pillars, so a band row around a pillar is one run instead of two.
pub(crate) fn band_rects(layer: &StaticLayer) -> Vec<CellRect> {
    let b = &layer.inflated;
    let w = b.geom.width;
    cell_rects(w, b.geom.height, |i, j| b.cells[j * w + i] != blocked::FREE)
}

/// World corners (lower-left, upper-right) of a cell rectangle.
pub(crate) fn rect_world(geom: &GridGeometry, r: &CellRect) -> (Vec2, Vec2) {
    let res = geom.res();
    (
        Vec2::new(
            geom.origin.x + r.i0 as f64 * res,
            geom.origin.y + r.j0 as f64 * res,
        ),
        Vec2::new(
            geom.origin.x + r.i1 as f64 * res,
            geom.origin.y + r.j1 as f64 * res,
        ),
    )
}

/// One obstacle over the episode.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ObstacleTrack {
    /// Centre after each control step (index 0: at reset).
    pub(crate) points: Vec<Vec2>,
    /// Never moved (an unforeseen static obstacle): drawn as a filled disk.
    pub(crate) is_static: bool,
}

/// The obstacles of the trace, in their sampling order.
pub(crate) fn obstacle_tracks(trace: &EpisodeTrace) -> Vec<ObstacleTrack> {
    let n = trace.obstacles.first().map_or(0, Vec::len);
    (0..n)
        .map(|k| {
            let points: Vec<Vec2> = trace
                .obstacles
                .iter()
                .filter_map(|step| step.get(k).copied())
                .collect();
            let first = points[0];
            let is_static = points.iter().all(|p| *p == first);
            ObstacleTrack { points, is_static }
        })
        .collect()
}

/// Index into `trace.paths` of the reference path in force at frame `k` (the state after
/// control step k): the last path whose replan happened at or before step k.
pub(crate) fn path_at(trace: &EpisodeTrace, k: usize) -> usize {
    trace
        .replans
        .iter()
        .take_while(|m| m.control_step as usize <= k)
        .count()
        .min(trace.paths.len().saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_rects_merge_squares_and_keep_l_shapes_exact() {
        // Two 2x2 squares and an L: 0-based rows bottom-up.
        let rows = ["##...#", "##..##", "......", "...##.", "...##."];
        let pick = |i: usize, j: usize| rows[j].as_bytes()[i] == b'#';
        let rects = cell_rects(6, rows.len(), pick);
        let covered: usize = rects.iter().map(|r| (r.i1 - r.i0) * (r.j1 - r.j0)).sum();
        let expected = rows
            .iter()
            .map(|r| r.bytes().filter(|&b| b == b'#').count())
            .sum::<usize>();
        assert_eq!(covered, expected);
        assert!(rects.contains(&CellRect {
            j0: 0,
            i0: 0,
            i1: 2,
            j1: 2
        }));
        assert!(rects.contains(&CellRect {
            j0: 3,
            i0: 3,
            i1: 5,
            j1: 5
        }));
        // The L (cells (5,0), (4,1), (5,1)) needs two rectangles.
        assert_eq!(rects.len(), 4);
        for r in &rects {
            for j in r.j0..r.j1 {
                for i in r.i0..r.i1 {
                    assert!(pick(i, j), "cell ({i},{j}) is not picked");
                }
            }
        }
    }

    #[test]
    fn view_flips_y_scales_and_keeps_a_margin() {
        let geom = GridGeometry::floor_25m();
        let v = View::fit(&geom, 250);
        let ext = geom.extent_m();
        let m = MARGIN_M * v.scale;
        let (x, y) = v.px(geom.origin);
        assert!((x - m).abs() < 1e-9 && (y - (ext.y * v.scale + m)).abs() < 1e-9);
        let (x, y) = v.px(geom.origin + ext);
        assert!((x - (250.0 - m)).abs() < 1e-9 && (y - m).abs() < 1e-9);
        // An obstacle ring of radius 1.5 m centred on the floor's corner stays in the image.
        let (x, y) = v.px(geom.origin);
        assert!(x - 1.5 * v.scale >= 0.0 && y + 1.5 * v.scale <= v.height_px);
        let back = v.world(v.px(Vec2::new(3.25, 7.5)));
        assert!((back.x - 3.25).abs() < 1e-9 && (back.y - 7.5).abs() < 1e-9);
    }

    #[test]
    fn sixteen_pillars_are_sixteen_rectangles() {
        let grid = nav_world::pillar_map(16).expect("built-in map");
        let layer = StaticLayer::new(grid);
        let rects = pillar_rects(&layer);
        let cells: usize = rects.iter().map(|r| (r.i1 - r.i0) * (r.j1 - r.j0)).sum();
        assert_eq!(
            cells,
            layer.grid.count(nav_world::occ::OCCUPIED) + layer.grid.count(nav_world::occ::UNKNOWN)
        );
        assert!(rects.len() >= 16, "{} rectangles", rects.len());
    }
}
