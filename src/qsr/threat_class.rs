//! Threat class: what kind of threat an enemy slot unit is to the unit itself, from the
//! two unit types alone — whether the unit outranges it (its weapon's range against us is
//! more than 32 px shorter than ours against it: a melee or short-range enemy) and whether
//! it is about as fast or faster (top speed at least 95 % of ours). These are the two
//! tests the expert's hit-and-run decides on (`agents::expert::Threat::outranged_by`,
//! `outruns`): melee enemies faster than a Dragoon (Zerglings) are fought standing, slower
//! ones (Zealots) kited, ranged ones (Marines, Hydralisks) traded shots with; a star, ring
//! and health cannot tell a Zergling from a Marine. Simplification: the types' base
//! figures (no Stim, no upgrades, not the seen speed).

use super::calculi::{Calculus, Features, Pair, Scope, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::UnitType;

/// Outranged by us and at least as fast: a chaser (Zerglings against a Dragoon).
pub const CHASER: u8 = 0;
/// Outranged by us and slower: kiteable (Zealots, Firebats against a Dragoon).
pub const KITEABLE: u8 = 1;
/// Not outranged and at least as fast.
pub const FAST_GUNNER: u8 = 2;
/// Not outranged and slower: shots are traded (Marines, Hydralisks against a Dragoon).
pub const GUNNER: u8 = 3;
/// No weapon that hits us.
pub const HARMLESS: u8 = 4;
/// Number of relations (an empty slot is one more value).
pub const VALUES: usize = 5;
/// Names of the relations, by value.
pub const NAMES: [&str; VALUES] = ["chaser", "kiteable", "fast_gunner", "gunner", "harmless"];

/// The threat class of a unit of type `enemy` to a unit of type `me`.
pub fn of(me: UnitType, enemy: UnitType) -> u8 {
    let (m, e) = (me.data(), enemy.data());
    let Some(theirs) = e.weapon_against(m) else {
        return HARMLESS;
    };
    let ours = m.weapon_against(e).map_or(0, |w| w.max_range);
    let outranged = theirs.max_range + 32 < ours;
    let fast = !e.building && e.top_speed() >= 0.95 * m.top_speed();
    match (outranged, fast) {
        (true, true) => CHASER,
        (true, false) => KITEABLE,
        (false, true) => FAST_GUNNER,
        (false, false) => GUNNER,
    }
}

/// The neighbourhood: the two tests form a square (chaser – kiteable – gunner –
/// fast gunner – chaser), harmless next to the kiteable and the gunner (the slow ones).
pub fn neighbourhood() -> Neighbourhood {
    Neighbourhood::from_edges(VALUES, &[(0, 1), (1, 3), (3, 2), (2, 0), (4, 1), (4, 3)])
}

/// The value names.
pub fn names() -> Vec<String> {
    NAMES.iter().map(|s| s.to_string()).collect()
}

/// The threat class in the perspective: of each enemy slot unit.
pub struct Threat;

impl Calculus for Threat {
    fn name(&self) -> &'static str {
        "threat"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Enemies)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("threat"), VALUES, &|| {
            (neighbourhood(), names())
        });
    }
    #[inline]
    fn pair(&self, _cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        qsr.push(of(p.me.unit_type, p.other.unit_type));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_a_dragoon_faces_on_fall_of_the_empire() {
        let d = UnitType::ProtossDragoon;
        assert_eq!(of(d, UnitType::ZergZergling), CHASER);
        assert_eq!(of(d, UnitType::ProtossZealot), KITEABLE);
        assert_eq!(of(d, UnitType::TerranFirebat), KITEABLE);
        assert_eq!(of(d, UnitType::TerranMarine), GUNNER);
        assert_eq!(of(d, UnitType::ZergHydralisk), GUNNER);
        // As fast as us counts as fast (the expert's `outruns`: at least 95 % of our speed).
        assert_eq!(of(d, UnitType::ProtossDragoon), FAST_GUNNER);
        // A Vulture outruns Zerglings: they are kiteable for it.
        assert_eq!(
            of(UnitType::TerranVulture, UnitType::ZergZergling),
            KITEABLE
        );
        assert_eq!(names().len(), VALUES);
        assert_eq!(neighbourhood().with_empty().len(), VALUES + 1);
    }

    #[test]
    fn the_perspective_gives_each_enemy_slot_its_class_only_when_on() {
        use crate::game::{MapInfo, Observation, UnitState};
        use crate::qsr::{Config, Perspective, PerspectiveBuf};
        let obs = Observation {
            frame: 0,
            player: 0,
            map: std::sync::Arc::new(MapInfo::open("t", 640, 640)),
            own: vec![UnitState::new(1, UnitType::ProtossDragoon, 0, 100, 100)],
            enemies: vec![
                UnitState::new(7, UnitType::ZergZergling, 1, 140, 100),
                UnitState::new(8, UnitType::TerranMarine, 1, 300, 100),
            ],
            score: Default::default(),
        };
        let mut cfg = Config {
            k_enemies: 3,
            ..Config::default()
        };
        assert!(!cfg.calculi.is_on("threat"), "off by default");
        let off = cfg.feature_names(&[]);
        assert!(!off.iter().any(|n| n.ends_with(".threat")));
        cfg.calculi.set("threat", true);
        let names = cfg.feature_names(&[]);
        assert_eq!(
            names.len(),
            off.len() + 3,
            "one per enemy slot, none for allies"
        );
        let mut buf = PerspectiveBuf::default();
        Perspective::compute_into(&cfg, &obs, 1, &mut buf).unwrap();
        let at = |n: &str| buf.qsr[names.iter().position(|x| x == n).unwrap()];
        assert_eq!(at("enemy0.threat"), CHASER);
        assert_eq!(at("enemy1.threat"), GUNNER);
        assert_eq!(at("enemy2.threat"), VALUES as u8, "empty slot");
    }
}
