//! One unit in one frame, as a player sees it (BWAPI's `Unit` accessors).

use super::UnitType;
use serde::{Deserialize, Serialize};

/// Identifies a unit for the whole episode (BWAPI's `getID`).
pub type UnitId = u32;

/// A player slot: 0 and 1 in the benchmark maps.
pub type PlayerId = u8;

/// A position in pixels (y points down, as in StarCraft).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Position {
    pub x: i32,
    pub y: i32,
}

impl Position {
    pub const fn new(x: i32, y: i32) -> Self {
        Position { x, y }
    }
}

/// What a unit is currently doing (a subset of BWAPI's `Order`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Order {
    /// No order: the unit stands and acquires enemies that come within weapon range
    /// (BWAPI `PlayerGuard` / `Stop`).
    #[default]
    Idle,
    /// Moving to `order_position`, ignoring enemies.
    Move,
    /// Attacking `order_target` (approaching it first if out of range).
    AttackUnit,
    /// Walking to `order_position` and engaging enemies met on the way.
    AttackMove,
    /// Holding position: standing, firing at enemies within weapon range, never chasing.
    Hold,
    /// Patrolling: attack-moving to `order_position`, then back, and so on.
    Patrol,
}

/// The state of one unit in one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitState {
    pub id: UnitId,
    #[serde(rename = "type")]
    pub unit_type: UnitType,
    pub player: PlayerId,
    /// Centre of the unit, pixels.
    pub x: i32,
    pub y: i32,
    /// Velocity, pixels per frame.
    #[serde(default)]
    pub vx: f64,
    #[serde(default)]
    pub vy: f64,
    /// Facing, radians, 0 = east, growing clockwise on screen (y down), as BWAPI's `getAngle`.
    #[serde(default)]
    pub angle: f64,
    /// Hit points left.
    pub hp: i32,
    /// Shields left.
    #[serde(default)]
    pub shields: i32,
    /// Frames until the ground weapon is ready again (0 = ready).
    #[serde(default)]
    pub cooldown: i32,
    /// True while the unit plays its attack animation (BWAPI `isAttackFrame`).
    #[serde(default)]
    pub attacking: bool,
    #[serde(default)]
    pub order: Order,
    /// Target unit of the current order, if any.
    #[serde(default)]
    pub order_target: Option<UnitId>,
    /// Target position of the current order, if any, pixels.
    #[serde(default)]
    pub order_position: Option<Position>,
    /// Whether the observing player can see the unit this frame.
    #[serde(default = "yes")]
    pub visible: bool,
}

fn yes() -> bool {
    true
}

impl UnitState {
    /// A unit of type `unit_type` at (x, y) pixels: full hit points and shields, weapon
    /// ready, standing still, idle and visible.
    pub fn new(id: UnitId, unit_type: UnitType, player: PlayerId, x: i32, y: i32) -> Self {
        let d = unit_type.data();
        UnitState {
            id,
            unit_type,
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

    pub fn position(&self) -> Position {
        Position::new(self.x, self.y)
    }

    /// Hit points plus shields.
    pub fn health(&self) -> i32 {
        self.hp + self.shields
    }

    /// Hit points plus shields as a fraction of their maximum, 0..=1.
    pub fn health_fraction(&self) -> f64 {
        let max = self.unit_type.data().max_health();
        if max <= 0 {
            0.0
        } else {
            (self.health() as f64 / max as f64).clamp(0.0, 1.0)
        }
    }

    /// The unit box in pixels, both edges inclusive (BWAPI's getLeft..getRight).
    pub fn bbox(&self) -> super::Rect {
        super::Rect::unit_box(self.unit_type, self.x, self.y)
    }

    /// Whether the ground weapon is ready to fire.
    pub fn weapon_ready(&self) -> bool {
        self.cooldown <= 0
    }

    /// How far the unit's facing is from the direction to (tx, ty), radians (0..π).
    pub fn facing_error(&self, tx: i32, ty: i32) -> f64 {
        let want = ((ty - self.y) as f64).atan2((tx - self.x) as f64);
        let delta = (want - self.angle).rem_euclid(std::f64::consts::TAU);
        delta.min(std::f64::consts::TAU - delta)
    }
}
