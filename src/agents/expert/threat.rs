//! The expert's model of danger: how far each visible enemy's weapon reaches, how fast it
//! closes in, and from that how dangerous it is for one of our units to stand at a point.

use crate::game::{Rect, UnitState, UnitType, box_distance};

/// Whom an enemy is after, from its order target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aim {
    /// The unit we are deciding for.
    Us,
    /// Another of our units: it will not shoot us unless it changes its mind.
    Other,
    /// Nobody yet: it will take whoever comes near.
    Free,
}

impl Aim {
    /// How much of its danger counts for us.
    pub fn weight(self) -> f64 {
        match self {
            Aim::Us => 1.0,
            Aim::Free => 0.8,
            Aim::Other => 0.3,
        }
    }
}

/// An enemy seen as a threat to one of our unit types.
#[derive(Clone, Copy, Debug)]
pub struct Threat {
    pub id: u32,
    pub x: i32,
    pub y: i32,
    pub bbox: Rect,
    /// Weapon range against us, pixels between boxes.
    pub range: i32,
    /// Closing speed, pixels per frame (top speed, or what it was seen moving at if more:
    /// the map may give it a speed upgrade).
    pub speed: f64,
    /// Damage per frame it deals to us (after size and armour), hit points.
    pub dpf: f64,
    /// Hit points plus shields left.
    pub health: i32,
    pub aim: Aim,
}

impl Threat {
    /// The threat `enemy` poses to a unit of type `ours`; `None` if it cannot attack it.
    pub fn new(enemy: &UnitState, ours: UnitType, aim: Aim) -> Option<Threat> {
        let ed = enemy.unit_type.data();
        let od = ours.data();
        let w = ed.weapon_against(od)?;
        let seen = (enemy.vx * enemy.vx + enemy.vy * enemy.vy).sqrt();
        let speed = if ed.building {
            0.0
        } else {
            ed.top_speed().max(seen)
        };
        // Per hit: shields take it whole, hit points after armour and size (bw_units.md).
        let on_hp = ((w.damage - od.armor).max(0) * w.damage_type.size_multiplier_256(od.size))
            as f64
            / 256.0;
        let per_hit = if od.shields > 0 {
            (w.damage as f64 + on_hp.max(0.5)) / 2.0
        } else {
            on_hp.max(0.5)
        };
        Some(Threat {
            id: enemy.id,
            x: enemy.x,
            y: enemy.y,
            bbox: enemy.bbox(),
            range: w.max_range,
            speed,
            dpf: per_hit * ed.hits.max(1) as f64 / w.cooldown.max(1) as f64,
            health: enemy.health(),
            aim,
        })
    }

    /// Gap in pixels between our unit of type `t` standing at (x, y) and this enemy.
    pub fn gap(&self, t: UnitType, x: i32, y: i32) -> i32 {
        box_distance(&Rect::unit_box(t, x, y), &self.bbox)
    }

    /// Whether this enemy could hit our unit at gap `gap` within `frames` frames.
    pub fn reaches(&self, gap: i32, frames: f64) -> bool {
        gap as f64 <= self.range as f64 + self.speed * frames
    }

    /// Whether a unit as fast as `our_speed` (pixels per frame) cannot run from this
    /// enemy: kiting a faster enemy only gives it free hits, so we stand and fight it.
    pub fn outruns(&self, our_speed: f64) -> bool {
        self.speed >= 0.95 * our_speed
    }

    /// Whether this is a melee (or short-range) enemy for a unit whose own range is
    /// `our_range`: one we can outrange and so should never let close.
    pub fn outranged_by(&self, our_range: i32) -> bool {
        self.range + 32 < our_range
    }
}

/// Danger of standing at a point, from the gap to one threat, given how many frames of
/// its approach to count (`horizon`): about 1 inside its reach (more the deeper), fading
/// smoothly to 0 outside over `soft` pixels. Weighted by the threat's damage rate.
pub fn danger(th: &Threat, gap: i32, horizon: f64, soft: f64) -> f64 {
    let reach = th.range as f64 + th.speed * horizon;
    let depth = (reach - gap as f64) / soft;
    let inside = if depth > 0.0 { depth * 0.5 } else { 0.0 };
    (logistic(depth) + inside) * th.dpf.max(0.05)
}

fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::expert::test_util::unit;

    #[test]
    fn hydralisk_threat_to_a_dragoon() {
        let h = unit(5, UnitType::ZergHydralisk, 1, 300, 100);
        let t = Threat::new(&h, UnitType::ProtossDragoon, Aim::Us).unwrap();
        assert_eq!(t.range, 128);
        assert!((t.speed - 3.71).abs() < 0.01, "26 px per 7-frame walk loop");
        // 10 on shields, (10 - 1) × 100 % on hit points: 9.5 per hit, every 15 frames.
        assert!((t.dpf - 9.5 / 15.0).abs() < 1e-9);
        assert!(!t.outranged_by(128));
        let z = unit(6, UnitType::ZergZergling, 1, 300, 100);
        assert!(
            Threat::new(&z, UnitType::TerranVulture, Aim::Us)
                .unwrap()
                .outranged_by(160)
        );
    }

    #[test]
    fn danger_grows_as_the_enemy_gets_closer() {
        let z = unit(6, UnitType::ZergZergling, 1, 300, 100);
        let t = Threat::new(&z, UnitType::TerranVulture, Aim::Us).unwrap();
        let far = danger(&t, 300, 8.0, 16.0);
        let edge = danger(&t, 60, 8.0, 16.0);
        let near = danger(&t, 10, 8.0, 16.0);
        assert!(far < edge && edge < near, "{far} {edge} {near}");
        assert!(far < 1e-3);
        assert!(
            t.reaches(15, 0.0) && !t.reaches(16, 0.0) && t.reaches(58, 8.0) && !t.reaches(60, 8.0)
        );
    }
}
