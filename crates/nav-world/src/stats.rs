//! Map statistics for `replan map stats`.

use crate::costmap::StaticLayer;
use crate::grid::occ;

/// Cell counts of a map; serialised as the CLI's `--json` object (snake_case keys).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapStats {
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Metres per cell.
    pub resolution: f32,
    /// World position of the lower-left corner (x, y), metres.
    pub origin: [f64; 2],
    pub occupied_cells: usize,
    pub free_cells: usize,
    pub unknown_cells: usize,
    /// Cells in the inflation band only (occupied and unknown cells excluded).
    pub inflated_cells: usize,
}

/// Counts of the layer's grid and of its inflation band.
pub fn map_stats(layer: &StaticLayer) -> MapStats {
    let grid = &layer.grid;
    MapStats {
        width: grid.geom.width,
        height: grid.geom.height,
        resolution: grid.geom.resolution,
        origin: [grid.geom.origin.x, grid.geom.origin.y],
        occupied_cells: grid.count(occ::OCCUPIED),
        free_cells: grid.count(occ::FREE),
        unknown_cells: grid.count(occ::UNKNOWN),
        inflated_cells: layer.inflated.band_count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_pillar_stats() {
        let g = crate::pillars::pillar_map(16).unwrap();
        let s = map_stats(&StaticLayer::new(g));
        assert_eq!(
            (s.width, s.height, s.occupied_cells, s.unknown_cells),
            (250, 250, 7056, 0)
        );
        assert_eq!(s.free_cells, 62_500 - 7056);
        assert_eq!(s.inflated_cells, 18_752);
    }
}
