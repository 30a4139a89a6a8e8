//! The static map a player knows: size, walkability at 8 px, named regions.

use super::route::{GoalRoutes, MAX_ROUTE_CLEARANCE, needed_clearance};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Pixels per walk tile (BW's walkability resolution).
pub const WALK_TILE: i32 = 8;
/// Pixels per build tile.
pub const BUILD_TILE: i32 = 32;

/// An axis-aligned rectangle in pixels, both edges inclusive (as BW unit boxes:
/// a unit at x with left extent l covers x − l ..= x + r).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rect {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
}

impl Rect {
    pub const fn new(left: i32, top: i32, right: i32, bottom: i32) -> Self {
        Rect {
            left,
            top,
            right,
            bottom,
        }
    }

    /// The box of a unit of type `t` centred at (x, y), pixels.
    pub fn unit_box(t: super::UnitType, x: i32, y: i32) -> Rect {
        let d = t.data();
        Rect::new(
            x - d.dim_left,
            y - d.dim_up,
            x + d.dim_right,
            y + d.dim_down,
        )
    }

    pub fn contains(&self, x: i32, y: i32) -> bool {
        x >= self.left && x <= self.right && y >= self.top && y <= self.bottom
    }

    pub fn intersects(&self, o: &Rect) -> bool {
        self.left <= o.right && o.left <= self.right && self.top <= o.bottom && o.top <= self.bottom
    }

    /// Centre, pixels (rounded down).
    pub fn centre(&self) -> (i32, i32) {
        ((self.left + self.right) / 2, (self.top + self.bottom) / 2)
    }
}

/// A named rectangular region of the map (a corridor, a goal, a spawn area).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Region {
    pub name: String,
    #[serde(flatten)]
    pub rect: Rect,
}

/// The points (pixels) at which the agents test a straight line from `a` to `b` against
/// the walls: every half walk tile (4 px) along the longer axis, both ends included.
/// Sampling, not an exact clip: a line that only grazes a wall tile's corner between two
/// samples passes. Exact queries (parry2d shapes of the wall tiles) were measured against
/// it: identical on the open maps, but on the Fall of the Empire's corridors they differ on
/// about 1 in 1,000 random segments up to 200 px, move the learned models' and the
/// expert's scores there by about 3 %, and take 2.2–2.7× as long; the samples stay.
pub fn segment_samples(a: (i32, i32), b: (i32, i32)) -> impl Iterator<Item = (i32, i32)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let steps = (dx.abs().max(dy.abs()) / (WALK_TILE / 2)).max(1);
    (0..=steps).map(move |s| (a.0 + dx * s / steps, a.1 + dy * s / steps))
}

/// Walkability at walk-tile resolution (8 × 8 px), row-major.
///
/// Serialised as `{"width": W, "height": H, "rows": ["..##..", ...]}` with `.` for
/// walkable and `#` for blocked, so map files stay readable and diffable.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WalkGrid {
    /// Width in walk tiles.
    pub width: u32,
    /// Height in walk tiles.
    pub height: u32,
    cells: Vec<bool>,
}

impl WalkGrid {
    /// The eight steps from a tile to its neighbours, tiles (straight ones first; the
    /// order is the emulator's and the expert's tie-break, so it is fixed).
    pub const NEIGHBOURS: [(i32, i32); 8] = [
        (1, 0),
        (-1, 0),
        (0, 1),
        (0, -1),
        (1, 1),
        (1, -1),
        (-1, 1),
        (-1, -1),
    ];

    /// A grid of `width × height` walk tiles, all walkable.
    pub fn open(width: u32, height: u32) -> Self {
        WalkGrid {
            width,
            height,
            cells: vec![true; width as usize * height as usize],
        }
    }

    /// Whether walk tile (tx, ty) is walkable; outside the grid is not.
    pub fn walkable(&self, tx: i32, ty: i32) -> bool {
        if tx < 0 || ty < 0 || tx >= self.width as i32 || ty >= self.height as i32 {
            return false;
        }
        self.cells[ty as usize * self.width as usize + tx as usize]
    }

