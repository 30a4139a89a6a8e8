//! `expert`: the thesis's benchmark agent, a hit-and-run tactic after Young (2015).
//!
//! Every frame, for each of our units: sample a cloud of candidate points around it (a
//! deterministic double ring, rotated by a seeded random offset, plus seeded random
//! points), score each point's danger from the reach of the visible enemies (weapon
//! range plus the distance they close meanwhile, between unit boxes), its crowding by
//! friends, its distance to walls and, on maps with a goal, the walking distance left;
//! if the unit stands where it is safe enough to fire and its weapon is ready, attack
//! (in range: lowest health first, then nearest); otherwise move to the best point.
//! Per type: the Vulture fires on the move and keeps a smooth path; the Dragoon must
//! stop to fire, so a shot once started is never cancelled, and a hurt Dragoon is pulled
//! back while a healthier friend takes the fire.

mod profile;
mod targeting;
mod terrain;
mod threat;

#[cfg(test)]
pub(crate) mod test_util;

pub use profile::Profile;
pub use terrain::Terrain;
pub use threat::Threat;

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation, Order, Rect, UnitId, UnitState, UnitType, box_distance};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

/// Directions of each ring of candidate points.
const RING_POINTS: usize = 16;
/// Extra random candidate points per unit and frame.
const CLOUD_POINTS: usize = 8;
/// Frames to wait for a started attack to fire before deciding again.
const SHOT_TIMEOUT: u32 = 24;
/// A move order is not re-issued unless its point moves by more than this, pixels, or
/// this many frames passed.
const MOVE_SLACK: i32 = 20;
const MOVE_REFRESH: u32 = 6;
/// Softness of the danger edge, pixels.
const DANGER_SOFT: f64 = 16.0;

/// What the expert remembers about one of its units between frames.
#[derive(Clone, Copy, Debug, Default)]
struct Memory {
    id: UnitId,
    /// Frame and target of an attack given with a ready weapon that has not fired yet.
    shot: Option<(u32, UnitId)>,
    /// The last move point and when it was given.
    last_move: Option<(i32, i32, u32)>,
    /// Direction of travel (unit vector), kept when the unit is slowed down.
    heading: (f64, f64),
}

/// The hit-and-run expert.
pub struct Expert {
    rng: Pcg32,
    terrain: Terrain,
    /// The region we route toward, if the map has one.
    goal: Option<Rect>,
    /// Clearance (walk tiles) the flow field was computed for; 0 = not yet.
    flow_need: i32,
    /// Centre of the open space (the walkable tile farthest from walls), pixels.
    centre: (i32, i32),
    /// Where we started and where an enemy was last seen, pixels.
    start: Option<(i32, i32)>,
    last_seen: Option<(i32, i32)>,
    memory: Vec<Memory>,
    threats: Vec<Threat>,
    pending: Vec<(UnitId, i32)>,
}

impl Default for Expert {
    fn default() -> Self {
        Self::new()
    }
}

impl Expert {
    pub fn new() -> Self {
        Expert {
            rng: Pcg32::seed_from_u64(0),
            terrain: Terrain::default(),
            goal: None,
            flow_need: 0,
            centre: (0, 0),
            start: None,
            last_seen: None,
            memory: Vec::new(),
            threats: Vec::new(),
            pending: Vec::new(),
        }
    }

    fn memory_index(&mut self, id: UnitId) -> usize {
        match self.memory.binary_search_by_key(&id, |m| m.id) {
            Ok(i) => i,
            Err(i) => {
                self.memory.insert(
                    i,
                    Memory {
                        id,
                        ..Memory::default()
                    },
                );
                i
            }
        }
    }

