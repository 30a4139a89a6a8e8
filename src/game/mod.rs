//! The shared vocabulary of every stage: unit types and their data, the state of a unit,
//! what a player observes, the commands it gives, and the map.
//!
//! These are plain data types with serde; the emulator, the wire protocol, traces and
//! agents all speak them, so an agent cannot tell the emulator from StarCraft.

mod agent;
mod command;
mod decision;
mod distance;
mod map;
mod observation;
pub(crate) mod route;
mod seed;
mod state;
mod unit_type;

pub use agent::{Agent, EpisodeInfo};
pub use command::Command;
pub use decision::{Candidate, Decision, Outcome};
pub use distance::{approx_distance, box_distance, box_gaps};
pub use map::{BUILD_TILE, MapInfo, Rect, Region, WALK_TILE, WalkGrid, segment_samples};
pub use observation::{FRAMES_PER_SECOND, Observation, Score};
pub use route::{
    FlowField, GoalRoutes, HEADING_LOOKAHEAD, MAX_ROUTE_CLEARANCE, TURN_DEGREES, Turn,
    clearance_for_extent, goal_player, needed_clearance,
};
pub use seed::splitmix64;
pub use state::{Order, PlayerId, Position, UnitId, UnitState};
pub use unit_type::{
    DamageType, Race, Splash, UnitSize, UnitType, UnitTypeData, UnknownUnitType, WeaponType,
};