    /// Whether the walk tile under pixel (x, y) is walkable.
    pub fn walkable_px(&self, x: i32, y: i32) -> bool {
        self.walkable(x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE))
    }

    /// Sets walk tile (tx, ty); ignored outside the grid.
    pub fn set(&mut self, tx: i32, ty: i32, walkable: bool) {
        if tx >= 0 && ty >= 0 && tx < self.width as i32 && ty < self.height as i32 {
            self.cells[ty as usize * self.width as usize + tx as usize] = walkable;
        }
    }

    /// Whether a straight line from pixel `a` to pixel `b` crosses only walkable tiles
    /// (at the points of [`segment_samples`]).
    pub fn segment_walkable(&self, a: (i32, i32), b: (i32, i32)) -> bool {
        segment_samples(a, b).all(|(x, y)| self.walkable_px(x, y))
    }

    /// Whether every walk tile under the pixel rectangle is walkable.
    pub fn rect_walkable(&self, r: &Rect) -> bool {
        let (x0, x1) = (r.left.div_euclid(WALK_TILE), r.right.div_euclid(WALK_TILE));
        let (y0, y1) = (r.top.div_euclid(WALK_TILE), r.bottom.div_euclid(WALK_TILE));
        (y0..=y1).all(|ty| (x0..=x1).all(|tx| self.walkable(tx, ty)))
    }

    /// Builds a grid from rows of `.` (walkable) and `#` (blocked).
    pub fn from_rows(rows: &[String]) -> Result<Self, String> {
        let height = rows.len() as u32;
        let width = rows.first().map_or(0, |r| r.chars().count()) as u32;
        let mut cells = Vec::with_capacity(width as usize * height as usize);
        for (i, row) in rows.iter().enumerate() {
            if row.chars().count() as u32 != width {
                return Err(format!(
                    "walk row {i} has {} tiles, expected {width}",
                    row.chars().count()
                ));
            }
            for (j, c) in row.chars().enumerate() {
                cells.push(match c {
                    '.' => true,
                    '#' => false,
                    other => {
                        return Err(format!(
                            "walk row {i}, column {j}: `{other}` is neither `.` (walkable) nor `#` (blocked)"
                        ));
                    }
                });
            }
        }
        Ok(WalkGrid {
            width,
            height,
            cells,
        })
    }

    /// Clearance of every walk tile, row-major: the Chebyshev distance (walk tiles) to the
    /// nearest blocked tile, the map edge counting as blocked tiles just outside the grid
    /// (0 on a blocked tile, 1 along the edge). Exact: a breadth-first search seeded with
    /// every blocked tile at distance 0 (all seeds on one level, unit steps), then the
    /// distance to the edge, min(tx + 1, ty + 1, width − tx, height − ty), folded in.
    pub fn clearance(&self) -> Vec<u16> {
        let (w, h) = (self.width as i32, self.height as i32);
        let mut c = vec![u16::MAX; self.cells.len()];
        let mut queue = std::collections::VecDeque::new();
        for (i, &walkable) in self.cells.iter().enumerate() {
            if !walkable {
                c[i] = 0;
                queue.push_back(i as i32);
            }
        }
        while let Some(i) = queue.pop_front() {
            let (tx, ty) = (i % w, i / w);
            let next = c[i as usize] + 1;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (tx + dx, ty + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    if c[j] == u16::MAX {
                        c[j] = next;
                        queue.push_back(j as i32);
                    }
                }
            }
        }
        for ty in 0..h {
            for tx in 0..w {
                let edge = (tx + 1).min(ty + 1).min(w - tx).min(h - ty);
                let j = (ty * w + tx) as usize;
                c[j] = c[j].min(edge.clamp(0, u16::MAX as i32) as u16);
            }
        }
        c
    }

    /// The rows of `.`/`#`.
    pub fn to_rows(&self) -> Vec<String> {
        (0..self.height as usize)
            .map(|y| {
                self.cells[y * self.width as usize..(y + 1) * self.width as usize]
                    .iter()
                    .map(|&w| if w { '.' } else { '#' })
                    .collect()
            })
            .collect()
    }
}

#[derive(Serialize, Deserialize)]
struct WalkGridRepr {
    width: u32,
    height: u32,
    rows: Vec<String>,
}

