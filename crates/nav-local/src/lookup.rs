//! The planners' collision test, inlined: "the clipped cell of the pose is blocked"
//! (docs/original-behaviour.md §1.6).
//!
//! Same arithmetic as `nav_world::GridGeometry::world_to_cell` + `BlockedGrid::is_blocked`
//! (float32 offset and division, truncation toward zero, clipping to the grid), written here so
//! that the roll-out loops inline it; `f32 as usize` truncates and saturates exactly like the
//! clipped truncation for non-negative values. A test pins the equality.

use nav_world::{BlockedGrid, blocked};

#[derive(Debug, Clone, Copy)]
pub(crate) struct Lookup<'a> {
    cells: &'a [u8],
    width: usize,
    height: usize,
    ox: f32,
    oy: f32,
    res: f32,
}

impl<'a> Lookup<'a> {
    pub(crate) fn new(map: &'a BlockedGrid) -> Self {
        let g = &map.geom;
        Self {
            cells: &map.cells,
            width: g.width,
            height: g.height,
            ox: g.origin.x as f32,
            oy: g.origin.y as f32,
            res: g.resolution,
        }
    }

    #[inline]
    fn clip(f: f32, n: usize) -> usize {
        // NaN and negatives go to 0; `as` truncates toward zero and saturates large values.
        if f >= 0.0 { (f as usize).min(n - 1) } else { 0 }
    }

    /// True when the clipped cell of (x, y) is band or occupied.
    #[inline]
    pub(crate) fn blocked(&self, x: f64, y: f64) -> bool {
        let i = Self::clip((x as f32 - self.ox) / self.res, self.width);
        let j = Self::clip((y as f32 - self.oy) / self.res, self.height);
        self.cells[j * self.width + i] != blocked::FREE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::{GridGeometry, Vec2};

    #[test]
    fn equals_the_world_lookup_everywhere() {
        let geom = GridGeometry {
            width: 37,
            height: 23,
            resolution: 0.1,
            origin: Vec2::new(-1.3, 0.7),
        };
        let mut map = BlockedGrid::new_free(geom);
        for (k, c) in map.cells.iter_mut().enumerate() {
            *c = [blocked::FREE, blocked::BAND, blocked::OCCUPIED][(k * 7 + k / 5) % 3];
        }
        let l = Lookup::new(&map);
        let mut r = nav_world::rng::stream_rng(5, 77);
        let special = [
            f64::NAN,
            -0.0,
            0.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.3,
            0.7,
            2.4,
            3.0,
        ];
        let mut xs: Vec<f64> = (0..3000)
            .map(|_| nav_world::rng::uniform(&mut r, -3.0, 5.0))
            .collect();
        xs.extend(special);
        // Points on cell borders, where float32 rounding decides.
        xs.extend((0..60).map(|k| -1.3 + 0.1 * k as f64));
        for (a, &x) in xs.iter().enumerate() {
            let y = xs[(a * 31 + 7) % xs.len()] + 1.5;
            assert_eq!(
                l.blocked(x, y),
                map.is_blocked_world(Vec2::new(x, y)),
                "({x}, {y})"
            );
            assert_eq!(
                l.blocked(y, x),
                map.is_blocked_world(Vec2::new(y, x)),
                "({y}, {x})"
            );
        }
    }
}
