//! What one player sees in one frame.

use super::{MapInfo, PlayerId, UnitState};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Frames per second of Brood War at "Fastest" speed (42 ms per frame).
pub const FRAMES_PER_SECOND: f64 = 23.81;

/// A player's running score.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Score {
    /// Enemy units this player has killed.
    pub kills: u32,
    /// Own units this player has lost.
    pub losses: u32,
}

/// One player's view of one frame: its own units, the enemies it can see (fog of war
/// applied) and its score. The map is shared, not copied, between frames; it is not
/// serialised with each frame (traces and the wire protocol send it once).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Frame number from the start of the episode.
    pub frame: u32,
    /// The observing player.
    pub player: PlayerId,
    #[serde(skip)]
    pub map: Arc<MapInfo>,
    /// The player's own units.
    pub own: Vec<UnitState>,
    /// Enemy units within sight range of the player's units.
    pub enemies: Vec<UnitState>,
    pub score: Score,
}

impl Observation {
    /// An own unit by id.
    pub fn own_unit(&self, id: super::UnitId) -> Option<&UnitState> {
        self.own.iter().find(|u| u.id == id)
    }
    /// A visible enemy by id.
    pub fn enemy(&self, id: super::UnitId) -> Option<&UnitState> {
        self.enemies.iter().find(|u| u.id == id)
    }
}