    /// Decides for one unit; pushes at most one command.
    fn decide(&mut self, u: &UnitState, obs: &Observation, out: &mut Vec<Command>) {
        let mi = self.memory_index(u.id);
        let speed = (u.vx * u.vx + u.vy * u.vy).sqrt();
        if speed > 0.5 {
            self.memory[mi].heading = (u.vx / speed, u.vy / speed);
        }
        // Never cancel a shot in progress (a new order inside the attack animation
        // cancels it).
        if u.attacking {
            return;
        }
        let d = u.unit_type.data();
        let Some(weapon) = d.weapon else {
            self.reposition(u, obs, mi, None, 1.0, out);
            return;
        };
        let prof = Profile::of(u.unit_type);

        // A shot was ordered with a ready weapon and has not fired yet: let it play out
        // while its target is still in reach.
        if let Some((f, t)) = self.memory[mi].shot {
            let target = obs.enemy(t);
            let fired = u.cooldown > 0;
            let in_reach =
                target.is_some_and(|e| box_distance(&u.bbox(), &e.bbox()) <= weapon.max_range + 8);
            if fired || !in_reach || obs.frame.saturating_sub(f) > SHOT_TIMEOUT {
                self.memory[mi].shot = None;
            } else if u.order == Order::AttackUnit && u.order_target == Some(t) {
                return;
            }
        }

        self.threats.clear();
        self.threats.extend(
            obs.enemies
                .iter()
                .filter(|e| e.visible)
                .filter_map(|e| Threat::new(e, u.unit_type)),
        );

        if obs.enemies.is_empty() {
            self.advance(u, obs, mi, out);
            return;
        }

        let ready = u.cooldown == 0;
        let hurt = u.health_fraction() < prof.pull_back_health && self.healthier_friend(u, obs);
        // Who could hit us while we stand and fire: melee enemies we outrange must not
        // get close at all; ranged ones we trade shots with unless we are hurt.
        let (mut melee, mut ranged) = (0, 0);
        for th in &self.threats {
            let gap = th.gap(u.unit_type, u.x, u.y);
            if th.reaches(gap, prof.exposure) {
                if th.outranged_by(weapon.max_range) {
                    melee += 1;
                } else {
                    ranged += 1;
                }
            }
        }
        let safe_to_fire = melee == 0 && !(hurt && ranged > 0);

        if ready && safe_to_fire {
            targeting::pending_damage(obs, &mut self.pending);
            if let Some(t) = targeting::best_in_range(u, &obs.enemies, &self.pending) {
                let t = t.id;
                self.memory[mi].shot = Some((obs.frame, t));
                if !(u.order == Order::AttackUnit && u.order_target == Some(t)) {
                    out.push(Command::Attack {
                        unit: u.id,
                        target: t,
                    });
                }
                return;
            }
            // Nothing in range: units that must stop to fire walk up with an attack order
            // (they fire as soon as they are in range); units that fire on the move steer
            // toward firing distance instead.
            if !prof.fires_on_move && !hurt {
                if let Some(t) = targeting::nearest(u, &obs.enemies) {
                    let t = t.id;
                    if !(u.order == Order::AttackUnit && u.order_target == Some(t)) {
                        out.push(Command::Attack {
                            unit: u.id,
                            target: t,
                        });
                    }
                    return;
                }
            }
        }
        // Hit-and-run: move to the best point. Near the end of the cooldown the unit is
        // drawn back toward firing distance of the nearest enemy.
        let cd = weapon.cooldown.max(1) as f64;
        let engage = if hurt {
            0.0
        } else {
            (1.0 - u.cooldown as f64 / cd).clamp(0.0, 1.0)
        };
        let target = targeting::nearest(u, &obs.enemies).map(|e| (e.bbox(), weapon.max_range));
        self.reposition(u, obs, mi, target, engage, out);
    }

    /// Whether a friend with more health left is near enough to take the enemy's fire.
    fn healthier_friend(&self, u: &UnitState, obs: &Observation) -> bool {
        obs.own.iter().any(|f| {
            f.id != u.id
                && f.unit_type.data().weapon.is_some()
                && f.health_fraction() > u.health_fraction() + 0.15
                && (f.x - u.x).abs() + (f.y - u.y).abs() < 640
        })
    }

