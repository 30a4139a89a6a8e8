//! Pathing on the 8 px walk grid: clearance per walk tile (so a unit's box fits), a fast
//! straight-line test, A* with octile costs, and line-of-sight string pulling.
//!
//! Simplification of BW (which paths on regions and a 32 px grid, then lets units push
//! each other): paths here ignore other units; collisions are resolved while moving.

use crate::game::{MapInfo, UnitTypeData, WALK_TILE, WalkGrid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::OnceLock;

/// Landmarks per clearance class for the ALT heuristic.
const LANDMARKS: usize = 4;
/// Clearance classes with landmark fields (needs 1..=8).
const LANDMARK_CLASSES: usize = 8;

/// The static walkability of a map, prepared for pathing queries.
#[derive(Clone, Debug)]
pub struct Terrain {
    /// Width and height in walk tiles.
    pub width: i32,
    pub height: i32,
    /// Chebyshev distance in walk tiles from each tile to the nearest blocked tile or the
    /// map edge (0 on a blocked tile, 1 next to one).
    clearance: Vec<u8>,
    /// Summed-area table of blocked tiles, (width + 1) × (height + 1).
    blocked_sum: Vec<u32>,
    /// Whether any tile is blocked at all (an open arena skips every line test).
    any_blocked: bool,
    /// Per clearance class, exact path costs from a few far-apart landmark tiles (built
    /// on first use, shared by every episode of a scenario). They give A* the ALT
    /// heuristic |d(L, goal) − d(L, n)|, which sees through walls where octile distance
    /// does not (the snake of corridors).
    landmarks: [OnceLock<Vec<Vec<u32>>>; LANDMARK_CLASSES],
}

/// The clearance (in walk tiles, see [`Terrain`]) a unit type needs on every tile its
/// centre passes, so that its box fits wherever its centre is inside the tile.
pub fn clearance_needed(d: &UnitTypeData) -> u8 {
    let t = WALK_TILE;
    let left = (d.dim_left + t - 1) / t;
    let up = (d.dim_up + t - 1) / t;
    let right = (t - 1 + d.dim_right) / t;
    let down = (t - 1 + d.dim_down) / t;
    (left.max(up).max(right).max(down) + 1).clamp(1, 255) as u8
}

impl Terrain {
    pub fn new(map: &MapInfo) -> Terrain {
        let (w, h) = (map.walk.width as i32, map.walk.height as i32);
        // Chebyshev distance to the nearest blocked tile or the edge (shared with the
        // expert's terrain analysis), saturated at 255 walk tiles.
        let clearance: Vec<u8> = map
            .walk
            .clearance()
            .iter()
            .map(|&c| c.min(u8::MAX as u16) as u8)
            .collect();
        let any_blocked = clearance.contains(&0);
        let mut blocked_sum = vec![0u32; ((w + 1) * (h + 1)) as usize];
        for ty in 0..h {
            for tx in 0..w {
                let b = u32::from(!map.walk.walkable(tx, ty));
                let at = |x: i32, y: i32| ((y * (w + 1)) + x) as usize;
                blocked_sum[at(tx + 1, ty + 1)] =
                    b + blocked_sum[at(tx, ty + 1)] + blocked_sum[at(tx + 1, ty)]
                        - blocked_sum[at(tx, ty)];
            }
        }
        Terrain {
            width: w,
            height: h,
            clearance,
            blocked_sum,
            any_blocked,
            landmarks: Default::default(),
        }
    }

    /// Path costs (10 per straight, 14 per diagonal tile step, no corner cutting) from
    /// tile `src` to every tile for clearance `need`; `u32::MAX` where unreachable.
    pub fn distance_field(&self, src: (i32, i32), need: u8) -> Vec<u32> {
        let w = self.width;
        let mut dist = vec![u32::MAX; (w * self.height) as usize];
        if !self.passable(src.0, src.1, need) {
            return dist;
        }
        let mut heap = BinaryHeap::new();
        let s = (src.1 * w + src.0) as usize;
        dist[s] = 0;
        heap.push(Reverse((0u32, s as u32)));
        while let Some(Reverse((d, cur))) = heap.pop() {
            if d > dist[cur as usize] {
                continue;
            }
            let (cx, cy) = ((cur as i32) % w, (cur as i32) / w);
            for (dx, dy) in WalkGrid::NEIGHBOURS {
                let (nx, ny) = (cx + dx, cy + dy);
                if !self.step_ok(cx, cy, dx, dy, need) {
                    continue;
                }
                let ni = (ny * w + nx) as usize;
                let nd = d + if dx != 0 && dy != 0 { 14 } else { 10 };
                if nd < dist[ni] {
                    dist[ni] = nd;
                    heap.push(Reverse((nd, ni as u32)));
                }
            }
        }
        dist
    }

    /// Whether a unit needing `need` may step from tile (x, y) by (dx, dy).
    fn step_ok(&self, x: i32, y: i32, dx: i32, dy: i32, need: u8) -> bool {
        self.passable(x + dx, y + dy, need)
            && (dx == 0
                || dy == 0
                || (self.passable(x + dx, y, need) && self.passable(x, y + dy, need)))
    }

    /// The landmark fields of clearance class `need` (none on open maps or for very
    /// large units).
    fn landmark_fields(&self, need: u8) -> &[Vec<u32>] {
        if !self.any_blocked || need == 0 || need as usize > LANDMARK_CLASSES {
            return &[];
        }
        self.landmarks[need as usize - 1].get_or_init(|| {
            let n = (self.width * self.height) as usize;
            let Some(first) =
                (0..n).find(|&i| self.passable(i as i32 % self.width, i as i32 / self.width, need))
            else {
                return Vec::new();
            };
            let tile = |i: usize| (i as i32 % self.width, i as i32 / self.width);
            // Farthest-point selection: each landmark is the tile farthest (by path) from
            // the ones chosen so far.
            let mut nearest = self.distance_field(tile(first), need);
            let mut fields = Vec::new();
            for _ in 0..LANDMARKS {
                let far = (0..n)
                    .filter(|&i| nearest[i] != u32::MAX)
                    .max_by_key(|&i| (nearest[i], std::cmp::Reverse(i)));
                let Some(far) = far else { break };
                if !fields.is_empty() && nearest[far] == 0 {
                    break;
                }
                let f = self.distance_field(tile(far), need);
                for (m, &d) in nearest.iter_mut().zip(&f) {
                    if fields.is_empty() {
                        *m = d;
                    } else {
                        *m = (*m).min(d);
                    }
                }
                fields.push(f);
            }
            fields
        })
    }

    /// Clearance of walk tile (tx, ty); 0 outside the map.
    pub fn clearance(&self, tx: i32, ty: i32) -> u8 {
        if tx < 0 || ty < 0 || tx >= self.width || ty >= self.height {
            0
        } else {
            self.clearance[(ty * self.width + tx) as usize]
        }
    }

    /// Whether a unit needing clearance `need` may stand with its centre on tile (tx, ty).
    pub fn passable(&self, tx: i32, ty: i32, need: u8) -> bool {
        self.clearance(tx, ty) >= need
    }

    /// Blocked tiles in the tile rectangle [x0, x1] × [y0, y1] (clipped to the map).
    fn blocked_in(&self, x0: i32, y0: i32, x1: i32, y1: i32) -> u32 {
        let (x0, y0) = (x0.max(0), y0.max(0));
        let (x1, y1) = (x1.min(self.width - 1), y1.min(self.height - 1));
        if x0 > x1 || y0 > y1 {
            return 0;
        }
        let at = |x: i32, y: i32| self.blocked_sum[(y * (self.width + 1) + x) as usize];
        at(x1 + 1, y1 + 1) + at(x0, y0) - at(x0, y1 + 1) - at(x1 + 1, y0)
    }

    /// Whether a unit needing clearance `need` can walk the straight segment between two
    /// pixel points. O(1) when no blocked tile lies near the segment (summed-area test),
    /// otherwise samples the segment every 4 px.
    pub fn segment_clear(&self, x0: i32, y0: i32, x1: i32, y1: i32, need: u8) -> bool {
        let t = WALK_TILE;
        let (tx0, ty0, tx1, ty1) = (
            x0.div_euclid(t),
            y0.div_euclid(t),
            x1.div_euclid(t),
            y1.div_euclid(t),
        );
        let r = need as i32; // tiles within r of the path must be free (edge counts as blocked)
        let (lx, hx) = (tx0.min(tx1) - r, tx0.max(tx1) + r);
        let (ly, hy) = (ty0.min(ty1) - r, ty0.max(ty1) + r);
        let inside = lx >= 0 && ly >= 0 && hx < self.width && hy < self.height;
        if inside && (!self.any_blocked || self.blocked_in(lx, ly, hx, hy) == 0) {
            return true;
        }
        let (dx, dy) = (x1 - x0, y1 - y0);
        let steps = (dx.abs().max(dy.abs()) / 4).max(1);
        (0..=steps).all(|s| {
            let x = x0 + dx * s / steps;
            let y = y0 + dy * s / steps;
            self.passable(x.div_euclid(t), y.div_euclid(t), need)
        })
    }

    /// The passable tile nearest to (tx, ty) for clearance `need`, searching rings up to
    /// `max_radius` tiles; None if there is none.
    pub fn nearest_passable(
        &self,
        tx: i32,
        ty: i32,
        need: u8,
        max_radius: i32,
    ) -> Option<(i32, i32)> {
        if self.passable(tx, ty, need) {
            return Some((tx, ty));
        }
        for r in 1..=max_radius {
            let mut best: Option<(i32, i32, i32)> = None;
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx.abs() != r && dy.abs() != r {
                        continue;
                    }
                    if self.passable(tx + dx, ty + dy, need) {
                        let d = dx * dx + dy * dy;
                        if best.is_none_or(|b| d < b.2) {
                            best = Some((tx + dx, ty + dy, d));
                        }
                    }
                }
            }
            if let Some((x, y, _)) = best {
                return Some((x, y));
            }
        }
        None
    }
}

