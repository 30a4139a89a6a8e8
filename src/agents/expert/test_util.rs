//! Hand-built units for the agents' unit tests.

use crate::game::{Order, UnitId, UnitState, UnitType};

/// A unit of type `t` at full health with a ready weapon, standing still.
pub fn unit(id: UnitId, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    let d = t.data();
    UnitState {
        id,
        unit_type: t,
        player,
        x,
        y,
        vx: 0.0,
        vy: 0.0,
        angle: 0.0,
        hp: d.hp,
        shields: d.shields,
        cooldown: 0,
        attacking: false,
        order: Order::Idle,
        order_target: None,
        order_position: None,
        visible: true,
    }
}
