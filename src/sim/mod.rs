//! The emulator: a headless, deterministic Brood War micro-combat simulator at 23.81
//! frames per second, and the scenarios of the map files.
//!
//! * [`World`] — units in 1/256 px fixed point: orders, movement (top speed,
//!   acceleration, turning), collisions, pathing on the walk grid, weapons and damage.
//! * [`Scenario`] — a validated map file; [`Episode`] — one running game of it with its
//!   script (the runner, `crate::run`, lets agents play it).
//!
//! Where the emulator simplifies Brood War it says so next to the code and in
//! `maps/README.md` (no projectile travel time, simplified splash, no unit pushing, …).

pub mod combat;
pub mod direction;
mod episode;
pub mod grid;
pub mod pathing;
mod scenario;
mod world;

pub use episode::{Episode, EpisodeResult, episode_seed, splitmix64};
pub use scenario::{
    Condition, EndConditions, MapError, MapFile, Placement, PlayerSpec, Reach, Scenario, Scoring,
    Spawn, Trigger, Vision, Wave,
};
pub use world::{ACQUISITION_MARGIN, ATTACK_ANGLE, CHASE_LEASH, World, WorldStats};
