//! The action vocabulary: what an own unit does in a frame, as QSRs — the kind of action,
//! the star sector and ring of its target and a detail (the RCC5 region of a move target,
//! the qualitative health of an attack target). The learner predicts these labels and the
//! deployment (`act`) turns them back into commands, so both read them from here.
//!
//! Offsets and distances are pixels, relative to the acting unit's position in the
//! labelled frame; the star sector is taken in the spec's reference frame
//! ([`ActionSpec::frame`], [`super::frame`]) from the unit's frame references.

use super::{Frame, FrameRefs, RingConfig, StarConfig};
use crate::game::{MapInfo, Observation, Position, Rect, UnitState, WALK_TILE, approx_distance};
use serde::{Deserialize, Serialize};

/// The kind of an action.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    #[default]
    Idle,
    Move,
    AttackMove,
    Attack,
}

/// RCC5 of a unit box at the target point with the walkable area (the values used in the
/// `detail` of a move label).
pub const REGION_DR: u8 = 0;
/// Partly walkable (RCC5 PO).
pub const REGION_PO: u8 = 1;
/// Wholly walkable (RCC5 PP: inside the walkable area).
pub const REGION_PP: u8 = 2;

/// An action as QSRs: kind, star sector and ring of the target, and a detail (RCC5 region
/// of a move target, qualitative health of an attack target; 0 when off).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ActionQsr {
    pub kind: ActionKind,
    pub sector: u8,
    pub ring: u8,
    pub detail: u8,
}

impl ActionQsr {
    pub const IDLE: ActionQsr = ActionQsr {
        kind: ActionKind::Idle,
        sector: 0,
        ring: 0,
        detail: 0,
    };
}

/// The granularity of action labels. Fixed within one representation search, so that
/// scores are compared under the same labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpec {
    /// Star sectors of the target (2..=16).
    pub sectors: u8,
    /// Ring width of move targets, pixels (centre distance).
    pub move_ring_width: u32,
    /// Rings of move targets (1..=8).
    pub move_rings: u8,
    /// Ring width of attack targets, pixels (box distance).
    pub attack_ring_width: u32,
    /// Rings of attack targets (1..=8).
    pub attack_rings: u8,
    /// Qualitative health bins of attack targets (0 = off).
    pub health_bins: u8,
    /// Whether the RCC5 region of move targets is part of the label.
    pub region: bool,
    /// The reference frame of the target's star sector (`qsr::frame`); the map's in model
    /// files written before frames existed (and not written when it is the map's).
    #[serde(default, skip_serializing_if = "Frame::is_map")]
    pub frame: Frame,
}

impl Default for ActionSpec {
    fn default() -> Self {
        ActionSpec {
            sectors: 8,
            move_ring_width: 96,
            move_rings: 2,
            attack_ring_width: 64,
            attack_rings: 2,
            health_bins: 0,
            region: false,
            frame: Frame::Map,
        }
    }
}

impl ActionSpec {
    /// Checks the parameters; the error names the offending one.
    pub fn validate(&self) -> Result<(), String> {
        if !(2..=16).contains(&self.sectors) {
            return Err(format!("action sectors = {}: must be 2..=16", self.sectors));
        }
        for (n, w, r) in [
            ("move", self.move_ring_width, self.move_rings),
            ("attack", self.attack_ring_width, self.attack_rings),
        ] {
            if w == 0 {
                return Err(format!("action {n} ring width = 0: must be >= 1 px"));
            }
            if !(1..=8).contains(&r) {
                return Err(format!("action {n} rings = {r}: must be 1..=8"));
            }
        }
        if self.health_bins == 1 || self.health_bins > 5 {
            return Err(format!(
                "action health bins = {}: must be 0 or 2..=5",
                self.health_bins
            ));
        }
        Ok(())
    }

    /// The QSRs of a raw action (its sector in this spec's frame, from `a.refs`).
    pub fn qsr(&self, a: &RawAction) -> ActionQsr {
        let sector = |dx, dy| {
            a.refs
                .axis(self.frame)
                .star(&StarConfig::Sectors(self.sectors), dx, dy)
        };
        match a.kind {
            ActionKind::Idle => ActionQsr::IDLE,
            ActionKind::Move | ActionKind::AttackMove => ActionQsr {
                kind: a.kind,
                sector: sector(a.dx, a.dy),
                ring: ring_to_point(self.move_ring_width, self.move_rings, a.dx, a.dy),
                detail: if self.region { a.region } else { 0 },
            },
            ActionKind::Attack => ActionQsr {
                kind: a.kind,
                sector: sector(a.dx, a.dy),
                ring: ring_of(self.attack_ring_width, self.attack_rings, a.dist),
                detail: if self.health_bins > 0 {
                    health_bin(self.health_bins, a.health)
                } else {
                    0
                },
            },
        }
    }

