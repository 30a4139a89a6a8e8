//! Walking routes to a goal region, at walk-tile resolution (8 px).
//!
//! * [`FlowField`] — the walking distance (octile steps) from every walk tile to a goal
//!   rectangle, for units that need a given clearance: what the expert follows between
//!   fights, so corridors are routed without a per-frame path search.
//! * [`GoalRoutes`] — per walk tile, the point a unit of a given size heads for on its way
//!   to its player's goal region `p<k>_goal`: the goal's centre when a straight line to it
//!   is walkable, else the last point of its flow path (at most [`HEADING_LOOKAHEAD`] px
//!   along it) up to which the path can be walked in a straight line. It is the enemy
//!   frame's axis while no enemy is in sight: along the corridor rather than through its
//!   walls, so that "forward" means the same on a mirrored map. The flow is the one the
//!   expert follows (the unit's [`needed_clearance`]), so the expert's walk on is sector 0.
//!   Computed once per map and clearance, on first use (`MapInfo::goal_heading`).
//! * [`Turn`] — per walk tile, the side the route turns to next (by more than
//!   [`TURN_DEGREES`] over [`TURN_CHORD`] px), or on the last straight, its last turn: the
//!   handedness that a mirrored map swaps and the `handed` frame (`qsr::frame`) undoes.

use super::{MapInfo, Rect, UnitState, UnitType, WALK_TILE, WalkGrid};
use std::collections::BinaryHeap;

/// Cost of an orthogonal / diagonal step in a flow field (octile distance, 1/10 tile).
const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;
/// Flow distance of a tile the goal cannot be reached from.
const UNREACHABLE: u32 = u32::MAX;
/// How far along the flow path (pixels) a goal heading looks for the point to head for.
pub const HEADING_LOOKAHEAD: i32 = 320;

/// A change of direction along a route of more than this many degrees is a turn.
pub const TURN_DEGREES: f64 = 50.0;
/// The chord (pixels along the flow path) over which a route's direction is measured for
/// its turns: longer than a pillar's detour, shorter than a corridor.
pub const TURN_CHORD: i32 = 160;
/// Most chords followed from a tile to find its next turn (6400 px of route).
const TURN_CHORDS: usize = 40;

/// Which way a walking route turns, as seen on screen (y down).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Turn {
    /// No turn: no route, or a route without turns (an open map).
    #[default]
    Straight,
    /// Clockwise on screen (east, then south).
    Right,
    /// Counter-clockwise on screen (east, then north).
    Left,
}

/// Most clearance (walk tiles) a goal route is computed for; bigger units use this one.
pub const MAX_ROUTE_CLEARANCE: i32 = 6;

/// The clearance (walk tiles) a unit whose box reaches `extent` px from its centre needs
/// on the tile under its centre so that the whole box stands on walkable tiles (the centre
/// can sit anywhere in its tile: up to 7 px towards the wall).
pub fn clearance_for_extent(extent: i32) -> i32 {
    (extent + WALK_TILE - 1) / WALK_TILE + 1
}

/// The clearance a unit of type `t` needs: its box's largest extent from its centre.
pub fn needed_clearance(t: UnitType) -> i32 {
    let d = t.data();
    clearance_for_extent(d.dim_left.max(d.dim_right).max(d.dim_up).max(d.dim_down))
}

/// Walking distance to a goal from every walk tile (1/10 tile units, octile steps).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FlowField {
    /// Width and height in walk tiles.
    w: i32,
    h: i32,
    dist: Vec<u32>,
}

impl FlowField {
    /// A field of `w × h` walk tiles from which nothing is reachable.
    pub fn unreachable(w: i32, h: i32) -> FlowField {
        FlowField {
            w,
            h,
            dist: vec![UNREACHABLE; (w * h).max(0) as usize],
        }
    }

