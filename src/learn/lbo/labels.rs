//! Action labels: what an own unit does in a frame, as QSRs (the thesis's learning trace
//! LT = (t, state, action), where the action is itself qualitative).
//!
//! The label of frame t is read from the unit's **order as seen in the observation of
//! frame t + 1**, not from the commands issued in frame t: commands are sparse (a unit
//! keeps its order until told otherwise, so most frames have none) while the order is the
//! action the unit is carrying out; the order seen after frame t's commands took effect is
//! what the observed player chose at t; and BW replays only have orders (BWAPI reports no
//! commands for recorded players), so traces from the emulator and from replays are
//! labelled the same way. The last frame of an episode, and a unit that is gone in the
//! next frame, have no label.
//!
//! The QSRs of the target are taken relative to the unit's position at frame t:
//! `Move`/`AttackMove` → star sector and ring of the target point (centre distance) and
//! the RCC5 relation of the unit's box placed at that point with the walkable area;
//! `Attack` → star sector and ring (box distance) of the target unit and its qualitative
//! health; `Idle` → nothing.
//!
//! The star sector is taken in the action spec's reference frame ([`ActionSpec::frame`],
//! `qsr::frame`), from the references of frame t (the unit's nearest visible enemy, its
//! heading) kept in the raw action — the same references the realisation computes from
//! the observation it acts on, and the state's perspective from the same frame.

use super::features::{health_bin, ring_of, ring_to_point};
use crate::game::{
    Command, MapInfo, Observation, Order, Position, Rect, UnitId, UnitState, WALK_TILE,
};
use crate::qsr::{Frame, FrameRefs, StarConfig};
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
/// frames keeps almost none of them; [`super::train::training_rows`] keeps them all.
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

/// The raw action of own unit `me` (as seen in `obs`, frame t), read from its order in the
/// next frame's observation `next`; `map` is the map the player knows (traces keep it in
/// their header, not in each observation). `None` when the unit is gone in `next`, or
/// attacks a unit seen in neither frame. Its frame references are frame t's.
pub fn raw_action(
    map: &MapInfo,
    obs: &Observation,
    me: &UnitState,
    next: &Observation,
) -> Option<RawAction> {
    let refs = FrameRefs::of(me, &obs.enemies, map);
    order_action(map, obs, me, next).map(|a| RawAction { refs, ..a })
}

/// [`raw_action`] without the frame references.
fn order_action(
    map: &MapInfo,
    obs: &Observation,
    me: &UnitState,
    next: &Observation,
) -> Option<RawAction> {
    let later = next.own_unit(me.id)?;
    let point = |kind| Some(move_action(map, me, kind, later.order_position?));
    match later.order {
        Order::Idle => Some(RawAction::default()),
        Order::Move => point(ActionKind::Move).or(Some(RawAction::default())),
        Order::AttackMove => point(ActionKind::AttackMove).or(Some(RawAction::default())),
        Order::AttackUnit => {
            let id = later.order_target?;
            let target = obs.enemy(id).or_else(|| next.enemy(id))?;
            Some(RawAction {
                kind: ActionKind::Attack,
                dx: target.x - me.x,
                dy: target.y - me.y,
                dist: crate::game::box_distance(&me.bbox(), &target.bbox()),
                health: target.health_fraction() as f32,
                region: 0,
                refs: FrameRefs::default(),
            })
        }
    }
}

/// The `labels` value of a trace header whose frames carry a labeller's commands
/// (DAgger: the learner plays, the expert says what it would have done).
pub const LABELS_COMMANDS: &str = "commands";

/// Frames a labeller's move stays the label of a unit still walking without a new command
/// (the expert re-issues a move it still wants only every few frames; 8 > its 6).
pub const LABEL_MOVE_MEMORY: u32 = 8;