    /// The label of moving own unit `me` of observation `obs` to point (x, y) — what the
    /// deployment compares its sampled candidate points with.
    pub fn point_label(&self, obs: &Observation, me: &UnitState, x: i32, y: i32) -> ActionQsr {
        let refs = FrameRefs::of(me, &obs.enemies, &obs.map);
        let a = move_action(&obs.map, me, ActionKind::Move, Position::new(x, y));
        self.qsr(&RawAction { refs, ..a })
    }

    /// The label of own unit `me` of observation `obs` attacking `target`.
    pub fn target_label(&self, obs: &Observation, me: &UnitState, target: &UnitState) -> ActionQsr {
        let refs = FrameRefs::of(me, &obs.enemies, &obs.map);
        self.qsr(&RawAction {
            refs,
            ..attack_action(me, target)
        })
    }

    /// Conceptual-neighbourhood distance between two labels of the same kind: steps round
    /// the star's cycle of sectors ("same point" is next to every sector), plus steps along
    /// the rings, plus steps along the detail (health bins, or DR – PO – PP). Labels of
    /// different kinds are [`u32::MAX`] apart.
    pub fn cn_distance(&self, a: &ActionQsr, b: &ActionQsr) -> u32 {
        if a.kind != b.kind {
            return u32::MAX;
        }
        let m = self.sectors as u32;
        let (sa, sb) = (a.sector as u32, b.sector as u32);
        let sector = if sa == sb {
            0
        } else if sa >= m || sb >= m {
            1
        } else {
            let d = sa.abs_diff(sb);
            d.min(m - d)
        };
        sector
            + (a.ring as u32).abs_diff(b.ring as u32)
            + (a.detail as u32).abs_diff(b.detail as u32)
    }

    /// The label in words: "move to the point in sector 3, ring 1 (walkable)".
    pub fn describe(&self, a: &ActionQsr) -> String {
        let sector = |s: u8| {
            if s == self.sectors {
                "on the spot".to_string()
            } else if self.frame.is_map() {
                format!("in sector {s}")
            } else {
                format!("in sector {s} ({} frame)", self.frame.name())
            }
        };
        match a.kind {
            ActionKind::Idle => "stay idle".to_string(),
            ActionKind::Move | ActionKind::AttackMove => {
                let verb = if a.kind == ActionKind::Move {
                    "move"
                } else {
                    "attack-move"
                };
                let region = if self.region {
                    match a.detail {
                        REGION_PP => " (walkable)",
                        REGION_PO => " (partly walkable)",
                        _ => " (not walkable)",
                    }
                } else {
                    ""
                };
                format!(
                    "{verb} to the point {}, ring {}{region}",
                    sector(a.sector),
                    a.ring
                )
            }
            ActionKind::Attack => {
                let health = if self.health_bins > 0 {
                    format!(" with {} health", health_word(self.health_bins, a.detail))
                } else {
                    String::new()
                };
                format!(
                    "attack the enemy {}, ring {}{health}",
                    sector(a.sector),
                    a.ring
                )
            }
        }
    }

    /// A short name for a label (ARFF class values, confusion tables).
    pub fn short_name(&self, a: &ActionQsr) -> String {
        match a.kind {
            ActionKind::Idle => "idle".into(),
            ActionKind::Move => format!("move_s{}_r{}_g{}", a.sector, a.ring, a.detail),
            ActionKind::AttackMove => format!("amove_s{}_r{}_g{}", a.sector, a.ring, a.detail),
            ActionKind::Attack => format!("attack_s{}_r{}_h{}", a.sector, a.ring, a.detail),
        }
    }
}

/// A word for a qualitative health bin.
pub fn health_word(bins: u8, b: u8) -> &'static str {
    match (bins, b) {
        (2, 0) | (3, 0) => "low",
        (2, 1) | (3, 2) => "high",
        (3, 1) => "medium",
        (_, 0) => "lowest",
        (n, b) if b + 1 == n => "highest",
        (_, b) if b >= bins => "no",
        _ => "middling",
    }
}