    /// The field toward `goal` (pixels) over tiles whose `clearance` (walk tiles to the
    /// nearest wall, row-major `w × h`, `WalkGrid::clearance`) is at least `need`:
    /// Dijkstra with octile steps from every goal tile, no corner cutting past a wall.
    pub fn toward(clearance: &[u16], w: i32, h: i32, goal: &Rect, need: i32) -> FlowField {
        let mut f = FlowField::unreachable(w, h);
        let mut heap = BinaryHeap::new();
        let tiles = |lo: i32, hi: i32, max: i32| {
            (lo.div_euclid(WALK_TILE).max(0))..=(hi.div_euclid(WALK_TILE).min(max - 1))
        };
        for ty in tiles(goal.top, goal.bottom, h) {
            for tx in tiles(goal.left, goal.right, w) {
                let i = (ty * w + tx) as usize;
                if clearance[i] > 0 {
                    f.dist[i] = 0;
                    heap.push(std::cmp::Reverse((0u32, tx, ty)));
                }
            }
        }
        let open = |i: usize| clearance[i] as i32 >= need;
        f.spread(heap, open, |_| true);
        f
    }

    /// Gives every walkable tile still without a flow (too narrow for the field's units,
    /// e.g. beside a wall, where a unit's centre can still stand) the distance of walking
    /// from it into the field and on: Dijkstra seeded with the field, through walkable
    /// tiles, that never changes a tile that had a flow. Following the steepest descent
    /// from such a tile leads into the field.
    pub fn extend_to_walkable(&mut self, clearance: &[u16]) {
        let w = self.w;
        let mut heap = BinaryHeap::new();
        let mut fixed = vec![false; self.dist.len()];
        for (i, &d) in self.dist.iter().enumerate() {
            if d != UNREACHABLE {
                fixed[i] = true;
                heap.push(std::cmp::Reverse((d, i as i32 % w, i as i32 / w)));
            }
        }
        self.spread(heap, |i| clearance[i] > 0, |j| !fixed[j]);
    }

    /// Dijkstra from the tiles in `heap` (distance, tx, ty) with octile steps onto tiles
    /// that are `open` and `may_change`, no corner cutting past a tile that is not open.
    fn spread(
        &mut self,
        mut heap: BinaryHeap<std::cmp::Reverse<(u32, i32, i32)>>,
        open: impl Fn(usize) -> bool,
        may_change: impl Fn(usize) -> bool,
    ) {
        let (w, h) = (self.w, self.h);
        while let Some(std::cmp::Reverse((d, tx, ty))) = heap.pop() {
            if d > self.dist[(ty * w + tx) as usize] {
                continue;
            }
            for (dx, dy) in WalkGrid::NEIGHBOURS {
                let (nx, ny) = (tx + dx, ty + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let j = (ny * w + nx) as usize;
                if !may_change(j) || !open(j) {
                    continue;
                }
                let diagonal = dx != 0 && dy != 0;
                if diagonal && (!open((ty * w + nx) as usize) || !open((ny * w + tx) as usize)) {
                    continue;
                }
                let nd = d + if diagonal { DIAGONAL } else { STRAIGHT };
                if nd < self.dist[j] {
                    self.dist[j] = nd;
                    heap.push(std::cmp::Reverse((nd, nx, ny)));
                }
            }
        }
    }

    /// Walking distance to the goal from pixel (x, y), pixels; `None` if unreachable.
    pub fn distance_px(&self, x: i32, y: i32) -> Option<f64> {
        self.at(x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE))
            .map(|d| d as f64 * WALK_TILE as f64 / STRAIGHT as f64)
    }

    /// A point about `lookahead` px ahead along the field from (x, y) (the tile reached
    /// by following the steepest descent), pixels; `None` without a flow there.
    pub fn step(&self, x: i32, y: i32, lookahead: i32) -> Option<(i32, i32)> {
        let mut last = None;
        self.walk(x, y, lookahead, |tx, ty| {
            last = Some(tile_centre(tx, ty));
            true
        });
        last
    }

