//! Aim: whom an enemy slot unit is after, read from its order target — me, nobody yet,
//! or another of my units. The expert weighs an enemy's danger by it and ignores, when it
//! stands to fire, an enemy busy with a friend (`agents::expert::Aim`). Star, ring, QTC
//! and health cannot tell a Zealot running at me from one running past me at a friend.
//! BWAPI shows the same thing as `Unit::getOrderTarget` (or `getTarget`) of a visible
//! enemy.

use super::calculi::{Calculus, Features, Pair, Scope, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::{UnitId, UnitState};

/// Its order target is the unit itself.
pub const ME: u8 = 0;
/// No unit as its order target (idle, moving, or an order without a target).
pub const FREE: u8 = 1;
/// Another unit as its order target.
pub const OTHER: u8 = 2;
/// Number of relations (an empty slot is one more value).
pub const VALUES: usize = 3;
/// Names of the relations, by value.
pub const NAMES: [&str; VALUES] = ["me", "free", "other"];

/// The aim of `enemy` as seen by the unit `me`.
#[inline]
pub fn of(me: UnitId, enemy: &UnitState) -> u8 {
    match enemy.order_target {
        Some(t) if t == me => ME,
        Some(_) => OTHER,
        None => FREE,
    }
}

/// The neighbourhood: a path me – free – other (a free enemy may turn to either).
pub fn neighbourhood() -> Neighbourhood {
    Neighbourhood::path(VALUES)
}

/// The value names.
pub fn names() -> Vec<String> {
    NAMES.iter().map(|s| s.to_string()).collect()
}

/// Aim in the perspective: of each enemy slot unit.
pub struct Aim;

impl Calculus for Aim {
    fn name(&self) -> &'static str {
        "aim"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Enemies)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("aim"), VALUES, &|| (neighbourhood(), names()));
    }
    #[inline]
    fn pair(&self, _cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        qsr.push(of(p.me.id, p.other));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, Observation, UnitType};
    use crate::qsr::{Config, Perspective, PerspectiveBuf};

    #[test]
    fn an_order_target_is_me_another_or_nobody() {
        let mut z = UnitState::new(7, UnitType::ProtossZealot, 1, 140, 100);
        assert_eq!(of(1, &z), FREE);
        z.order_target = Some(1);
        assert_eq!(of(1, &z), ME);
        assert_eq!(of(2, &z), OTHER);
        assert_eq!(names().len(), VALUES);
        assert_eq!(neighbourhood().with_empty().len(), VALUES + 1);
    }

    #[test]
    fn the_perspective_gives_each_enemy_slot_its_aim_only_when_on() {
        let mut at_me = UnitState::new(7, UnitType::ProtossZealot, 1, 140, 100);
        at_me.order_target = Some(1);
        let mut at_friend = UnitState::new(8, UnitType::ProtossZealot, 1, 200, 100);
        at_friend.order_target = Some(2);
        let obs = Observation {
            frame: 0,
            player: 0,
            map: std::sync::Arc::new(MapInfo::open("t", 640, 640)),
            own: vec![
                UnitState::new(1, UnitType::ProtossDragoon, 0, 100, 100),
                UnitState::new(2, UnitType::ProtossDragoon, 0, 240, 100),
            ],
            enemies: vec![
                at_me,
                at_friend,
                UnitState::new(9, UnitType::TerranMarine, 1, 400, 100),
            ],
            score: Default::default(),
        };
        let mut cfg = Config {
            k_enemies: 4,
            ..Config::default()
        };
        assert!(!cfg.calculi.is_on("aim"), "off by default");
        let off = cfg.feature_names(&[]);
        assert!(!off.iter().any(|n| n.ends_with(".aim")));
        cfg.calculi.set("aim", true);
        let names = cfg.feature_names(&[]);
        assert_eq!(
            names.len(),
            off.len() + 4,
            "one per enemy slot, none for allies"
        );
        let mut buf = PerspectiveBuf::default();
        Perspective::compute_into(&cfg, &obs, 1, &mut buf).unwrap();
        let at = |n: &str| buf.qsr[names.iter().position(|x| x == n).unwrap()];
        assert_eq!(at("enemy0.aim"), ME);
        assert_eq!(at("enemy1.aim"), OTHER);
        assert_eq!(at("enemy2.aim"), FREE);
        assert_eq!(at("enemy3.aim"), VALUES as u8, "empty slot");
        // From the friend's side the same Zealots aim the other way round.
        Perspective::compute_into(&cfg, &obs, 2, &mut buf).unwrap();
        let at = |n: &str| buf.qsr[names.iter().position(|x| x == n).unwrap()];
        assert_eq!(
            at("enemy0.aim"),
            ME,
            "the nearest to unit 2 is the one after it"
        );
        assert_eq!(at("enemy1.aim"), OTHER);
    }
}
