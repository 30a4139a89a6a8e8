//! `expert`: the thesis's benchmark agent, a hit-and-run tactic after Young (2015).
//!
//! Every frame, for each of our units: sample a cloud of candidate points around it (a
//! deterministic double ring, rotated by a seeded random offset, plus seeded random
//! points); score each point's danger from the reach of the visible enemies (weapon
//! range plus the distance they close meanwhile, between unit boxes, weighted by whom
//! each enemy is after), its crowding by friends, its distance from the rest of the
//! group, its distance to walls and, on walled maps, the walking distance left to the
//! goal (a flow field computed once per episode). If the unit's weapon is ready and no
//! enemy it outruns could hit it while it stands to fire, it attacks (in range: lowest
//! health after the shots already on their way, then nearest); otherwise it moves to
//! the best point, drawn back toward firing distance as its cooldown runs out.
//! Per type: the Vulture fires on the move, but only at what it faces, and its facing
//! turns only toward where it moves (BW), so it steers toward its target in the last
//! frames of its cooldown and orders the shot once it faces it; it runs a circle around
//! the open centre of an arena and keeps a smooth path (it slides: halt distance 57 px);
//! the Dragoon must stop
//! to fire, so a shot once ordered is never cancelled, a hurt Dragoon is pulled back
//! while a healthier friend takes the fire, and melee enemies faster than it (Zerglings)
//! are fought standing rather than run from. On walled maps an enemy behind a wall only
//! threatens with its weapon range (it must walk around to close in), and between fights
//! the group waits for its shields before it walks on to the next scripted group.

mod hit_and_run;
mod map_knowledge;
mod targeting;
mod threat;

#[cfg(test)]
pub(crate) mod test_util;

pub use hit_and_run::HitAndRun;
pub use map_knowledge::MapKnowledge;
pub use targeting::{Priority, preferred_target};
pub use threat::{Aim, Threat};

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation, Order, Rect, UnitId, UnitState, UnitType, box_distance};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

/// Directions of each ring of candidate points.
const RING_POINTS: usize = 16;
/// Extra random candidate points per unit and frame.
const CLOUD_POINTS: usize = 8;
/// Frames before its weapon is ready that a unit firing on the move starts turning to
/// its target (a half-turn takes a Vulture 3 frames at 40/256 per frame).
const TURN_LEAD: i32 = 3;
/// Facing error within which an attack order fires at once, radians: BW's attack angle
/// 16/256 circle (22.5°), less a margin for the rounding of the reported angle and of
/// the centres.
const FACING_TOLERANCE: f64 = 0.3;
/// Frames to wait for a started attack to fire before deciding again.
const SHOT_TIMEOUT: u32 = 24;
/// A move order is not re-issued unless its point moves by more than this, pixels, or
/// this many frames passed.
const MOVE_SLACK: i32 = 20;
const MOVE_REFRESH: u32 = 6;
/// Distance to walls a running unit keeps, pixels: room to circle.
const RUNNER_CLEARANCE: f64 = 160.0;
/// Distance the kiting circle keeps from the arena walls, pixels.
const ORBIT_MARGIN: f64 = 120.0;
/// Weight of following the kiting circle.
const CIRCLE_WEIGHT: f64 = 0.5;
/// Distance from the rest of the group beyond which a unit is drawn back to it, pixels.
const COHESION_RADIUS: f64 = 160.0;
/// Softness of the danger edge, pixels.
const DANGER_SOFT: f64 = 16.0;
/// Share of their shields our units get back before they walk on to the next fight of a
/// scripted map.
const REGEN_TO: f64 = 0.95;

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

/// What draws a repositioning unit besides safety.
#[derive(Clone, Copy, Debug, Default)]
struct Pull {
    /// The box of the enemy to come back to and our weapon range, pixels.
    target: Option<(Rect, i32)>,
    /// 0..1: how strongly to come back to firing distance (the weapon is nearly ready).
    engage: f64,
    /// The unit is running (hurt, a healthier friend takes the fire), not coming back: it needs room to run in
    /// circles, away from walls and corners, without sharp turns.
    runner: bool,
}

