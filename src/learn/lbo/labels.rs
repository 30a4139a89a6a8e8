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

use crate::game::{Command, MapInfo, Observation, Order, Position, UnitId, UnitState};
use crate::qsr::FrameRefs;
pub use crate::qsr::action_label::{
    ActionKind, ActionQsr, ActionSpec, REGION_DR, REGION_PO, REGION_PP, RawAction, changes_kind,
    health_word, region_of, starts_or_stops,
};
use crate::qsr::action_label::{attack_action, move_action};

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
        // The action vocabulary has no hold or patrol: they label as standing and
        // attack-moving.
        Order::Idle | Order::Hold => Some(RawAction::default()),
        Order::Move => point(ActionKind::Move).or(Some(RawAction::default())),
        Order::AttackMove | Order::Patrol => {
            point(ActionKind::AttackMove).or(Some(RawAction::default()))
        }
        Order::AttackUnit => {
            let id = later.order_target?;
            let target = obs.enemy(id).or_else(|| next.enemy(id))?;
            Some(attack_action(me, target))
        }
    }
}

pub use crate::trace::LABELS_COMMANDS;

/// Frames a labeller's move stays the label of a unit still walking without a new command
/// (the expert re-issues a move it still wants only every few frames; 8 > its 6).
pub const LABEL_MOVE_MEMORY: u32 = 8;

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
                    Command::AttackMove { x, y, .. } | Command::Patrol { x, y, .. } => Some(
                        move_action(map, me, ActionKind::AttackMove, Position::new(x, y)),
                    ),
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
                    (Order::Idle | Order::Hold, _) => Some(RawAction::default()),
                    (Order::Move | Order::AttackMove | Order::Patrol, _) => {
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
