//! What the expert precomputes about the map once per episode: the clearance of every
//! walk tile (how far it is from a wall) and, on maps with a goal, a flow field (walking
//! distance to the goal along the walk grid), so corridors are routed without a
//! per-frame path search.

use crate::game::{MapInfo, Rect, WALK_TILE, WalkGrid};
use std::collections::BinaryHeap;

/// Cost of an orthogonal / diagonal step in the flow field (octile distance, 1/10 tile).
const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;
/// Flow distance of a tile the goal cannot be reached from.
pub const UNREACHABLE: u32 = u32::MAX;

/// Per-episode terrain knowledge at walk-tile resolution (8 px).
#[derive(Clone, Debug, Default)]
pub struct Terrain {
    /// Width and height in walk tiles.
    pub w: i32,
    pub h: i32,
    /// Chebyshev distance in walk tiles to the nearest blocked tile (or the map edge);
    /// 0 on blocked tiles.
    clearance: Vec<u16>,
    /// Walking distance to the goal in 1/10 tile, `UNREACHABLE` where there is none.
    flow: Vec<u32>,
}

impl Terrain {
    /// Clearance of every tile of `map` (`WalkGrid::clearance`).
    pub fn new(map: &MapInfo) -> Terrain {
        let (w, h) = (map.walk.width as i32, map.walk.height as i32);
        let n = (w * h).max(0) as usize;
        let clearance = map.walk.clearance();
        Terrain {
            w,
            h,
            clearance,
            flow: vec![UNREACHABLE; n],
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

    /// The clearance (walk tiles) a unit whose box reaches `extent` px from its centre
    /// needs on the tile under its centre so that the whole box stands on walkable tiles.
    pub fn needed_clearance(extent: i32) -> i32 {
        // The centre can sit anywhere in its tile: up to 7 px towards the wall.
        (extent + WALK_TILE - 1) / WALK_TILE + 1
    }

    /// Whether a unit that needs `need` tiles of clearance can walk in a straight line
    /// from (x0, y0) to (x1, y1), checked every half walk tile.
    pub fn segment_clear(&self, x0: i32, y0: i32, x1: i32, y1: i32, need: i32) -> bool {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let steps = (dx.abs().max(dy.abs()) / (WALK_TILE / 2)).max(1);
        (0..=steps).all(|s| {
            self.clearance_px(x0 + dx * s / steps, y0 + dy * s / steps) >= need.min(u16::MAX as i32)
        })
    }

    /// Computes the flow field toward `goal` (pixels) for units needing `need` tiles of
    /// clearance: Dijkstra with octile steps from every goal tile. Tiles that are too
    /// narrow for the unit are not walked through.
    pub fn compute_flow(&mut self, goal: &Rect, need: i32) {
        let w = self.w;
        self.flow.iter_mut().for_each(|f| *f = UNREACHABLE);
        let mut heap = BinaryHeap::new();
        let tiles = |lo: i32, hi: i32, max: i32| {
            (lo.div_euclid(WALK_TILE).max(0))..=(hi.div_euclid(WALK_TILE).min(max - 1))
        };
        for ty in tiles(goal.top, goal.bottom, self.h) {
            for tx in tiles(goal.left, goal.right, w) {
                let i = (ty * w + tx) as usize;
                if self.clearance[i] > 0 {
                    self.flow[i] = 0;
                    heap.push(std::cmp::Reverse((0u32, tx, ty)));
                }
            }
        }
        while let Some(std::cmp::Reverse((d, tx, ty))) = heap.pop() {
            if d > self.flow[(ty * w + tx) as usize] {
                continue;
            }
            for (dx, dy) in WalkGrid::NEIGHBOURS {
                let (nx, ny) = (tx + dx, ty + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= self.h {
                    continue;
                }
                let j = (ny * w + nx) as usize;
                if (self.clearance[j] as i32) < need {
                    continue;
                }
                // No corner cutting past a wall.
                if dx != 0 && dy != 0 {
                    let a = (ty * w + nx) as usize;
                    let b = (ny * w + tx) as usize;
                    if (self.clearance[a] as i32) < need || (self.clearance[b] as i32) < need {
                        continue;
                    }
                }
                let nd = d + if dx != 0 && dy != 0 {
                    DIAGONAL
                } else {
                    STRAIGHT
                };
                if nd < self.flow[j] {
                    self.flow[j] = nd;
                    heap.push(std::cmp::Reverse((nd, nx, ny)));
                }
            }
        }
    }

    /// Walking distance to the goal from pixel (x, y), in pixels; `None` if unreachable
    /// (or no flow field was computed).
    pub fn flow_px(&self, x: i32, y: i32) -> Option<f64> {
        let (tx, ty) = (x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE));
        if tx < 0 || ty < 0 || tx >= self.w || ty >= self.h {
            return None;
        }
        match self.flow[(ty * self.w + tx) as usize] {
            UNREACHABLE => None,
            d => Some(d as f64 * WALK_TILE as f64 / STRAIGHT as f64),
        }
    }

    /// A point about `lookahead` px ahead along the flow field from (x, y) (the tile
    /// reached by following the steepest descent), pixels; `None` without a flow there.
    pub fn flow_step(&self, x: i32, y: i32, lookahead: i32) -> Option<(i32, i32)> {
        let (mut tx, mut ty) = (x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE));
        let mut d = self.flow_at(tx, ty)?;
        for _ in 0..(lookahead / WALK_TILE).max(1) {
            let mut best = None;
            for (dx, dy) in WalkGrid::NEIGHBOURS {
                if let Some(nd) = self.flow_at(tx + dx, ty + dy)
                    && nd < d
                    && best.is_none_or(|(bd, _, _)| nd < bd)
                {
                    best = Some((nd, tx + dx, ty + dy));
                }
            }
            match best {
                Some((nd, nx, ny)) => (d, tx, ty) = (nd, nx, ny),
                None => break,
            }
        }
        Some((
            tx * WALK_TILE + WALK_TILE / 2,
            ty * WALK_TILE + WALK_TILE / 2,
        ))
    }

    fn flow_at(&self, tx: i32, ty: i32) -> Option<u32> {
        if tx < 0 || ty < 0 || tx >= self.w || ty >= self.h {
            return None;
        }
        match self.flow[(ty * self.w + tx) as usize] {
            UNREACHABLE => None,
            d => Some(d),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 40 × 40 walk tiles (320 px) with a wall across row 20 except a gap at tiles 30..35.
    fn wall_with_gap() -> MapInfo {
        let mut m = MapInfo::open("gap", 320, 320);
        for tx in 0..40 {
            if !(30..35).contains(&tx) {
                m.walk.set(tx, 20, false);
                m.walk.set(tx, 21, false);
            }
        }
        m
    }

    #[test]
    fn clearance_counts_tiles_to_the_nearest_wall() {
        let t = Terrain::new(&wall_with_gap());
        assert_eq!(t.clearance_px(5 * 8, 20 * 8), 0);
        assert_eq!(t.clearance_px(5 * 8, 19 * 8), 1);
        assert_eq!(t.clearance_px(5 * 8, 17 * 8), 3);
        assert_eq!(t.clearance_px(0, 5 * 8), 1); // map edge
        assert_eq!(t.clearance_px(-5, 5), 0);
    }

    #[test]
    fn flow_routes_through_the_gap() {
        let m = wall_with_gap();
        let mut t = Terrain::new(&m);
        // Goal: the bottom-left corner area; start top-left. The straight line is walled.
        t.compute_flow(&Rect::new(16, 260, 60, 300), 2);
        let from = t.flow_px(24, 24).unwrap();
        // Must go around through x ≈ 260 px and back: far longer than the 250 px straight.
        assert!(from > 400.0, "flow distance {from}");
        // Following the flow from the start heads right, toward the gap.
        let (x, _) = t.flow_step(24, 24, 64).unwrap();
        assert!(x > 60, "flow step x {x}");
        // A wall tile has no flow; a gap too narrow for a big unit is closed.
        assert!(t.flow_px(5 * 8, 20 * 8).is_none());
        t.compute_flow(&Rect::new(16, 260, 60, 300), 4);
        assert!(t.flow_px(24, 24).is_none());
    }

    #[test]
    fn segment_clear_sees_walls() {
        let t = Terrain::new(&wall_with_gap());
        assert!(t.segment_clear(40, 40, 200, 120, 2));
        assert!(!t.segment_clear(40, 40, 40, 250, 2));
        assert!(t.segment_clear(260, 100, 260, 250, 2));
    }
}
