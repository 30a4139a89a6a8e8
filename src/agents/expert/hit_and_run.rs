//! How the expert plays one unit type: the numbers of its hit-and-run, derived from the
//! type's data (does it fire on the move? how long does it stand exposed to fire?) with a
//! few tuned weights.

use crate::game::UnitType;

/// Hit-and-run parameters of one of our unit types.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitAndRun {
    /// Fires on the move (Vulture: attack animation 1 frame, and it keeps its momentum
    /// when it fires at what it already faces): it never walks up to attack, it turns
    /// toward what is in range while it runs and shoots once it faces it.
    pub fires_on_move: bool,
    /// Frames the unit is exposed while it fires, before the turn toward its target:
    /// the attack animation (a Vulture, which turns while it runs, also a frame either
    /// side); a unit that stops to fire adds its turn toward the actual target.
    pub exposure: f64,
    /// Frames of enemy approach counted when scoring a point to move to.
    pub horizon: f64,
    /// Radii of the two rings of candidate points, pixels.
    pub rings: [f64; 2],
    /// Minimum distance of a move target, pixels: units with a slow stop (the Vulture,
    /// halt distance 57 px) brake well before their target, so the target is put far
    /// enough ahead to keep top speed.
    pub min_move: f64,
    /// Distance to walls below which a point is penalised, pixels.
    pub want_clearance: f64,
    /// Friends closer than this (centre to centre, pixels) are too close.
    pub spread: f64,
    /// Weight of keeping the current heading (units with acceleration lose speed when
    /// they turn sharply: the Vulture must not zig-zag).
    pub smooth: f64,
    /// Health fraction below which the unit is pulled back rather than trading shots
    /// with ranged enemies, when a healthier friend can take the fire.
    pub pull_back_health: f64,
}

impl HitAndRun {
    /// The profile of unit type `t`.
    pub fn of(t: UnitType) -> HitAndRun {
        let d = t.data();
        let speed = d.top_speed().max(1.0);
        let fires_on_move = d.fires_on_move();
        if fires_on_move {
            HitAndRun {
                fires_on_move,
                exposure: d.attack_frames_first as f64 + 2.0,
                horizon: 30.0,
                rings: [speed * 10.0, speed * 20.0],
                min_move: (d.halt_distance as f64 / 256.0) * 2.5,
                want_clearance: 112.0,
                spread: 48.0,
                smooth: 0.6,
                pull_back_health: 0.0,
            }
        } else {
            HitAndRun {
                fires_on_move,
                exposure: d.attack_frames_first as f64,
                horizon: 6.0,
                rings: [speed * 8.0, speed * 16.0],
                min_move: speed * 8.0,
                want_clearance: 24.0,
                spread: (d.width().max(d.height()) as f64) * 3.0,
                smooth: 0.0,
                pull_back_health: 0.45,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vulture_fires_on_the_move_dragoon_stops() {
        let v = HitAndRun::of(UnitType::TerranVulture);
        assert!(v.fires_on_move);
        assert!(v.min_move > 100.0, "{}", v.min_move);
        let d = HitAndRun::of(UnitType::ProtossDragoon);
        assert!(!d.fires_on_move);
        // 7 frames of animation (the turn is added per target).
        assert!((d.exposure - 7.0).abs() < 1e-9);
        assert!((v.exposure - 3.0).abs() < 1e-9);
    }
}