    /// Follows the steepest descent from the tile under (x, y) for at most `lookahead`
    /// px (one tile per step), calling `visit` on every tile from the first on until it
    /// returns false. Returns whether the first tile has a flow.
    fn walk(&self, x: i32, y: i32, lookahead: i32, mut visit: impl FnMut(i32, i32) -> bool) {
        let (mut tx, mut ty) = (x.div_euclid(WALK_TILE), y.div_euclid(WALK_TILE));
        let Some(mut d) = self.at(tx, ty) else {
            return;
        };
        if !visit(tx, ty) {
            return;
        }
        for _ in 0..(lookahead / WALK_TILE).max(1) {
            let mut best = None;
            for (dx, dy) in WalkGrid::NEIGHBOURS {
                if let Some(nd) = self.at(tx + dx, ty + dy)
                    && nd < d
                    && best.is_none_or(|(bd, _, _)| nd < bd)
                {
                    best = Some((nd, tx + dx, ty + dy));
                }
            }
            match best {
                Some((nd, nx, ny)) => (d, tx, ty) = (nd, nx, ny),
                None => return,
            }
            if !visit(tx, ty) {
                return;
            }
        }
    }

    fn at(&self, tx: i32, ty: i32) -> Option<u32> {
        if tx < 0 || ty < 0 || tx >= self.w || ty >= self.h {
            return None;
        }
        match self.dist[(ty * self.w + tx) as usize] {
            UNREACHABLE => None,
            d => Some(d),
        }
    }
}

/// The centre of walk tile (tx, ty), pixels.
fn tile_centre(tx: i32, ty: i32) -> (i32, i32) {
    (
        tx * WALK_TILE + WALK_TILE / 2,
        ty * WALK_TILE + WALK_TILE / 2,
    )
}

/// Where a unit needing a given clearance heads for on its way to its goal region, per
/// walk tile and player.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GoalRoutes {
    /// Width and height in walk tiles.
    w: i32,
    h: i32,
    /// One per player with a goal region.
    players: Vec<PlayerRoute>,
}

/// One player's way to its goal region.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
struct PlayerRoute {
    player: u8,
    /// The goal region's centre, pixels.
    goal: (i32, i32),
    /// Per walk tile (row-major) the point to head for, pixels; `None` where the goal
    /// cannot be walked to.
    heads: Vec<Option<(i32, i32)>>,
    /// Per walk tile (row-major) the side the route turns to next ([`Turn`]).
    turns: Vec<Turn>,
}

impl GoalRoutes {
    /// The routes of every player `map` names a goal region `p<k>_goal` for, for units
    /// needing `need` walk tiles of clearance ([`needed_clearance`]).
    pub fn of(map: &MapInfo, need: i32) -> GoalRoutes {
        let (w, h) = (map.walk.width as i32, map.walk.height as i32);
        if !map.regions.iter().any(|r| goal_player(&r.name).is_some()) {
            // No goal (a real StarCraft map through the bridge): nothing to compute.
            return GoalRoutes {
                w,
                h,
                players: Vec::new(),
            };
        }
        let clearance = map.walk.clearance();
        let players = map
            .regions
            .iter()
            .filter_map(|r| goal_player(&r.name).map(|p| (p, r)))
            .map(|(p, r)| {
                let mut flow = FlowField::toward(&clearance, w, h, &r.rect, need);
                flow.extend_to_walkable(&clearance);
                let centre = r.rect.centre();
                let heads = (0..h)
                    .flat_map(|ty| (0..w).map(move |tx| (tx, ty)))
                    .map(|(tx, ty)| heading_from(&map.walk, &flow, centre, tx, ty))
                    .collect();
                let turns = turns_along(&flow, w, h);
                PlayerRoute {
                    player: p,
                    goal: centre,
                    heads,
                    turns,
                }
            })
            .collect();
        GoalRoutes { w, h, players }
    }