impl Serialize for WalkGrid {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        WalkGridRepr {
            width: self.width,
            height: self.height,
            rows: self.to_rows(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for WalkGrid {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = WalkGridRepr::deserialize(d)?;
        let g = WalkGrid::from_rows(&r.rows).map_err(serde::de::Error::custom)?;
        if g.width != r.width || g.height != r.height {
            return Err(serde::de::Error::custom(format!(
                "walk grid declares {}×{} tiles but its rows are {}×{}",
                r.width, r.height, g.width, g.height
            )));
        }
        Ok(g)
    }
}

/// What every player knows of the map.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MapInfo {
    pub name: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Walkability at 8 px.
    pub walk: WalkGrid,
    /// Named regions.
    #[serde(default)]
    pub regions: Vec<Region>,
    /// Where units head for on their way to their goal regions: derived from the walk
    /// grid and the regions on first use, never serialised.
    #[serde(skip)]
    routes: RouteCache,
}

/// A map's [`GoalRoutes`] for each clearance 1..=`MAX_ROUTE_CLEARANCE`, each computed on
/// first use. Derived data, a function of the map's other fields: it compares equal
/// whatever it holds, and a clone starts empty (a clone is usually made to be changed;
/// share an `Arc<MapInfo>` to share the routes). Boxed: a map is in messages and trace
/// headers, which should not grow by the cache's size.
#[derive(Debug, Default)]
struct RouteCache(Box<[std::sync::OnceLock<GoalRoutes>; MAX_ROUTE_CLEARANCE as usize]>);

impl Clone for RouteCache {
    fn clone(&self) -> Self {
        RouteCache::default()
    }
}

impl PartialEq for RouteCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
impl Eq for RouteCache {}

impl MapInfo {
    /// An open map of `width × height` pixels (rounded up to whole walk tiles).
    pub fn open(name: &str, width: u32, height: u32) -> Self {
        let t = WALK_TILE as u32;
        MapInfo {
            name: name.to_string(),
            width,
            height,
            walk: WalkGrid::open(width.div_ceil(t), height.div_ceil(t)),
            regions: Vec::new(),
            routes: RouteCache::default(),
        }
    }

    /// A map of `width × height` pixels with walk grid `walk` and named `regions`.
    pub fn new(name: &str, width: u32, height: u32, walk: WalkGrid, regions: Vec<Region>) -> Self {
        MapInfo {
            name: name.to_string(),
            width,
            height,
            walk,
            regions,
            routes: RouteCache::default(),
        }
    }

    /// Offset (pixels) from `me`'s centre to where it heads for on its way to its
    /// player's goal region `p<k>_goal` ([`GoalRoutes::heading`]: along the walking route
    /// of a unit of its size, the goal's centre where it is in a straight walkable line);
    /// `None` when the map names no goal for its player. The routes are computed on the
    /// first call per clearance (see `RouteCache`): change `walk` or `regions` before it,
    /// or on a clone.
    pub fn goal_heading(&self, me: &super::UnitState) -> Option<(i32, i32)> {
        self.goal_routes(me).heading(me)
    }

    /// The goal routes for units of `me`'s size, computed on the first call per clearance.
    fn goal_routes(&self, me: &super::UnitState) -> &GoalRoutes {
        self.goal_routes_for(me.unit_type)
    }

    fn goal_routes_for(&self, t: super::UnitType) -> &GoalRoutes {
        let (need, slot) = self.route_slot(t);
        slot.get_or_init(|| GoalRoutes::of(self, need))
    }

    /// The clearance units of type `t` need and the cache slot of its routes.
    fn route_slot(&self, t: super::UnitType) -> (i32, &std::sync::OnceLock<GoalRoutes>) {
        let need = needed_clearance(t).clamp(1, MAX_ROUTE_CLEARANCE);
        (need, &self.routes.0[need as usize - 1])
    }

    /// Computes now the goal routes units of `types` will ask for, so that no decision
    /// pays for them: on a corridor map one clearance takes ~0.1 s, far over a frame
    /// (42 ms at Fastest). Runners call it before frame 0; later calls cost nothing.
    pub fn prepare_goal_routes(&self, types: impl IntoIterator<Item = super::UnitType>) {
        for t in types {
            self.goal_routes_for(t);
        }
    }

