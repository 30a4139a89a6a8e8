//! Replay mode: per frame and per recorded player, what that player's units looked like
//! and which actions the player gave, read from each unit's order, order target and
//! target position (BWAPI has no `getLastCommand` for recorded players).
//!
//! The learning-trace format is not fixed yet; [`write_replay_frame`] writes one JSON line
//! `{"frame", "player", "units", "actions"}` per player and frame, and is the one place to
//! switch to the trace format once it exists.

use crate::convert::{orders, unit_state};
use crate::source::{GameSource, RawUnit};
use qsrmicro::game::{Command, Order, PlayerId, UnitState};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::Write;

/// One recorded player's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayFrame {
    pub frame: u32,
    pub player: PlayerId,
    /// Every known-type unit of the game this frame (own and enemy: a replay has no fog).
    pub units: Vec<UnitState>,
    /// The actions the player gave this frame, as qsrmicro commands.
    pub actions: Vec<Command>,
}

/// What a unit was told, as far as orders show it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Intent {
    order: i32,
    target: Option<u32>,
    position: Option<(i32, i32)>,
}

/// Turns order changes into actions.
///
/// An action is recorded when a unit's (order, order target, target position) differs
/// from the previous frame: `Move` → `move` to the order's position, an attack order →
/// `attack` its target, `AttackMove` → `attack_move`, `HoldPosition` → `hold`, `Patrol` →
/// `patrol` to the order's position, BWAPI's `Stop` → `stop`.
/// Simplifications: a repeated identical click is invisible in orders; an attack a unit
/// acquires by itself (from guard) looks the same as an ordered one; other orders
/// (gather, build, cast …) are not actions here.
#[derive(Debug, Default)]
pub struct ActionTracker {
    last: HashMap<u32, Intent>,
}

impl ActionTracker {
    pub fn new() -> Self {
        Self::default()
    }

    /// The actions visible in `units` this frame, per BWAPI player id.
    pub fn actions(&mut self, units: &[RawUnit]) -> HashMap<i32, Vec<Command>> {
        let mut out: HashMap<i32, Vec<Command>> = HashMap::new();
        let mut seen = HashMap::with_capacity(units.len());
        for u in units {
            let intent = Intent {
                order: u.order,
                target: u.order_target.or(u.target),
                position: u.order_target_position.or(u.target_position),
            };
            seen.insert(u.id, intent);
            if self.last.get(&u.id) == Some(&intent) {
                continue;
            }
            if let Some(cmd) = command_of(u.id, &intent) {
                out.entry(u.player).or_default().push(cmd);
            }
        }
        self.last = seen;
        out
    }
}

fn command_of(unit: u32, i: &Intent) -> Option<Command> {
    if i.order == orders::STOP {
        return Some(Command::Stop { unit });
    }
    match crate::convert::order_of(i.order) {
        Order::Move => i.position.map(|(x, y)| Command::Move { unit, x, y }),
        Order::AttackUnit => i.target.map(|target| Command::Attack { unit, target }),
        Order::AttackMove => i.position.map(|(x, y)| Command::AttackMove { unit, x, y }),
        Order::Hold => Some(Command::Hold { unit }),
        Order::Patrol => i.position.map(|(x, y)| Command::Patrol { unit, x, y }),
        Order::Idle => None,
    }
}

/// Records replay frames: one [`ReplayFrame`] per recorded player with units.
#[derive(Debug, Default)]
pub struct ReplayRecorder {
    tracker: ActionTracker,
    /// Only this BWAPI player, or every playing one.
    pub only_player: Option<i32>,
}

impl ReplayRecorder {
    pub fn new(only_player: Option<i32>) -> Self {
        ReplayRecorder {
            tracker: ActionTracker::new(),
            only_player,
        }
    }

    /// This frame's records.
    pub fn record(&mut self, src: &impl GameSource) -> Vec<ReplayFrame> {
        let raw = src.units();
        let mut actions = self.tracker.actions(&raw);
        let units: Vec<UnitState> = raw.iter().filter_map(|u| unit_state(u).ok()).collect();
        let frame = src.frame().max(0) as u32;
        src.players()
            .iter()
            .filter(|p| !p.neutral && p.participating && (0..=255).contains(&p.id))
            .filter(|p| self.only_player.is_none_or(|o| o == p.id))
            .filter(|p| units.iter().any(|u| i32::from(u.player) == p.id))
            .map(|p| ReplayFrame {
                frame,
                player: p.id as PlayerId,
                units: units.clone(),
                actions: actions.remove(&p.id).unwrap_or_default(),
            })
            .collect()
    }
}

/// Writes one record as a JSON line (to become the learning-trace format).
pub fn write_replay_frame(out: &mut impl Write, rec: &ReplayFrame) -> std::io::Result<()> {
    serde_json::to_writer(&mut *out, rec)?;
    out.write_all(b"\n")
}