    /// No enemy in sight: follow the flow field to the goal, or head for the last place
    /// an enemy was seen, or the open centre of the map, or its far side.
    fn advance(&mut self, u: &UnitState, obs: &Observation, mi: usize, out: &mut Vec<Command>) {
        let need = Terrain::needed_clearance(extent(u.unit_type));
        let point = if self.goal.is_some() {
            self.ensure_flow(need);
            self.terrain.flow_step(u.x, u.y, 96)
        } else {
            None
        };
        let point = point.or(self.last_seen).unwrap_or_else(|| {
            let (cx, cy) = self.centre;
            let near_centre = (u.x - cx).abs() + (u.y - cy).abs() < 64;
            match self.start {
                // Past the centre already: on toward the mirror image of our start.
                Some((sx, sy)) if near_centre => (2 * cx - sx, 2 * cy - sy),
                _ => (cx, cy),
            }
        });
        if let Some((lx, ly)) = self.last_seen
            && (u.x - lx).abs() + (u.y - ly).abs() < 48
        {
            self.last_seen = None;
        }
        self.issue_move(u, obs, mi, point, out);
    }

    fn ensure_flow(&mut self, need: i32) {
        if self.flow_need != need
            && let Some(goal) = self.goal
        {
            self.terrain.compute_flow(&goal, need);
            self.flow_need = need;
        }
    }

    /// Scores candidate points around `u` and moves to the best one.
    fn reposition(
        &mut self,
        u: &UnitState,
        obs: &Observation,
        mi: usize,
        target: Option<(Rect, i32)>,
        engage: f64,
        out: &mut Vec<Command>,
    ) {
        let prof = Profile::of(u.unit_type);
        let t = u.unit_type;
        let need = Terrain::needed_clearance(extent(t));
        let flow_here = if self.goal.is_some() {
            self.ensure_flow(need);
            self.terrain.flow_px(u.x, u.y)
        } else {
            None
        };
        let heading = self.memory[mi].heading;
        let moving = (u.vx * u.vx + u.vy * u.vy).sqrt() / t.data().top_speed().max(0.1);
        let offset = self.rng.random_range(0..1024) as f64 / 1024.0;
        let mut best: Option<(f64, i32, i32)> = None;
        let n = 2 * RING_POINTS + CLOUD_POINTS;
        for k in 0..n {
            let (angle, radius) = if k < 2 * RING_POINTS {
                let ring = k / RING_POINTS;
                let a = ((k % RING_POINTS) as f64 + offset + 0.5 * ring as f64)
                    * std::f64::consts::TAU
                    / RING_POINTS as f64;
                (a, prof.rings[ring])
            } else {
                let a = self.rng.random_range(0..4096) as f64 * std::f64::consts::TAU / 4096.0;
                let r = prof.rings[1] * (self.rng.random_range(256..=1024) as f64 / 1024.0);
                (a, r)
            };
            let (dx, dy) = (angle.cos(), angle.sin());
            let x = u.x + (dx * radius).round() as i32;
            let y = u.y + (dy * radius).round() as i32;
            if !Self::fits(obs, t, x, y)
                || !self
                    .terrain
                    .segment_clear(u.x, u.y, x, y, (need - 1).max(1))
            {
                continue;
            }
            let mut cost = 0.0;
            for th in &self.threats {
                cost += 2.0 * threat::danger(th, th.gap(t, x, y), prof.horizon, DANGER_SOFT);
            }
            for f in &obs.own {
                if f.id == u.id {
                    continue;
                }
                let dd = (((f.x - x).pow(2) + (f.y - y).pow(2)) as f64).sqrt();
                cost += 0.5 * (prof.spread - dd).max(0.0) / prof.spread;
            }
            let wall = self.terrain.wall_distance_px(x, y) as f64;
            cost += 0.6 * ((prof.want_clearance - wall).max(0.0) / prof.want_clearance).powi(2);
            if let (Some(here), Some(there)) = (flow_here, self.terrain.flow_px(x, y)) {
                cost += 0.3 * (there - here) / radius;
            }
            if let Some((tb, range)) = target {
                let gap = box_distance(&Rect::unit_box(t, x, y), &tb) as f64;
                cost += 0.8 * engage * ((gap - (range as f64 - 12.0)).abs() / 64.0).min(2.0);
            }
            if prof.smooth > 0.0 {
                let cos = dx * heading.0 + dy * heading.1;
                cost += prof.smooth * moving.min(1.0) * (1.0 - cos) * 0.5;
            }
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, x, y));
            }
        }
        let Some((_, x, y)) = best else {
            // Boxed in: hold the current order.
            return;
        };
        // Put the move target far enough ahead to keep speed, as long as the way is clear.
        let (dx, dy) = ((x - u.x) as f64, (y - u.y) as f64);
        let len = (dx * dx + dy * dy).sqrt().max(1.0);
        let mut point = (x, y);
        if len < prof.min_move {
            let mut far = prof.min_move;
            while far > len {
                let fx = u.x + (dx / len * far).round() as i32;
                let fy = u.y + (dy / len * far).round() as i32;
                if Self::fits(obs, t, fx, fy)
                    && self
                        .terrain
                        .segment_clear(u.x, u.y, fx, fy, (need - 1).max(1))
                {
                    point = (fx, fy);
                    break;
                }
                far -= 16.0;
            }
        }
        self.issue_move(u, obs, mi, point, out);
    }

    /// Whether a unit of type `t` fits at (x, y): every walk tile under its box walkable.
    fn fits(obs: &Observation, t: UnitType, x: i32, y: i32) -> bool {
        t.data().flyer || obs.map.walk.rect_walkable(&Rect::unit_box(t, x, y))
    }

    /// Issues `Move` to `point` unless the unit is already moving there.
    fn issue_move(
        &mut self,
        u: &UnitState,
        obs: &Observation,
        mi: usize,
        point: (i32, i32),
        out: &mut Vec<Command>,
    ) {
        if let Some((px, py, f)) = self.memory[mi].last_move
            && u.order == Order::Move
            && (px - point.0).abs() + (py - point.1).abs() <= MOVE_SLACK
            && obs.frame.saturating_sub(f) < MOVE_REFRESH
        {
            return;
        }
        self.memory[mi].last_move = Some((point.0, point.1, obs.frame));
        out.push(Command::Move {
            unit: u.id,
            x: point.0,
            y: point.1,
        });
    }
}