/// An action before it is made qualitative: kind and raw target geometry, relative to the
/// unit's position in the labelled frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RawAction {
    pub kind: ActionKind,
    /// Offset of the target (point or unit centre), pixels.
    pub dx: i32,
    pub dy: i32,
    /// Box distance to a target unit, pixels (0 for points).
    pub dist: i32,
    /// Health fraction of a target unit, 0..=1.
    pub health: f32,
    /// RCC5 of the unit box at a target point with the walkable area.
    pub region: u8,
    /// The unit's frame references in the labelled frame (its nearest visible enemy, its
    /// heading), from which the spec's frame rotates the offset.
    pub refs: FrameRefs,
}

/// Whether a unit's action from one frame (`prev`) to the next (`next`) starts or stops:
/// it turns to or from idle. These are the decisions to wait (a Dragoon stopped between
/// fights until the team's shields are back) and to walk on, a few frames per pause
/// against thousands of frames of waiting and walking, so a regular stride over the
/// frames keeps almost none of them; the learner's training rows keep them all.
pub fn starts_or_stops(prev: &RawAction, next: &RawAction) -> bool {
    (prev.kind == ActionKind::Idle) != (next.kind == ActionKind::Idle)
}

/// Whether a unit's action changes kind from one labelled frame (`prev`) to the next
/// (`next`): [`starts_or_stops`], and also the fight's decisions between walking and
/// firing (move → attack: it turns to shoot; attack → move: it walks away after the
/// shot). The expert's attack starts are as rare in a regular stride as its starts after
/// a wait: one frame per shot against the frames it walks or stands in its animation.
pub fn changes_kind(prev: &RawAction, next: &RawAction) -> bool {
    prev.kind != next.kind
}

/// RCC5 of box `r` with the walkable area of `map`: [`REGION_PP`] when every walk tile it
/// touches is walkable, [`REGION_DR`] when none is, [`REGION_PO`] otherwise.
pub fn region_of(map: &MapInfo, r: &Rect) -> u8 {
    let (mut any, mut all) = (false, true);
    let t = WALK_TILE;
    for ty in r.top.div_euclid(t)..=r.bottom.div_euclid(t) {
        for tx in r.left.div_euclid(t)..=r.right.div_euclid(t) {
            let w = map.walk.walkable(tx, ty);
            any |= w;
            all &= w;
        }
    }
    match (any, all) {
        (_, true) => REGION_PP,
        (false, _) => REGION_DR,
        _ => REGION_PO,
    }
}

/// The raw move of unit `me` (frame t) to point `p` (no frame references).
pub fn move_action(map: &MapInfo, me: &UnitState, kind: ActionKind, p: Position) -> RawAction {
    RawAction {
        kind,
        dx: p.x - me.x,
        dy: p.y - me.y,
        dist: 0,
        health: 0.0,
        region: region_of(map, &Rect::unit_box(me.unit_type, p.x, p.y)),
        refs: FrameRefs::default(),
    }
}

/// The raw attack of unit `me` on `target` (no frame references).
pub fn attack_action(me: &UnitState, target: &UnitState) -> RawAction {
    RawAction {
        kind: ActionKind::Attack,
        dx: target.x - me.x,
        dy: target.y - me.y,
        dist: crate::game::box_distance(&me.bbox(), &target.bbox()),
        health: target.health_fraction() as f32,
        region: 0,
        refs: FrameRefs::default(),
    }
}

/// Ring of a distance: uniform rings `width` pixels wide, the last (count − 1) open-ended.
/// (`qsr::RingConfig`'s.)
#[inline]
pub fn ring_of(width: u32, count: u8, d: i32) -> u8 {
    RingConfig { width, count }.of_distance(d)
}

/// Ring of a point around a unit centre (BW's approximate distance).
#[inline]
pub fn ring_to_point(width: u32, count: u8, dx: i32, dy: i32) -> u8 {
    ring_of(width, count, approx_distance(dx, dy))
}

/// Qualitative health: `bins` equal bins of the health fraction, 0 = lowest.
#[inline]
pub fn health_bin(bins: u8, h: f32) -> u8 {
    ((h.clamp(0.0, 1.0) * bins as f32) as u8).min(bins.saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_and_health_bins_follow_their_widths() {
        assert_eq!(ring_of(64, 3, 63), 0);
        assert_eq!(ring_of(64, 3, 10_000), 2);
        assert_eq!(ring_to_point(96, 2, 95, 0), 0);
        assert_eq!(health_bin(3, 1.0), 2);
        assert_eq!(health_bin(3, 0.0), 0);
    }
}