/// The raw move of unit `me` (frame t) to point `p` (no frame references).
fn move_action(map: &MapInfo, me: &UnitState, kind: ActionKind, p: Position) -> RawAction {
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
fn attack_action(me: &UnitState, target: &UnitState) -> RawAction {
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

/// Labels from a labeller's commands (traces with `"labels": "commands"`, and the oracle
/// agent): the label of a unit in frame t is the labeller's command for it in that frame;
/// without one, the unit's current order at t (the labeller let it run) — except that a
/// unit still walking keeps the labeller's own last move point for [`LABEL_MOVE_MEMORY`]
/// frames, since a labeller that does not re-issue a move it considers under way means
/// its point, not the one the actor chose. Feed every frame of an episode, in order.
#[derive(Clone, Debug, Default)]
pub struct CommandLabeller {
    /// (unit, the labeller's last move point, frame it was given).
    moves: Vec<(UnitId, Position, u32)>,
}

impl CommandLabeller {
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the last episode.
    pub fn clear(&mut self) {
        self.moves.clear();
    }

    /// The raw action of own unit `me` in frame `obs` given the labeller's commands of
    /// that frame, and notes the labeller's moves. `None`: an attack on a unit not in
    /// sight. Call once per unit per frame. Its frame references are `obs`'s.
    pub fn label(
        &mut self,
        map: &MapInfo,
        obs: &Observation,
        me: &UnitState,
        commands: &[Command],
    ) -> Option<RawAction> {
        let refs = FrameRefs::of(me, &obs.enemies, map);
        self.command_action(map, obs, me, commands)
            .map(|a| RawAction { refs, ..a })
    }

    /// [`label`](Self::label) without the frame references.
    fn command_action(
        &mut self,
        map: &MapInfo,
        obs: &Observation,
        me: &UnitState,
        commands: &[Command],
    ) -> Option<RawAction> {
        let slot = self.moves.iter().position(|m| m.0 == me.id);
        match commands.iter().rev().find(|c| c.unit() == me.id) {
            Some(&Command::Move { x, y, .. }) => {
                let p = Position::new(x, y);
                match slot {
                    Some(i) => self.moves[i] = (me.id, p, obs.frame),
                    None => self.moves.push((me.id, p, obs.frame)),
                }
                Some(move_action(map, me, ActionKind::Move, p))
            }
            Some(c) => {
                if let Some(i) = slot {
                    self.moves.swap_remove(i);
                }
                match *c {
                    Command::AttackMove { x, y, .. } => Some(move_action(
                        map,
                        me,
                        ActionKind::AttackMove,
                        Position::new(x, y),
                    )),
                    Command::Attack { target, .. } => {
                        obs.enemy(target).map(|t| attack_action(me, t))
                    }
                    _ => Some(RawAction::default()),
                }
            }
            None => {
                let remembered = slot
                    .map(|i| self.moves[i])
                    .filter(|m| obs.frame.saturating_sub(m.2) < LABEL_MOVE_MEMORY);
                match (me.order, remembered) {
                    (Order::Move, Some((_, p, _))) => {
                        Some(move_action(map, me, ActionKind::Move, p))
                    }
                    (Order::Idle, _) => Some(RawAction::default()),
                    (Order::Move | Order::AttackMove, _) => {
                        let kind = if me.order == Order::Move {
                            ActionKind::Move
                        } else {
                            ActionKind::AttackMove
                        };
                        Some(
                            me.order_position
                                .map_or(RawAction::default(), |p| move_action(map, me, kind, p)),
                        )
                    }
                    (Order::AttackUnit, _) => {
                        let t = obs.enemy(me.order_target?)?;
                        Some(attack_action(me, t))
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{Position, UnitType, WalkGrid};
    use std::sync::Arc;

    fn unit(id: u32, t: UnitType, x: i32, y: i32) -> UnitState {
        UnitState::new(id, t, 0, x, y)
    }

    fn obs(
        frame: u32,
        own: Vec<UnitState>,
        enemies: Vec<UnitState>,
        map: &Arc<MapInfo>,
    ) -> Observation {
        Observation {
            frame,
            player: 0,
            map: map.clone(),
            own,
            enemies,
            score: Default::default(),
        }
    }

    #[test]
    fn a_unit_starts_or_stops_when_its_label_turns_to_or_from_idle() {
        let idle = RawAction::default();
        let walk = RawAction {
            kind: ActionKind::Move,
            dx: 90,
            ..RawAction::default()
        };
        let other_walk = RawAction { dx: -90, ..walk };
        let fire = RawAction {
            kind: ActionKind::Attack,
            ..RawAction::default()
        };
        assert!(starts_or_stops(&idle, &walk), "walks on after waiting");
        assert!(starts_or_stops(&walk, &idle), "stops to wait");
        assert!(starts_or_stops(&idle, &fire));
        assert!(
            !starts_or_stops(&walk, &other_walk),
            "a new move point is no start"
        );
        assert!(!starts_or_stops(&walk, &fire));
        assert!(!starts_or_stops(&idle, &idle));
    }

    #[test]
    fn a_unit_changes_kind_when_it_turns_to_fire_or_walks_away() {
        let idle = RawAction::default();
        let walk = RawAction {
            kind: ActionKind::Move,
            dx: 90,
            ..RawAction::default()
        };
        let fire = RawAction {
            kind: ActionKind::Attack,
            dx: 100,
            ..RawAction::default()
        };
        assert!(changes_kind(&walk, &fire), "turns to fire");
        assert!(changes_kind(&fire, &walk), "walks away after the shot");
        assert!(changes_kind(&idle, &walk));
        assert!(!changes_kind(&walk, &RawAction { dx: -90, ..walk }));
        assert!(!changes_kind(&fire, &RawAction { dx: 40, ..fire }));
    }

    #[test]
    fn labels_come_from_the_next_frames_order() {
        let mut m = MapInfo::open("t", 512, 512);
        // Block the east edge: x >= 480 px is not walkable.
        m.walk = WalkGrid::open(64, 64);
        for ty in 0..64 {
            for tx in 60..64 {
                m.walk.set(tx, ty, false);
            }
        }
        let map = Arc::new(m);
        let me = unit(1, UnitType::TerranVulture, 200, 200);
        let mut z = unit(9, UnitType::ZergZergling, 200, 260);
        z.hp = 10;
        let now = obs(0, vec![me.clone()], vec![z.clone()], &map);
        let spec = ActionSpec {
            region: true,
            health_bins: 3,
            ..ActionSpec::default()
        };

        // Moving west, 150 px: sector 4, ring 1 (96 px rings), walkable.
        let mut later = me.clone();
        later.order = Order::Move;
        later.order_position = Some(Position::new(50, 200));
        let a = raw_action(&map, &now, &me, &obs(1, vec![later.clone()], vec![], &map)).unwrap();
        let q = spec.qsr(&a);
        assert_eq!(
            q,
            ActionQsr {
                kind: ActionKind::Move,
                sector: 4,
                ring: 1,
                detail: REGION_PP
            }
        );
        assert_eq!(
            spec.describe(&q),
            "move to the point in sector 4, ring 1 (walkable)"
        );
        // A point on the blocked edge is partly walkable; beyond it, not at all.
        later.order_position = Some(Position::new(478, 200));
        let a = raw_action(&map, &now, &me, &obs(1, vec![later.clone()], vec![], &map)).unwrap();
        assert_eq!(spec.qsr(&a).detail, REGION_PO);
        later.order_position = Some(Position::new(500, 200));
        let a = raw_action(&map, &now, &me, &obs(1, vec![later.clone()], vec![], &map)).unwrap();
        assert_eq!(spec.qsr(&a).detail, REGION_DR);

        // Attacking the wounded zergling south of us (seen this frame, gone from view next).
        later.order = Order::AttackUnit;
        later.order_target = Some(9);
        let a = raw_action(&map, &now, &me, &obs(1, vec![later.clone()], vec![], &map)).unwrap();
        let q = spec.qsr(&a);
        assert_eq!(
            (q.kind, q.sector, q.ring, q.detail),
            (ActionKind::Attack, 2, 0, 0)
        );
        assert_eq!(
            spec.describe(&q),
            "attack the enemy in sector 2, ring 0 with low health"
        );
        // A target seen in neither frame, or a unit gone next frame: no label.
        later.order_target = Some(77);
        assert!(raw_action(&map, &now, &me, &obs(1, vec![later.clone()], vec![], &map)).is_none());
        assert!(raw_action(&map, &now, &me, &obs(1, vec![], vec![], &map)).is_none());
        // Idle, whatever was commanded.
        later.order = Order::Idle;
        let a = raw_action(&map, &now, &me, &obs(1, vec![later], vec![], &map)).unwrap();
        assert_eq!(spec.qsr(&a), ActionQsr::IDLE);
        assert_eq!(spec.describe(&ActionQsr::IDLE), "stay idle");

        // The deployment's helpers label candidate points and targets the same way.
        assert_eq!(
            spec.point_label(&now, &me, 50, 200),
            ActionQsr {
                kind: ActionKind::Move,
                sector: 4,
                ring: 1,
                detail: REGION_PP
            }
        );
        assert_eq!(spec.target_label(&now, &me, &z).sector, 2);
        let l = |sector, ring| ActionQsr {
            kind: ActionKind::Move,
            sector,
            ring,
            detail: 0,
        };
        assert_eq!(spec.cn_distance(&l(0, 0), &l(7, 1)), 2); // round the cycle, one ring out
        assert_eq!(spec.cn_distance(&l(2, 0), &l(6, 0)), 4);
        assert_eq!(spec.cn_distance(&l(8, 0), &l(3, 0)), 1); // same point is next to all
        assert_eq!(spec.cn_distance(&l(1, 1), &ActionQsr::IDLE), u32::MAX);
    }
}