    /// Whether the goal routes of units of type `t` are computed (by
    /// [`MapInfo::prepare_goal_routes`] or a first use).
    pub fn goal_routes_ready(&self, t: super::UnitType) -> bool {
        self.route_slot(t).1.get().is_some()
    }

    /// The side `me`'s walking route to its player's goal region turns to next, or on the
    /// last straight the side of its last turn ([`super::Turn`]); `Straight` when
    /// the map names no goal for its player or the route has no turns. Computed with the
    /// routes ([`MapInfo::goal_heading`]).
    pub fn goal_turn(&self, me: &super::UnitState) -> super::Turn {
        self.goal_routes(me).turn(me)
    }

    /// A region by name.
    pub fn region(&self, name: &str) -> Option<&Region> {
        self.regions.iter().find(|r| r.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_is_sampled_every_half_walk_tile_with_both_ends() {
        let pts: Vec<_> = segment_samples((0, 0), (10, -3)).collect();
        assert_eq!(pts, [(0, 0), (5, -1), (10, -3)]);
        // Shorter than a half tile: the two ends; a point: itself twice.
        assert_eq!(
            segment_samples((1, 1), (2, 3)).collect::<Vec<_>>(),
            [(1, 1), (2, 3)]
        );
        assert_eq!(segment_samples((7, 7), (7, 7)).count(), 2);
        // A wall tile the line crosses between its ends is found.
        let mut g = WalkGrid::open(8, 8);
        g.set(3, 3, false);
        assert!(!g.segment_walkable((4, 28), (60, 28)));
        assert!(g.segment_walkable((4, 20), (60, 20)));
    }

    #[test]
    fn clearance_is_the_exact_chebyshev_distance_to_walls_and_edge() {
        // A pseudo-random grid (fixed LCG), checked against brute force; a wall next to
        // the edge is where a BFS seeded with walls (0) and edge tiles (1) together, that
        // keeps the first visit, can overstate the distance.
        let (w, h) = (23, 17);
        let mut g = WalkGrid::open(w, h);
        let mut x: u32 = 12345;
        for ty in 0..h as i32 {
            for tx in 0..w as i32 {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
                if (x >> 16) % 9 == 0 {
                    g.set(tx, ty, false);
                }
            }
        }
        g.set(1, 8, false);
        let c = g.clearance();
        for ty in 0..h as i32 {
            for tx in 0..w as i32 {
                let mut best = (tx + 1).min(ty + 1).min(w as i32 - tx).min(h as i32 - ty);
                for by in 0..h as i32 {
                    for bx in 0..w as i32 {
                        if !g.walkable(bx, by) {
                            best = best.min((bx - tx).abs().max((by - ty).abs()));
                        }
                    }
                }
                assert_eq!(
                    c[(ty * w as i32 + tx) as usize] as i32,
                    best,
                    "tile ({tx}, {ty})"
                );
            }
        }
        let open = WalkGrid::open(6, 4).clearance();
        assert_eq!(
            open,
            vec![
                1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 1, 1, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1
            ]
        );
    }

    #[test]
    fn walk_grid_round_trips_and_rejects_bad_rows() {
        let rows = vec!["..#".to_string(), "#..".to_string()];
        let g = WalkGrid::from_rows(&rows).unwrap();
        assert!(g.walkable(0, 0) && !g.walkable(2, 0) && !g.walkable(0, 1));
        assert!(!g.walkable(-1, 0) && !g.walkable(3, 0));
        assert!(g.walkable_px(15, 7) && !g.walkable_px(16, 0));
        let j = serde_json::to_string(&g).unwrap();
        assert_eq!(serde_json::from_str::<WalkGrid>(&j).unwrap(), g);
        let bad = r#"{"width":3,"height":1,"rows":["..x"]}"#;
        let e = serde_json::from_str::<WalkGrid>(bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("column 2"), "{e}");
        let short = r#"{"width":3,"height":2,"rows":["...", ".."]}"#;
        assert!(serde_json::from_str::<WalkGrid>(short).is_err());
    }
}