/// The largest extent of a unit's box from its centre, pixels.
fn extent(t: UnitType) -> i32 {
    let d = t.data();
    d.dim_left.max(d.dim_right).max(d.dim_up).max(d.dim_down)
}

/// The goal region of a map: the one whose name says so (`goal`, `exit`, `end`).
fn goal_region(map: &crate::game::MapInfo) -> Option<Rect> {
    map.regions
        .iter()
        .find(|r| {
            let n = r.name.to_ascii_lowercase();
            n == "goal" || n.starts_with("goal") || n == "exit" || n == "end"
        })
        .map(|r| r.rect)
}

impl Agent for Expert {
    fn name(&self) -> String {
        "expert".to_string()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.rng = Pcg32::seed_from_u64(info.seed ^ (0x4558_5045 + info.player as u64));
        self.terrain = Terrain::new(info.map);
        self.goal = goal_region(info.map);
        self.flow_need = 0;
        self.centre = self.terrain.most_open_point();
        self.start = None;
        self.last_seen = None;
        self.memory.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        if self.terrain.w == 0 {
            // Not started (a caller that skipped start_episode): learn the map now.
            self.terrain = Terrain::new(&obs.map);
            self.goal = goal_region(&obs.map);
            self.centre = self.terrain.most_open_point();
        }
        if self.start.is_none() && !obs.own.is_empty() {
            let n = obs.own.len() as i32;
            let sx = obs.own.iter().map(|u| u.x).sum::<i32>() / n;
            let sy = obs.own.iter().map(|u| u.y).sum::<i32>() / n;
            self.start = Some((sx, sy));
        }
        if let Some(e) = obs.enemies.iter().find(|e| e.visible) {
            self.last_seen = Some((e.x, e.y));
        }
        // Forget units that are gone.
        self.memory.retain(|m| obs.own.iter().any(|u| u.id == m.id));
        for u in &obs.own {
            self.decide(u, obs, out);
        }
    }
}