    /// `me`'s player's route and the row-major index of `me`'s walk tile (`None` off the
    /// map); `None` when its player has no goal region.
    fn route_at(&self, me: &UnitState) -> Option<(&PlayerRoute, Option<usize>)> {
        let route = self.players.iter().find(|r| r.player == me.player)?;
        let (tx, ty) = (me.x.div_euclid(WALK_TILE), me.y.div_euclid(WALK_TILE));
        let inside = tx >= 0 && ty >= 0 && tx < self.w && ty < self.h;
        Some((route, inside.then(|| (ty * self.w + tx) as usize)))
    }

    /// Offset (pixels) from `me`'s centre to where it heads for on its way to its
    /// player's goal: the route's point for its tile, or the goal's centre where the goal
    /// cannot be walked to (or the point is its own centre); `None` without a goal region.
    pub fn heading(&self, me: &UnitState) -> Option<(i32, i32)> {
        let (route, tile) = self.route_at(me)?;
        let point = tile
            .and_then(|i| route.heads[i])
            .filter(|&p| p != (me.x, me.y))
            .unwrap_or(route.goal);
        Some((point.0 - me.x, point.1 - me.y))
    }

    /// The side `me`'s route to its player's goal turns to next (on its last straight,
    /// the side of its last turn); `Straight` without a goal, off the map, where the goal
    /// cannot be walked to, or on a route without turns.
    pub fn turn(&self, me: &UnitState) -> Turn {
        match self.route_at(me) {
            Some((route, Some(i))) => route.turns[i],
            _ => Turn::Straight,
        }
    }
}

/// Per walk tile the side the route turns to next: follow the flow path from the tile in
/// chords of [`TURN_CHORD`] px until a chord leaves the first chord's direction by more
/// than [`TURN_DEGREES`]; its side is the turn. Chords that long pass a pillar's detour
/// (a few tiles off the line) without a turn. A tile with no turn ahead (near the goal,
/// on the last straight) gets the turn nearest the goal by walking distance: the route's
/// last turn, so that on a snake of corridors the last corridor is as handed as the
/// others.
fn turns_along(flow: &FlowField, w: i32, h: i32) -> Vec<Turn> {
    let cos_turn = TURN_DEGREES.to_radians().cos();
    let next_turn = |tx: i32, ty: i32| -> Turn {
        let p0 = tile_centre(tx, ty);
        let Some(p1) = flow.step(p0.0, p0.1, TURN_CHORD) else {
            return Turn::Straight;
        };
        let d0 = ((p1.0 - p0.0) as f64, (p1.1 - p0.1) as f64);
        let n0 = d0.0.hypot(d0.1);
        if n0 < TURN_CHORD as f64 / 2.0 {
            // The goal is (almost) reached: no turn ahead.
            return Turn::Straight;
        }
        let mut at = p1;
        for _ in 0..TURN_CHORDS {
            let Some(next) = flow.step(at.0, at.1, TURN_CHORD) else {
                break;
            };
            let d = ((next.0 - at.0) as f64, (next.1 - at.1) as f64);
            let n = d.0.hypot(d.1);
            if n < TURN_CHORD as f64 / 2.0 {
                break;
            }
            if d0.0 * d.0 + d0.1 * d.1 < cos_turn * n0 * n {
                // y down: a positive cross product turns clockwise on screen.
                return if d0.0 * d.1 - d0.1 * d.0 > 0.0 {
                    Turn::Right
                } else {
                    Turn::Left
                };
            }
            at = next;
        }
        Turn::Straight
    };
    let mut turns: Vec<Turn> = (0..h)
        .flat_map(|ty| (0..w).map(move |tx| (tx, ty)))
        .map(|(tx, ty)| next_turn(tx, ty))
        .collect();
    let flow_at = |i: usize| flow.at(i as i32 % w, i as i32 / w);
    let last = (0..turns.len())
        .filter(|&i| turns[i] != Turn::Straight)
        .filter_map(|i| flow_at(i).map(|d| (d, i)))
        .min()
        .map(|(_, i)| turns[i]);
    if let Some(last) = last {
        // Where the goal can be walked to (a tile has a heading exactly where it has a flow).
        for (i, t) in turns.iter_mut().enumerate() {
            if *t == Turn::Straight && flow_at(i).is_some() {
                *t = last;
            }
        }
    }
    turns
}

