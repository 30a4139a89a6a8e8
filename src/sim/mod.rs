//! The emulator: a headless, deterministic Brood War micro-combat simulator at 23.81
//! frames per second, and the scenarios of the map files.
//!
//! * [`World`] — units in 1/256 px fixed point: orders, movement (top speed,
//!   acceleration, turning), collisions, pathing on the walk grid, weapons and damage.
//! * [`Scenario`] — a validated map file; [`Episode`] — one running game of it with its
//!   script (the runner, `crate::run`, lets agents play it).
//!
//! Where the emulator simplifies Brood War it says so next to the code and in
//! `maps/README.md` (bullet flight only for the weapons whose figures are known, simplified
//! splash, no unit pushing, …).
//!
//! Arithmetic: the emulator keeps Brood War's own integer fixed point (positions and speeds
//! in 1/256 px, acceleration in 1/256 px per frame², headings in 1/256 of a circle, integer
//! damage and cooldowns, a sine table for directions), not the float geometry (nalgebra's
//! rotations) of the QSR frames. Two reasons: integer steps are bit-identical on every
//! platform and compiler, so the same seed replays the same fight exactly (the fingerprint
//! tests pin that), and they are the engine's own arithmetic, so rounding (a speed of
//! 1280/256 px/frame, a halt distance of 14569/256 px) matches StarCraft's instead of
//! approximating it. Floats appear only at the edge, where a unit's state is handed to the
//! agents (`UnitState`'s velocity in px/frame, its angle in radians).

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
pub use world::{ATTACK_ANGLE, CHASE_LEASH, HELP_RANGE, World, WorldStats};
