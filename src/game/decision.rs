//! What an agent saw and chose for one unit in one frame, as plain data for a viewer (the
//! browser UI's decision overlay, `qsrmicro ui --spectate learned:MODEL`): the reference
//! frame its star sectors and rings were taken in, the predicted action QSR, the candidate
//! move points it sampled and the one it picked, or the enemy it matched. Agents fill
//! these only when asked ([`super::Agent::set_explaining`]), so explaining costs nothing
//! in play.

use super::{Position, UnitId};
use serde::{Deserialize, Serialize};

/// One unit's decision in one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// Game frame the decision was made on.
    pub frame: u32,
    pub unit: UnitId,
    /// The unit's centre when it decided, pixels: the centre of the sectors and rings.
    pub x: i32,
    pub y: i32,
    /// The reference frame of the star sectors: `map`, `enemy`, `facing` or `handed`.
    pub reference: String,
    /// Where sector 0 starts in this decision, degrees clockwise from east on screen.
    pub axis_degrees: f64,
    /// Sectors count counter-clockwise on screen (the handed frame, reflected).
    pub reflected: bool,
    /// Number of equal star sectors; sector k covers [k, k + 1) × 360° / `sectors` from
    /// the axis, clockwise (counter-clockwise when `reflected`).
    pub sectors: u8,
    /// Ring boundaries of the predicted kind of action, pixels (ring k lies between
    /// boundaries k − 1 and k; the last ring is open-ended). Empty for idle.
    pub rings: Vec<u32>,
    /// What a ring's distance is measured between: `centre` (a move: the unit's centre
    /// to the point) or `box` (an attack: the unit's box to the target's box).
    pub ring_measure: String,
    /// The predicted action QSR as the model's class value (`move_s3_r1_g0`).
    pub action: String,
    /// The same in words ("move to the point in sector 3, ring 1").
    pub words: String,
    /// The predicted kind: `idle`, `move`, `attack_move` or `attack`.
    pub kind: String,
    /// The predicted sector (`sectors` = "on the spot") and ring.
    pub sector: u8,
    pub ring: u8,
    /// The model's confidence in the prediction, 0 to 1.
    pub confidence: f32,
    /// What became of the prediction.
    pub outcome: Outcome,
    /// The walkable candidate points sampled for a move (none unless one was sampled).
    pub candidates: Vec<Candidate>,
    /// The candidate the move went to.
    pub picked: Option<Position>,
    /// The enemy matched to a predicted attack.
    pub target: Option<UnitId>,
    /// Conceptual-neighbourhood distance of the command given to the prediction (0 =
    /// exact), when one was given.
    pub distance: Option<u32>,
}

/// A sampled move point and whether it is among those nearest the prediction (the ones
/// the selection function picks from).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Candidate {
    pub x: i32,
    pub y: i32,
    pub nearest: bool,
}

/// What the realisation did with a predicted action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The unit's current order already realises it: no command.
    #[default]
    Kept,
    /// A guard kept the current order (an attack animation, a pending shot, a move hold).
    Guarded,
    /// A move (or attack-move) to the picked point.
    Moved,
    /// An attack on the matched target (or the same attack re-issued to fire now).
    Attacked,
    /// A move onto the matched target until the unit faces it (it then fires on the move).
    Steered,
    /// A stop.
    Stopped,
    /// No walkable candidate point, or no visible enemy to attack.
    Unrealised,
}
