//! Hand-built units for the agents' unit tests.

use crate::game::{UnitId, UnitState, UnitType};

/// A unit of type `t` at full health with a ready weapon, standing still.
pub fn unit(id: UnitId, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    UnitState::new(id, t, player, x, y)
}
