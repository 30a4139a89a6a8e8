//! What the expert precomputes about the map once per episode: the clearance of every
//! walk tile (how far it is from a wall) and, on maps with a goal, a flow field (walking
//! distance to the goal along the walk grid), so corridors are routed without a
//! per-frame path search.

use crate::game::{FlowField, MapInfo, Rect, WALK_TILE, segment_samples};

/// Per-episode terrain knowledge at walk-tile resolution (8 px).
#[derive(Clone, Debug, Default)]
pub struct MapKnowledge {
    /// Width and height in walk tiles.
    pub w: i32,
    pub h: i32,
    /// Chebyshev distance in walk tiles to the nearest blocked tile (or the map edge);
    /// 0 on blocked tiles.
    clearance: Vec<u16>,
    /// Walking distance to the goal (none reachable until `compute_flow`).
    flow: FlowField,
}

impl MapKnowledge {
    /// Clearance of every tile of `map` (`WalkGrid::clearance`).
    pub fn new(map: &MapInfo) -> MapKnowledge {
        let (w, h) = (map.walk.width as i32, map.walk.height as i32);
        let clearance = map.walk.clearance();
        MapKnowledge {
            w,
            h,
            clearance,
            flow: FlowField::unreachable(w, h),
        }
    }

    /// The centre of the most open walkable tile (largest clearance; ties go to the one
    /// nearest the map centre), pixels: where a kiting unit has the most room to circle.
    pub fn most_open_point(&self) -> (i32, i32) {
        let (cx, cy) = (self.w / 2, self.h / 2);
        let mut best = (0u16, i32::MAX, cx, cy);
        for ty in 0..self.h {
            for tx in 0..self.w {
                let c = self.clearance[(ty * self.w + tx) as usize];
                let d = (tx - cx).abs() + (ty - cy).abs();
                if c > best.0 || (c == best.0 && c > 0 && d < best.1) {
                    best = (c, d, tx, ty);
                }
            }
        }
        (
            best.2 * WALK_TILE + WALK_TILE / 2,
            best.3 * WALK_TILE + WALK_TILE / 2,
        )
    }

    /// Clearance in walk tiles of the tile under pixel (x, y); 0 outside the map.
    pub fn clearance_px(&self, x: i32, y: i32) -> i32 {
        let (tx, ty) = (x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE));
        if tx < 0 || ty < 0 || tx >= self.w || ty >= self.h {
            return 0;
        }
        self.clearance[(ty * self.w + tx) as usize] as i32
    }

    /// Distance in pixels from (x, y) to the nearest wall, to walk-tile precision.
    pub fn wall_distance_px(&self, x: i32, y: i32) -> i32 {
        (self.clearance_px(x, y) * WALK_TILE - WALK_TILE / 2).max(0)
    }

    /// Whether a unit that needs `need` tiles of clearance can walk in a straight line
    /// from (x0, y0) to (x1, y1) (at the points of [`segment_samples`]).
    pub fn segment_clear(&self, x0: i32, y0: i32, x1: i32, y1: i32, need: i32) -> bool {
        let need = need.min(u16::MAX as i32);
        segment_samples((x0, y0), (x1, y1)).all(|(x, y)| self.clearance_px(x, y) >= need)
    }

    /// Computes the flow field toward `goal` (pixels) for units needing `need` tiles of
    /// clearance (`FlowField::toward`): tiles that are too narrow for the unit are not
    /// walked through.
    pub fn compute_flow(&mut self, goal: &Rect, need: i32) {
        self.flow = FlowField::toward(&self.clearance, self.w, self.h, goal, need);
    }

    /// Walking distance to the goal from pixel (x, y), in pixels; `None` if unreachable
    /// (or no flow field was computed).
    pub fn flow_px(&self, x: i32, y: i32) -> Option<f64> {
        self.flow.distance_px(x, y)
    }

    /// A point about `lookahead` px ahead along the flow field from (x, y) (the tile
    /// reached by following the steepest descent), pixels; `None` without a flow there.
    pub fn flow_step(&self, x: i32, y: i32, lookahead: i32) -> Option<(i32, i32)> {
        self.flow.step(x, y, lookahead)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::game::route::wall_with_gap;

    #[test]
    fn clearance_counts_tiles_to_the_nearest_wall() {
        let t = MapKnowledge::new(&wall_with_gap());
        assert_eq!(t.clearance_px(5 * 8, 20 * 8), 0);
        assert_eq!(t.clearance_px(5 * 8, 19 * 8), 1);
        assert_eq!(t.clearance_px(5 * 8, 17 * 8), 3);
        assert_eq!(t.clearance_px(0, 5 * 8), 1); // map edge
        assert_eq!(t.clearance_px(-5, 5), 0);
    }

    #[test]
    fn segment_clear_sees_walls() {
        let t = MapKnowledge::new(&wall_with_gap());
        assert!(t.segment_clear(40, 40, 200, 120, 2));
        assert!(!t.segment_clear(40, 40, 40, 250, 2));
        assert!(t.segment_clear(260, 100, 260, 250, 2));
    }
}