/// The point to head for from walk tile (tx, ty) towards a goal centred at `goal`.
fn heading_from(
    walk: &WalkGrid,
    flow: &FlowField,
    goal: (i32, i32),
    tx: i32,
    ty: i32,
) -> Option<(i32, i32)> {
    let from = tile_centre(tx, ty);
    flow.at(tx, ty)?;
    if walk.segment_walkable(from, goal) {
        return Some(goal);
    }
    let mut last = from;
    flow.walk(from.0, from.1, HEADING_LOOKAHEAD, |x, y| {
        let p = tile_centre(x, y);
        let clear = walk.segment_walkable(from, p);
        if clear {
            last = p;
        }
        clear
    });
    Some(last)
}

/// The player whose goal region `name` is (`p<k>_goal`), if it is one.
pub fn goal_player(name: &str) -> Option<u8> {
    name.strip_prefix('p')?.strip_suffix("_goal")?.parse().ok()
}

/// 40 × 40 walk tiles (320 px) with a wall across rows 20–21 except a gap at tiles 30..35,
/// and a goal region for player 0 in the bottom-left corner (for tests).
#[cfg(test)]
pub(crate) fn wall_with_gap() -> MapInfo {
    let mut m = MapInfo::open("gap", 320, 320);
    for tx in 0..40 {
        if !(30..35).contains(&tx) {
            m.walk.set(tx, 20, false);
            m.walk.set(tx, 21, false);
        }
    }
    m.regions.push(super::Region {
        name: "p0_goal".into(),
        rect: Rect::new(16, 260, 60, 300),
    });
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{Region, UnitType};

    fn flow(m: &MapInfo, need: i32) -> FlowField {
        let (w, h) = (m.walk.width as i32, m.walk.height as i32);
        FlowField::toward(&m.walk.clearance(), w, h, &m.regions[0].rect, need)
    }

    #[test]
    fn flow_routes_through_the_gap() {
        let m = wall_with_gap();
        let f = flow(&m, 2);
        // Start top-left, goal bottom-left: the straight line is walled.
        let from = f.distance_px(24, 24).unwrap();
        // It goes round through x ≈ 260 px and back: far longer than the 250 px straight.
        assert!(from > 400.0, "flow distance {from}");
        // Following the flow from the start heads right, toward the gap.
        let (x, _) = f.step(24, 24, 64).unwrap();
        assert!(x > 60, "flow step x {x}");
        // A wall tile has no flow; a gap too narrow for a big unit is closed.
        assert!(f.distance_px(5 * 8, 20 * 8).is_none());
        assert!(flow(&m, 4).distance_px(24, 24).is_none());
    }

    #[test]
    fn a_goal_heading_follows_the_corridor_and_turns_with_a_mirrored_map() {
        let m = wall_with_gap();
        let routes = GoalRoutes::of(&m, needed_clearance(UnitType::ProtossDragoon));
        let me = UnitState::new(1, UnitType::ProtossDragoon, 0, 24, 24);
        // The goal is straight below, behind the wall: the heading points along the
        // corridor toward the gap (east), not at the goal's centre (south).
        let (dx, dy) = routes.heading(&me).unwrap();
        let (hx, hy) = (24 + dx, 24 + dy);
        assert!(
            hx > 120 && hy < 176,
            "heads for ({hx}, {hy}): the gap is at x 240..280"
        );
        assert!(m.walk.segment_walkable((24, 24), (hx, hy)));
        // Where the goal can be walked to in a straight line: its centre, exactly.
        let below = UnitState::new(2, UnitType::ProtossDragoon, 0, 200, 250);
        let (gx, gy) = m.regions[0].rect.centre();
        assert_eq!(routes.heading(&below), Some((gx - 200, gy - 250)));
        // Another player has no goal; on an open map every heading is the goal's centre.
        let theirs = UnitState::new(3, UnitType::ZergHydralisk, 1, 24, 24);
        assert_eq!(routes.heading(&theirs), None);
        let mut open = MapInfo::open("open", 320, 320);
        open.regions = m.regions.clone();
        assert_eq!(
            GoalRoutes::of(&open, 3).heading(&me),
            Some((gx - 24, gy - 24))
        );
        // Mirrored left-right (x -> 320 - x for tile centres; gap and goal too): the
        // heading is the mirror image, up to the path's tie-breaks (a tile or two).
        let mut mirror = MapInfo::open("mirror", 320, 320);
        for ty in 0..40 {
            for tx in 0..40 {
                mirror.walk.set(39 - tx, ty, m.walk.walkable(tx, ty));
            }
        }
        mirror.regions.push(Region {
            name: "p0_goal".into(),
            rect: Rect::new(320 - 60, 260, 320 - 16, 300),
        });
        let me_m = UnitState::new(1, UnitType::ProtossDragoon, 0, 320 - 24, 24);
        let (mx, my) = GoalRoutes::of(&mirror, 3).heading(&me_m).unwrap();
        assert!(
            (mx + dx).abs() <= 16 && (my - dy).abs() <= 16,
            "mirrored ({mx}, {my}) against ({dx}, {dy})"
        );
        // The route east to the gap, then down and back west, turns right (clockwise on
        // screen); on the mirror image it turns left. Below the wall, with the goal in a
        // straight line, the last turn holds; an open map's route has none.
        assert_eq!(routes.turn(&me), Turn::Right);
        assert_eq!(routes.turn(&below), Turn::Right);
        let mirrored = GoalRoutes::of(&mirror, 3);
        assert_eq!(mirrored.turn(&me_m), Turn::Left);
        let below_m = UnitState::new(2, UnitType::ProtossDragoon, 0, 320 - 200, 250);
        assert_eq!(mirrored.turn(&below_m), Turn::Left);
        assert_eq!(GoalRoutes::of(&open, 3).turn(&me), Turn::Straight);
        assert_eq!(routes.turn(&theirs), Turn::Straight, "no goal of its own");
    }

    #[test]
    fn a_unit_beside_a_wall_heads_into_the_open_and_on() {
        let m = wall_with_gap();
        assert_eq!(needed_clearance(UnitType::ProtossDragoon), 3);
        let (w, h) = (m.walk.width as i32, m.walk.height as i32);
        let clearance = m.walk.clearance();
        let mut f = FlowField::toward(&clearance, w, h, &m.regions[0].rect, 3);
        // Right above the wall (clearance 1) a Dragoon-sized flow has no distance ...
        assert!(f.distance_px(100, 155).is_none());
        let open = f.distance_px(100, 140).unwrap();
        // ... until it is extended: at most the walk up into the field and on (it may be
        // less, along the wall), and the tiles that had a flow keep theirs.
        f.extend_to_walkable(&clearance);
        let beside = f.distance_px(100, 155).unwrap();
        assert!(beside <= open + 16.0, "{beside} against {open}");
        assert_eq!(f.distance_px(100, 140), Some(open));
        assert!(
            f.distance_px(100, 165).is_none(),
            "a wall tile stays without"
        );
        // Its heading goes toward the gap too.
        let me = UnitState::new(1, UnitType::ProtossDragoon, 0, 100, 155);
        let (dx, _) = GoalRoutes::of(&m, 3).heading(&me).unwrap();
        assert!(dx > 60, "heading dx {dx}");
    }

    #[test]
    fn goal_regions_are_named_per_player() {
        assert_eq!(goal_player("p0_goal"), Some(0));
        assert_eq!(goal_player("p12_goal"), Some(12));
        assert_eq!(goal_player("p0_goals"), None);
        assert_eq!(goal_player("goal"), None);
        assert_eq!(goal_player("px_goal"), None);
    }
}
