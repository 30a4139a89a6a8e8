//! Commands a player gives its units (BWAPI's `UnitCommand` subset).

use super::{Position, UnitId};
use serde::{Deserialize, Serialize};

/// One command for one unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Command {
    /// Move to a point (pixels), ignoring enemies.
    Move { unit: UnitId, x: i32, y: i32 },
    /// Attack one enemy unit.
    Attack { unit: UnitId, target: UnitId },
    /// Stop: drop the current order and stand (the unit still acquires targets in range).
    Stop { unit: UnitId },
    /// Attack-move to a point (pixels): walk and engage enemies met on the way.
    AttackMove { unit: UnitId, x: i32, y: i32 },
    /// Hold position (BWAPI `holdPosition`): stop and fire at enemies within weapon range,
    /// never walking after them.
    Hold { unit: UnitId },
    /// Patrol (BWAPI `patrol`): attack-move to a point (pixels), then back to where the
    /// order was given, and so on, engaging enemies met on the way.
    Patrol { unit: UnitId, x: i32, y: i32 },
}

impl Command {
    /// The unit the command is for.
    pub fn unit(&self) -> UnitId {
        match *self {
            Command::Move { unit, .. }
            | Command::Attack { unit, .. }
            | Command::Stop { unit }
            | Command::AttackMove { unit, .. }
            | Command::Hold { unit }
            | Command::Patrol { unit, .. } => unit,
        }
    }

    /// The target point of a move, attack-move or patrol.
    pub fn point(&self) -> Option<Position> {
        match *self {
            Command::Move { x, y, .. }
            | Command::AttackMove { x, y, .. }
            | Command::Patrol { x, y, .. } => Some(Position::new(x, y)),
            _ => None,
        }
    }
}