/// Reusable A* buffers (sized once per map, so planning does not allocate per call
/// beyond the path it returns into).
#[derive(Default, Debug, Clone)]
pub struct PathScratch {
    g: Vec<u32>,
    parent: Vec<u32>,
    stamp: Vec<u32>,
    closed: Vec<u32>,
    generation: u32,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    tiles: Vec<u32>,
    /// A* searches run (for statistics and tests).
    pub searches: u64,
    /// Tiles expanded by those searches.
    pub expanded: u64,
}

fn octile(ax: i32, ay: i32, bx: i32, by: i32) -> u32 {
    let (dx, dy) = ((ax - bx).unsigned_abs(), (ay - by).unsigned_abs());
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    10 * hi + 4 * lo
}

/// Plans a path for a unit needing clearance `need` from pixel `from` to pixel `to` and
/// writes its waypoints (pixels, the last one `to`, or the reachable tile nearest `to`)
/// into `out`. The straight line is used when clear; otherwise A* on walk tiles, then
/// string pulling keeps only the waypoints the unit cannot see past. Returns false when
/// no tile toward the goal is reachable (out is then empty).
pub fn plan(
    terrain: &Terrain,
    scratch: &mut PathScratch,
    from: (i32, i32),
    to: (i32, i32),
    need: u8,
    out: &mut Vec<(i32, i32)>,
) -> bool {
    out.clear();
    if terrain.segment_clear(from.0, from.1, to.0, to.1, need) {
        out.push(to);
        return true;
    }
    let t = WALK_TILE;
    let (w, h) = (terrain.width, terrain.height);
    let n = (w * h) as usize;
    if scratch.g.len() != n {
        scratch.g = vec![0; n];
        scratch.parent = vec![0; n];
        scratch.stamp = vec![0; n];
        scratch.closed = vec![0; n];
        scratch.generation = 0;
    }
    scratch.generation = scratch.generation.wrapping_add(1);
    if scratch.generation == 0 {
        scratch.stamp.iter_mut().for_each(|s| *s = 0);
        scratch.closed.iter_mut().for_each(|s| *s = 0);
        scratch.generation = 1;
    }
    scratch.searches += 1;
    let gen_ = scratch.generation;
    let Some(start) = terrain.nearest_passable(from.0.div_euclid(t), from.1.div_euclid(t), need, 4)
    else {
        return false;
    };
    let goal_raw = (to.0.div_euclid(t), to.1.div_euclid(t));
    let goal = terrain
        .nearest_passable(goal_raw.0, goal_raw.1, need, 8)
        .unwrap_or(goal_raw);
    let idx = |x: i32, y: i32| (y * w + x) as u32;
    let fields = terrain.landmark_fields(need);
    let gi = idx(goal.0, goal.1) as usize;
    // Heuristic: the larger of octile distance and the landmark (ALT) bound; both are
    // consistent, so A* stays optimal.
    let h = |x: i32, y: i32| {
        let mut best = octile(x, y, goal.0, goal.1);
        let i = idx(x, y) as usize;
        for f in fields {
            let (a, b) = (f[i], f[gi]);
            if a != u32::MAX && b != u32::MAX {
                best = best.max(a.abs_diff(b));
            }
        }
        best
    };
    let s = idx(start.0, start.1);
    scratch.heap.clear();
    scratch.g[s as usize] = 0;
    scratch.stamp[s as usize] = gen_;
    scratch.parent[s as usize] = s;
    scratch.heap.push(Reverse((h(start.0, start.1), s)));
    let mut best = (h(start.0, start.1), s);
    let mut reached = None;
    while let Some(Reverse((_, cur))) = scratch.heap.pop() {
        let ci = cur as usize;
        if scratch.closed[ci] == gen_ {
            continue;
        }
        scratch.closed[ci] = gen_;
        scratch.expanded += 1;
        let (cx, cy) = ((cur as i32) % w, (cur as i32) / w);
        if (cx, cy) == goal {
            reached = Some(cur);
            break;
        }
        let hcur = h(cx, cy);
        if hcur < best.0 {
            best = (hcur, cur);
        }
        let gc = scratch.g[ci];
        for (dx, dy) in WalkGrid::NEIGHBOURS {
            let (nx, ny) = (cx + dx, cy + dy);
            if !terrain.passable(nx, ny, need) {
                continue;
            }
            if dx != 0
                && dy != 0
                && !(terrain.passable(cx + dx, cy, need) && terrain.passable(cx, cy + dy, need))
            {
                continue; // no corner cutting
            }
            let ni = idx(nx, ny) as usize;
            let ng = gc + if dx != 0 && dy != 0 { 14 } else { 10 };
            if scratch.stamp[ni] != gen_ || ng < scratch.g[ni] {
                scratch.stamp[ni] = gen_;
                scratch.g[ni] = ng;
                scratch.parent[ni] = cur;
                scratch.heap.push(Reverse((ng + h(nx, ny), ni as u32)));
            }
        }
    }
    let end = reached.unwrap_or(best.1);
    if end == s && reached.is_none() {
        return false;
    }
    // Walk back to the start.
    scratch.tiles.clear();
    let mut c = end;
    loop {
        scratch.tiles.push(c);
        let p = scratch.parent[c as usize];
        if p == c {
            break;
        }
        c = p;
    }
    scratch.tiles.reverse();
    let centre = |i: u32| (((i as i32) % w) * t + t / 2, ((i as i32) / w) * t + t / 2);
    let last = if reached.is_some() && goal == goal_raw {
        to
    } else {
        centre(end)
    };
    // String pulling: from the current anchor, jump to a far waypoint in sight, found by
    // galloping (1, 2, 4, … tiles ahead) and then bisecting between the last waypoint in
    // sight and the first one out of sight: O(log n) line tests per waypoint kept.
    // A unit that starts squeezed against a wall (its own tile lacks the clearance) may
    // leave along any line that gets no tighter than where it stands.
    let mut anchor = from;
    let mut anchor_need = need
        .min(terrain.clearance(from.0.div_euclid(t), from.1.div_euclid(t)))
        .max(1);
    let k = scratch.tiles.len();
    let tiles = &scratch.tiles;
    let point = |j: usize| {
        if j == k - 1 { last } else { centre(tiles[j]) }
    };
    let mut i = 0;
    while i < k {
        let visible = |j: usize, a: (i32, i32), n: u8| {
            let p = point(j);
            terrain.segment_clear(a.0, a.1, p.0, p.1, n)
        };
        // `lo` is in sight (the next tile always counts as such), `hi` is not.
        let mut lo = i;
        let mut hi = None;
        let mut step = 1;
        while lo + 1 < k {
            let j = (lo + step).min(k - 1);
            if visible(j, anchor, anchor_need) {
                lo = j;
                step *= 2;
            } else {
                hi = Some(j);
                break;
            }
        }
        if let Some(mut h) = hi {
            while h - lo > 1 {
                let m = (lo + h) / 2;
                if visible(m, anchor, anchor_need) {
                    lo = m;
                } else {
                    h = m;
                }
            }
        }
        anchor_need = need;
        let p = point(lo);
        out.push(p);
        anchor = p;
        i = lo + 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, UnitType};

    /// A 400 × 240 px map with a wall at x 192..207 across all rows but a gap at y 96..143.
    fn wall_with_gap() -> MapInfo {
        let mut m = MapInfo::open("t", 400, 240);
        for ty in 0..30 {
            if !(12..18).contains(&ty) {
                m.walk.set(24, ty, false);
                m.walk.set(25, ty, false);
            }
        }
        m
    }

    #[test]
    fn clearance_of_common_units() {
        assert_eq!(clearance_needed(UnitType::ProtossDragoon.data()), 3);
        assert_eq!(clearance_needed(UnitType::ZergZergling.data()), 3);
        let m = wall_with_gap();
        let t = Terrain::new(&m);
        assert_eq!(t.clearance(24, 0), 0);
        assert_eq!(t.clearance(23, 5), 1);
        assert_eq!(t.clearance(20, 5), 4); // 4 tiles from the wall, 6 from the top edge
        assert_eq!(t.clearance(10, 15), 11);
    }

    #[test]
    fn routes_through_the_gap() {
        let m = wall_with_gap();
        let t = Terrain::new(&m);
        let need = clearance_needed(UnitType::ProtossDragoon.data());
        let mut s = PathScratch::default();
        let mut out = Vec::new();
        assert!(!t.segment_clear(100, 30, 300, 30, need));
        assert!(plan(&t, &mut s, (100, 30), (300, 30), need, &mut out));
        assert_eq!(*out.last().unwrap(), (300, 30));
        assert!(out.len() >= 2 && out.len() <= 4, "{out:?}");
        // Every leg is walkable and one waypoint lies in the gap.
        let mut a = (100, 30);
        for &p in &out {
            assert!(t.segment_clear(a.0, a.1, p.0, p.1, need), "{a:?} → {p:?}");
            a = p;
        }
        // The leg that crosses the wall's x = 200 does so inside the gap.
        let mut a = (100, 30);
        let mut crossed = false;
        for &p in &out {
            if a.0 < 200 && p.0 >= 200 {
                let y = a.1 + (p.1 - a.1) * (200 - a.0) / (p.0 - a.0);
                assert!((96..=143).contains(&y), "crosses at y = {y}: {out:?}");
                crossed = true;
            }
            a = p;
        }
        assert!(crossed, "{out:?}");
        // A clear line needs no search.
        let before = s.searches;
        assert!(plan(&t, &mut s, (100, 30), (150, 200), need, &mut out));
        assert_eq!((out.as_slice(), s.searches), (&[(150, 200)][..], before));
    }

    #[test]
    fn distance_fields_and_landmarks_are_exact_path_costs() {
        let m = wall_with_gap();
        let t = Terrain::new(&m);
        let f = t.distance_field((10, 15), 3);
        let at = |x: i32, y: i32| f[(y * t.width + x) as usize];
        assert_eq!(at(40, 15), 300, "straight through the gap");
        assert_eq!(at(24, 5), u32::MAX, "wall tiles are unreachable");
        // Around the wall from the top-left to the top-right: down to the gap and back up.
        assert!(at(40, 4) > 10 * 30 + 4 * 10, "{}", at(40, 4));
        let lm = t.landmark_fields(3);
        assert_eq!(lm.len(), LANDMARKS);
        // The ALT bound never exceeds the true cost (admissible).
        for l in lm {
            for (i, &d) in f.iter().enumerate() {
                if d != u32::MAX && l[i] != u32::MAX {
                    let s = (15 * t.width + 10) as usize;
                    assert!(l[i].abs_diff(l[s]) <= d);
                }
            }
        }
        assert!(t.landmark_fields(3).len() == LANDMARKS); // built once, cached
        assert!(
            Terrain::new(&MapInfo::open("o", 100, 100))
                .landmark_fields(3)
                .is_empty()
        );
    }

    #[test]
    fn closed_wall_gives_the_nearest_reachable_point() {
        let mut m = MapInfo::open("t", 400, 240);
        for ty in 0..30 {
            m.walk.set(24, ty, false);
        }
        let t = Terrain::new(&m);
        let mut s = PathScratch::default();
        let mut out = Vec::new();
        assert!(plan(&t, &mut s, (100, 120), (300, 120), 3, &mut out));
        let p = *out.last().unwrap();
        assert!(p.0 < 192 && p.0 > 150, "{out:?}");
    }
}
