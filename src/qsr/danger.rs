//! Danger: for each star sector (in the perspective's frame), whether one step that way
//! would put the unit within reach of an enemy slot unit. Reach is the enemy's weapon
//! range against us plus the distance it closes in a few frames at its top speed, between
//! the unit boxes. This is the expert's danger field made qualitative. The expert moves
//! between shots to the candidate point with the least danger; a star, a ring and QTC per
//! enemy say where the enemies are, not where it is safe to step. A learner that has only
//! those gets the direction of its move wrong in a quarter of the fight frames
//! (docs/experiments/the-fall-of-the-empire.md).
//!
//! Simplifications: only the enemy slot units count (the k nearest, as for the other
//! per-enemy relations, so that a learner's view gives the same values as the whole
//! observation), the step is straight from the unit's centre along the sector's centre
//! direction, and walls are ignored (the `clearance` calculus says where they are).

use super::calculi::{Calculus, Features, Own, Scope};
use super::config::Config;
use super::frame::Axis;
use super::neighbourhood::Neighbourhood;
use super::star::StarConfig;
use crate::game::{Rect, UnitState, box_distance};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// No enemy slot unit reaches the stepped-to point.
pub const CLEAR: u8 = 0;
/// Some enemy slot unit reaches it.
pub const DANGER: u8 = 1;
/// Number of values.
pub const VALUES: usize = 2;
/// Most sectors that get a danger feature (the star calculus's finest is 64).
pub const MAX_SECTORS: usize = 64;

/// The danger calculus's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct DangerConfig {
    /// Length of the step, pixels.
    pub step: u32,
    /// Frames of the enemy's approach that count, at its top speed.
    pub horizon: u32,
}

impl Default for DangerConfig {
    /// 48 px, about 10 frames of a Dragoon's walk and the middle of the move labels' first
    /// ring; 8 frames, about a Dragoon's stop to fire (7 frames of animation) or a
    /// Vulture's turn.
    fn default() -> Self {
        DangerConfig {
            step: 48,
            horizon: 8,
        }
    }
}

impl DangerConfig {
    /// Whether this is the default (for `skip_serializing_if`: model files without the
    /// calculus stay as they were).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks 0 < step ≤ 512 px and horizon ≤ 120 frames; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.step == 0 || self.step > 512 {
            return Err(format!("danger step = {}: need 1..=512 px", self.step));
        }
        if self.horizon > 120 {
            return Err(format!(
                "danger horizon = {}: at most 120 frames",
                self.horizon
            ));
        }
        Ok(())
    }

    pub fn names() -> Vec<String> {
        ["clear", "danger"].map(String::from).to_vec()
    }

    pub fn neighbourhood() -> Neighbourhood {
        Neighbourhood::path(VALUES)
    }

    /// The value of sector `s` of `star` in the frame `axis` for unit `me`, against the
    /// enemies `threats`. No allocation.
    pub fn of<'a>(
        &self,
        me: &UnitState,
        threats: impl IntoIterator<Item = &'a UnitState>,
        star: &StarConfig,
        axis: &Axis,
        s: usize,
    ) -> u8 {
        let rad = axis
            .bearing(super::clearance::sector_centre(star, s))
            .to_radians();
        let to = Vector2::new(rad.cos(), rad.sin()) * self.step as f64;
        let at = Rect::unit_box(
            me.unit_type,
            me.x + to.x.round() as i32,
            me.y + to.y.round() as i32,
        );
        for e in threats {
            let Some((_, range)) = super::perspective::weapon_range(e.unit_type, me.unit_type)
            else {
                continue;
            };
            let d = e.unit_type.data();
            let closes = if d.building {
                0.0
            } else {
                d.top_speed() * self.horizon as f64
            };
            if box_distance(&at, &e.bbox()) as f64 <= range as f64 + closes {
                return DANGER;
            }
        }
        CLEAR
    }
}

/// Danger in the perspective: for each star sector (up to [`MAX_SECTORS`]), whether a step
/// along it comes within an enemy slot unit's reach (`danger.s<k>`).
pub struct Danger;

impl Calculus for Danger {
    fn name(&self) -> &'static str {
        "danger"
    }
    fn scope(&self) -> Scope {
        Scope::Around
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        for s in 0..cfg.star.sectors().min(MAX_SECTORS) {
            out.feature(format_args!("danger.s{s}"), VALUES, &|| {
                (DangerConfig::neighbourhood(), DangerConfig::names())
            });
        }
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        for s in 0..cfg.star.sectors().min(MAX_SECTORS) {
            qsr.push(cfg.danger.of(u.me, u.slot_enemies(), &cfg.star, u.axis, s));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;

    #[test]
    fn a_zealot_to_the_east_makes_the_east_dangerous_and_the_west_clear() {
        let me = UnitState::new(1, UnitType::ProtossDragoon, 0, 300, 300);
        // A Zealot 80 px east: range 15 px, 4 px/frame × 8 frames = 47 px of reach.
        let z = UnitState::new(7, UnitType::ProtossZealot, 1, 380, 300);
        let c = DangerConfig::default();
        let s = StarConfig::Sectors(4); // centres at 45°, 135°, 225°, 315° (y down)
        let of = |axis: &Axis, k| c.of(&me, [&z], &s, axis, k);
        // South-east and north-east step towards it; south-west and north-west away.
        assert_eq!(of(&Axis::Map, 0), DANGER);
        assert_eq!(of(&Axis::Map, 3), DANGER);
        assert_eq!(of(&Axis::Map, 1), CLEAR);
        assert_eq!(of(&Axis::Map, 2), CLEAR);
        // In the frame facing it the same danger is in the sectors on either side of 0.
        let toward = Axis::Toward(80, 0);
        assert_eq!(of(&toward, 0), DANGER);
        assert_eq!(of(&toward, 1), CLEAR);
        // No horizon: only its 15 px range counts, and a 48 px step stays clear of it.
        let now = DangerConfig { horizon: 0, ..c };
        assert_eq!(now.of(&me, [&z], &s, &Axis::Map, 0), CLEAR);
        // A Hydralisk reaches 128 px: every direction is within its reach from 100 px.
        let h = UnitState::new(8, UnitType::ZergHydralisk, 1, 400, 300);
        assert!((0..4).all(|k| c.of(&me, [&h], &s, &Axis::Map, k) == DANGER));
        // No enemy, no danger; a bad config names its field.
        assert_eq!(c.of(&me, [], &s, &Axis::Map, 0), CLEAR);
        assert!(
            DangerConfig { step: 0, ..c }
                .validate()
                .unwrap_err()
                .contains("step")
        );
        assert!(c.validate().is_ok());
    }
}