/// The hit-and-run expert.
pub struct Expert {
    rng: Pcg32,
    terrain: MapKnowledge,
    /// The region we route toward, if the map has one.
    goal: Option<Rect>,
    /// Whether the map has inner walls: only then does the goal pull during fights.
    walled: bool,
    /// Clearance (walk tiles) the flow field was computed for; 0 = not yet.
    flow_need: i32,
    /// Centre of the open space (the walkable tile farthest from walls), pixels.
    centre: (i32, i32),
    /// Radius of the circle a kiting unit runs around `centre`, pixels.
    orbit_radius: f64,
    /// Where we started and where an enemy was last seen, pixels.
    start: Option<(i32, i32)>,
    last_seen: Option<(i32, i32)>,
    memory: Vec<Memory>,
    threats: Vec<Threat>,
    pending: Vec<(UnitId, i32)>,
    in_range: Vec<(targeting::Priority, (UnitId, i32, i32))>,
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
            terrain: MapKnowledge::default(),
            goal: None,
            walled: false,
            flow_need: 0,
            centre: (0, 0),
            orbit_radius: 0.0,
            start: None,
            last_seen: None,
            memory: Vec::new(),
            threats: Vec::new(),
            pending: Vec::new(),
            in_range: Vec::new(),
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
            self.reposition(u, obs, mi, Pull::default(), out);
            return;
        };
        let prof = HitAndRun::of(u.unit_type);

        // A shot was ordered with a ready weapon and has not fired yet: let it play out
        // while its target is still in reach.
        if let Some((f, t)) = self.memory[mi].shot {
            let target = obs.enemy(t);
            let fired = u.cooldown > 0;
            let in_reach =
                target.is_some_and(|e| box_distance(&u.bbox(), &e.bbox()) <= weapon.max_range + 8);
            // A unit that fires on the move orders its shot facing the target: one not
            // off within 2 frames missed its angle, and waiting would slide it to a halt.
            let timeout = if prof.fires_on_move { 2 } else { SHOT_TIMEOUT };
            if fired || !in_reach || obs.frame.saturating_sub(f) > timeout {
                self.memory[mi].shot = None;
            } else if u.order == Order::AttackUnit && u.order_target == Some(t) {
                // BW runs a unit's order every 9th frame but at once on a new one: a unit
                // with a ready weapon still walking although within range is told again,
                // so that it stops and fires now rather than at its next order frame.
                if u.cooldown == 0
                    && (u.vx != 0.0 || u.vy != 0.0)
                    && target
                        .is_some_and(|e| box_distance(&u.bbox(), &e.bbox()) <= weapon.max_range)
                {
                    out.push(Command::Attack {
                        unit: u.id,
                        target: t,
                    });
                }
                return;
            }
        }

        self.threats.clear();
        for e in obs.enemies.iter().filter(|e| e.visible) {
            let aim = match e.order_target {
                Some(t) if t == u.id => Aim::Us,
                Some(t) if obs.own_unit(t).is_some() => Aim::Other,
                _ => Aim::Free,
            };
            if let Some(th) = Threat::new(e, u.unit_type, aim) {
                self.threats.push(th);
            }
        }

        if obs.enemies.is_empty() {
            self.advance(u, obs, mi, out);
            return;
        }

        let ready = u.cooldown == 0;
        let hurt = u.health_fraction() < prof.pull_back_health && self.healthier_friend(u, obs);
        let runner = hurt;

        // A unit that fires on the move (the Vulture) must face its target to fire, and
        // its facing turns only toward where it moves (BW `update_unit_heading`): an
        // attack order from a run would stop it, slide it 57 px and turn it at rest. So
        // it steers its move toward the target while its cooldown runs out (its facing
        // turns at the full rate, its path at half), and orders the attack only once it
        // faces the target, when the shot goes off at once and it runs on.
        if prof.fires_on_move && !runner && u.cooldown <= TURN_LEAD {
            targeting::pending_damage(obs, &mut self.pending);
            self.in_range.clear();
            targeting::in_range_by_priority(u, &obs.enemies, &self.pending, &mut self.in_range);
            let (ux, uy, ua) = (u.x, u.y, u.angle);
            self.in_range.sort_by_key(|&(key, e)| {
                let turn = turn_frames(u.unit_type, ux, uy, ua, e.1, e.2);
                (key.0, key.1 / 20, turn.ceil() as i32, key.2)
            });
            let pick = self
                .in_range
                .first()
                .copied()
                .filter(|_| self.safe_to_fire(u, weapon.max_range, prof.exposure));
            if let Some((_, (t, tx, ty))) = pick {
                if u.cooldown == 0 && u.facing_error(tx, ty) <= FACING_TOLERANCE {
                    self.memory[mi].shot = Some((obs.frame, t));
                    out.push(Command::Attack {
                        unit: u.id,
                        target: t,
                    });
                } else {
                    // A point beyond the target in its direction: the facing turns to it.
                    let (dx, dy) = ((tx - ux) as f64, (ty - uy) as f64);
                    let len = (dx * dx + dy * dy).sqrt().max(1.0);
                    let reach = prof.min_move.max(len + 32.0);
                    let (w, h) = (obs.map.width as f64 - 1.0, obs.map.height as f64 - 1.0);
                    let point = (
                        (ux as f64 + dx / len * reach).clamp(0.0, w) as i32,
                        (uy as f64 + dy / len * reach).clamp(0.0, h) as i32,
                    );
                    self.memory[mi].last_move = Some((point.0, point.1, obs.frame));
                    out.push(Command::Move {
                        unit: u.id,
                        x: point.0,
                        y: point.1,
                    });
                }
                return;
            }
        }

        if ready && !runner {
            targeting::pending_damage(obs, &mut self.pending);
            self.in_range.clear();
            targeting::in_range_by_priority(u, &obs.enemies, &self.pending, &mut self.in_range);
            if prof.fires_on_move {
                // Shots that need a long turn cost speed and let chasers close in: among
                // targets as good, the one needing the least turn.
                let (ux, uy, ua) = (u.x, u.y, u.angle);
                self.in_range.sort_by_key(|&(key, e)| {
                    let turn = turn_frames(u.unit_type, ux, uy, ua, e.1, e.2);
                    (key.0, key.1 / 20, turn.ceil() as i32, key.2)
                });
            }
            let pick = self.in_range.iter().find(|&&(_, (_, tx, ty))| {
                let turn = turn_frames(u.unit_type, u.x, u.y, u.angle, tx, ty);
                // A unit that fires on the move has turned while running (above), so
                // only its short stop (animation and a frame either side) must be safe;
                // one that stops to fire stands through the turn and the animation.
                let exposure = if prof.fires_on_move {
                    prof.exposure
                } else {
                    prof.exposure + turn
                };
                self.safe_to_fire(u, weapon.max_range, exposure)
            });
            if let Some(&(_, (t, _, _))) = pick {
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
            // (they fire as soon as they are in range) unless melee enemies are close;
            // units that fire on the move steer toward firing distance instead.
            if !prof.fires_on_move
                && self.in_range.is_empty()
                && self.safe_to_fire(u, weapon.max_range, prof.exposure + 12.0)
                && let Some(t) = targeting::nearest(u, &obs.enemies)
            {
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
        // Hit-and-run: move to the best point. Near the end of the cooldown the unit is
        // drawn back toward firing distance of the nearest enemy.
        let cd = weapon.cooldown.max(1) as f64;
        let engage = if runner {
            0.0
        } else {
            (1.0 - u.cooldown as f64 / cd).clamp(0.0, 1.0)
        };
        let target = targeting::nearest(u, &obs.enemies).map(|e| (e.bbox(), weapon.max_range));
        let pull = Pull {
            target,
            engage,
            runner,
        };
        self.reposition(u, obs, mi, pull, out);
    }

    /// Whether our unit `u` can stand `exposure` frames to fire: no enemy we outrange
    /// gets to hit it meanwhile (counting how fast it closes while we turn). Ranged
    /// enemies we trade shots with (a hurt unit is pulled back before this is asked).
    fn safe_to_fire(&self, u: &UnitState, our_range: i32, exposure: f64) -> bool {
        let our_speed = u.unit_type.data().top_speed();
        for th in &self.threats {
            if th.aim == Aim::Other || th.outruns(our_speed) {
                continue;
            }
            let gap = th.gap(u.unit_type, u.x, u.y);
            if th.outranged_by(our_range) {
                // Our own speed away from it keeps part of the gap while we turn.
                let (ax, ay) = ((u.x - th.x) as f64, (u.y - th.y) as f64);
                let len = (ax * ax + ay * ay).sqrt().max(1.0);
                let away = (u.vx * ax + u.vy * ay) / len;
                let closing = (th.speed - 0.5 * away).max(0.5 * th.speed);
                if gap as f64 <= th.range as f64 + closing * exposure {
                    return false;
                }
            }
        }
        true
    }

    /// The direction (unit vector) that keeps a kiting unit on a circle around the open
    /// centre of an arena, in the sense it already turns: chasers that cut inside the
    /// circle never catch a faster unit, and it stays out of corners.
    fn orbit_direction(&self, x: i32, y: i32, heading: (f64, f64)) -> Option<(f64, f64)> {
        let (cx, cy) = self.centre;
        let radius = self.orbit_radius;
        if radius < 64.0 {
            return None;
        }
        let (rx, ry) = ((x - cx) as f64, (y - cy) as f64);
        let r = (rx * rx + ry * ry).sqrt();
        if r < 1.0 {
            return None;
        }
        let (ex, ey) = (rx / r, ry / r);
        let (mut tx, mut ty) = (-ey, ex);
        if tx * heading.0 + ty * heading.1 < 0.0 {
            (tx, ty) = (-tx, -ty);
        }
        // Steer back toward the circle: outward when inside it, inward when outside.
        let k = (1.5 * (radius - r) / radius).clamp(-1.5, 1.5);
        let (dx, dy) = (tx + k * ex, ty + k * ey);
        let len = (dx * dx + dy * dy).sqrt();
        Some((dx / len, dy / len))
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
        if self.walled && self.goal.is_some() && shields_down(obs) {
            // Between fights on a scripted map (the next group only comes when we walk
            // on): wait for the shields to come back before walking into it.
            if u.order == Order::Move {
                out.push(Command::Stop { unit: u.id });
            }
            return;
        }
        let need = crate::game::needed_clearance(u.unit_type);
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
        pull: Pull,
        out: &mut Vec<Command>,
    ) {
        let Pull {
            target,
            engage,
            runner,
        } = pull;
        let prof = HitAndRun::of(u.unit_type);
        let (want_clearance, wall_weight, smooth) = if runner {
            (RUNNER_CLEARANCE, 1.5, prof.smooth.max(0.3))
        } else {
            (prof.want_clearance, 0.6, prof.smooth)
        };
        let t = u.unit_type;
        let our_speed = t.data().top_speed();
        let our_range = t.data().weapon.map_or(0, |w| w.max_range);
        let need = crate::game::needed_clearance(t);
        let flow_here = if self.goal.is_some() && self.walled {
            self.ensure_flow(need);
            self.terrain.flow_px(u.x, u.y)
        } else {
            None
        };
        let heading = self.memory[mi].heading;
        // The centre of the other armed units of the group, if there are any: a unit
        // that kites far from the others lets the enemy fight us one at a time.
        let group_centre = {
            let (mut sx, mut sy, mut n) = (0i64, 0i64, 0i64);
            for f in obs
                .own
                .iter()
                .filter(|f| f.id != u.id && f.unit_type.data().weapon.is_some())
            {
                sx += f.x as i64;
                sy += f.y as i64;
                n += 1;
            }
            (n > 0).then(|| ((sx / n) as i32, (sy / n) as i32))
        };
        let orbit = if prof.fires_on_move && !self.walled && !self.threats.is_empty() {
            self.orbit_direction(u.x, u.y, heading)
        } else {
            None
        };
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
                // Running from melee enemies faster than us is futile: they are fought
                // where we stand (Fall of the Empire: 15.7 kills with their danger at
                // 0.2, 16.7 without it, 20 episodes).
                if th.outruns(our_speed) && th.outranged_by(our_range) {
                    continue;
                }
                let gap = th.gap(t, x, y);
                // Behind a wall an enemy can still shoot over it but must walk around to
                // close in: only its weapon range counts.
                let horizon = if self.walled && !self.terrain.segment_clear(th.x, th.y, x, y, 1) {
                    0.0
                } else {
                    prof.horizon
                };
                cost += 2.0 * th.aim.weight() * threat::danger(th, gap, horizon, DANGER_SOFT);
            }
            for f in &obs.own {
                if f.id == u.id {
                    continue;
                }
                let dd = (((f.x - x).pow(2) + (f.y - y).pow(2)) as f64).sqrt();
                cost += 0.5 * (prof.spread - dd).max(0.0) / prof.spread;
            }
            if let Some((gx, gy)) = group_centre {
                let dd = (((gx - x).pow(2) + (gy - y).pow(2)) as f64).sqrt();
                cost += 0.5 * ((dd - COHESION_RADIUS).max(0.0) / COHESION_RADIUS).min(2.0);
            }
            let wall = self.terrain.wall_distance_px(x, y) as f64;
            cost += wall_weight * ((want_clearance - wall).max(0.0) / want_clearance).powi(2);
            if let (Some(here), Some(there)) = (flow_here, self.terrain.flow_px(x, y)) {
                cost += 0.3 * (there - here) / radius;
            }
            if let Some((tb, range)) = target {
                let gap = box_distance(&Rect::unit_box(t, x, y), &tb) as f64;
                cost += 0.8 * engage * ((gap - (range as f64 - 12.0)).abs() / 64.0).min(2.0);
            }
            if let Some((ox, oy)) = orbit {
                cost += CIRCLE_WEIGHT * (1.0 - (dx * ox + dy * oy)) * 0.5;
            }
            if smooth > 0.0 {
                let cos = dx * heading.0 + dy * heading.1;
                cost += smooth * moving.min(1.0) * (1.0 - cos) * 0.5;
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

/// Frames a unit of type `t` at (x, y) facing `angle` (radians) needs to turn until its
/// weapon bears on (tx, ty): BW fires within 22.5° of facing, and the facing turns at the
/// full turn rate (1/256 circle per frame, `UnitTypeData::facing_turn_rate`).
fn turn_frames(t: UnitType, x: i32, y: i32, angle: f64, tx: i32, ty: i32) -> f64 {
    let rate = t.data().facing_turn_rate() as f64 * std::f64::consts::TAU / 256.0;
    if rate <= 0.0 || (tx == x && ty == y) {
        return 0.0;
    }
    let want = ((ty - y) as f64).atan2((tx - x) as f64);
    let mut delta = (want - angle).rem_euclid(std::f64::consts::TAU);
    if delta > std::f64::consts::PI {
        delta = std::f64::consts::TAU - delta;
    }
    ((delta - std::f64::consts::PI / 8.0).max(0.0) / rate).ceil()
}

/// Whether our units' shields, together, are below `REGEN_TO` of their maximum (Protoss
/// shields regenerate, 7/256 per frame; hit points do not).
fn shields_down(obs: &Observation) -> bool {
    let (mut now, mut max) = (0i64, 0i64);
    for u in &obs.own {
        now += u.shields as i64;
        max += u.unit_type.data().shields as i64;
    }
    max > 0 && (now as f64) < REGEN_TO * max as f64
}

/// The goal region of player `p` on a map: `p{p}_goal`, or one named `goal`.
fn goal_region(map: &crate::game::MapInfo, p: u8) -> Option<Rect> {
    map.region(&format!("p{p}_goal"))
        .or_else(|| map.region("goal"))
        .map(|r| r.rect)
}

/// The kiting circle's radius: the room around the open centre less a margin to the
/// walls (Vulture halt distance and box), pixels.
fn orbit_radius(terrain: &MapKnowledge, (cx, cy): (i32, i32)) -> f64 {
    (terrain.wall_distance_px(cx, cy) as f64 - ORBIT_MARGIN).max(0.0)
}

/// Whether the map has walls inside it (not only its edges): then routing matters.
fn has_walls(map: &crate::game::MapInfo) -> bool {
    (0..map.walk.height as i32)
        .any(|ty| (0..map.walk.width as i32).any(|tx| !map.walk.walkable(tx, ty)))
}

impl Agent for Expert {
    fn name(&self) -> String {
        "expert".to_string()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.rng = Pcg32::seed_from_u64(info.seed ^ (0x4558_5045 + info.player as u64));
        self.terrain = MapKnowledge::new(info.map);
        self.goal = goal_region(info.map, info.player);
        self.walled = has_walls(info.map);
        self.flow_need = 0;
        self.centre = self.terrain.most_open_point();
        self.orbit_radius = orbit_radius(&self.terrain, self.centre);
        self.start = None;
        self.last_seen = None;
        self.memory.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        if self.terrain.w == 0 {
            // Not started (a caller that skipped start_episode): learn the map now.
            self.terrain = MapKnowledge::new(&obs.map);
            self.goal = goal_region(&obs.map, obs.player);
            self.walled = has_walls(&obs.map);
            self.centre = self.terrain.most_open_point();
            self.orbit_radius = orbit_radius(&self.terrain, self.centre);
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
