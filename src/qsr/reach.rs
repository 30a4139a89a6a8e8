//! Weapon reach: where a unit stands against a weapon's range — inside it, within a
//! margin outside it (one short dash from being hit or from hitting), or out of it. Read
//! two ways for each slot unit: whether *my* weapon reaches it, and whether *its* weapon
//! reaches me; the second is what a kiting unit's safety rests on.
//!
//! Distances are BW's box distance between the unit boxes (pixels), the distance weapon
//! ranges are compared with (`game::box_distance`, `WeaponType::max_range`).

use super::calculi::{Calculus, Features, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use super::perspective::weapon_range;
use serde::{Deserialize, Serialize};

/// Inside the weapon's range (min range < gap ≤ max range).
pub const IN: u8 = 0;
/// Outside the range by at most the margin.
pub const NEAR: u8 = 1;
/// Farther, no weapon against that target, or inside the minimum range.
pub const OUT: u8 = 2;
/// Number of reach relations.
pub const VALUES: usize = 3;
/// Names of the relations, by value.
pub const NAMES: [&str; VALUES] = ["in", "near", "out"];

/// The reach calculus's one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReachConfig {
    /// How far outside a weapon's range still counts as `near`, pixels (0 = never near).
    pub margin: u32,
}

impl Default for ReachConfig {
    /// 48 px: about what a Zergling closes in the ~9 frames a Vulture stands to fire.
    fn default() -> Self {
        ReachConfig { margin: 48 }
    }
}

impl ReachConfig {
    /// Checks the margin (at most 1024 px); the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.margin > 1024 {
            return Err(format!("reach margin = {}: at most 1024 px", self.margin));
        }
        Ok(())
    }

    /// The reach relation of a target at box distance `gap` (pixels) from a weapon with
    /// `range = Some((min_range, max_range))` (pixels), `None` when the attacker has no
    /// weapon against that target.
    ///
    /// Simplification: inside the minimum range counts as `out` (only a sieged tank has
    /// one in BW, and none of the benchmark maps holds one).
    #[inline]
    pub fn of(&self, gap: i32, range: Option<(i32, i32)>) -> u8 {
        let Some((min, max)) = range else {
            return OUT;
        };
        let gap = gap.max(0);
        if min > 0 && gap <= min {
            OUT
        } else if gap <= max {
            IN
        } else if (gap - max) as i64 <= self.margin as i64 {
            NEAR
        } else {
            OUT
        }
    }

    /// The neighbourhood: a path in – near – out.
    pub fn neighbourhood() -> Neighbourhood {
        Neighbourhood::path(VALUES)
    }

    /// The value names, `in`, `near`, `out`.
    pub fn names() -> Vec<String> {
        NAMES.iter().map(|s| s.to_string()).collect()
    }
}

/// Weapon reach in the perspective: with each enemy slot unit, whether my weapon reaches
/// it (`my_reach`) and whether its weapon reaches me (`its_reach`).
pub struct Reach;

impl Calculus for Reach {
    fn name(&self) -> &'static str {
        "reach"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Enemies)
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        let d = || (ReachConfig::neighbourhood(), ReachConfig::names());
        out.feature(format_args!("my_reach"), VALUES, &d);
        out.feature(format_args!("its_reach"), VALUES, &d);
    }
    #[inline]
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        let (me, o) = (p.me.unit_type, p.other.unit_type);
        qsr.push(cfg.reach.of(p.dist, weapon_range(me, o)));
        qsr.push(cfg.reach.of(p.dist, weapon_range(o, me)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dragoon_range_and_margin() {
        let r = ReachConfig { margin: 32 };
        let dragoon = Some((0, 128));
        assert_eq!(r.of(0, dragoon), IN);
        assert_eq!(r.of(128, dragoon), IN);
        assert_eq!(r.of(129, dragoon), NEAR);
        assert_eq!(r.of(160, dragoon), NEAR);
        assert_eq!(r.of(161, dragoon), OUT);
        assert_eq!(r.of(5, None), OUT, "no weapon against the target");
        assert_eq!(ReachConfig { margin: 0 }.of(129, dragoon), OUT);
    }

    #[test]
    fn melee_range_and_minimum_range() {
        let r = ReachConfig::default();
        // A Zergling's 15 px melee range: touching boxes are in reach.
        assert_eq!(r.of(0, Some((0, 15))), IN);
        assert_eq!(r.of(40, Some((0, 15))), NEAR);
        // A sieged tank (min 64, max 384): too close is out.
        assert_eq!(r.of(30, Some((64, 384))), OUT);
        assert_eq!(r.of(100, Some((64, 384))), IN);
    }

    #[test]
    fn config_checks_and_loads_with_defaults() {
        assert!(
            ReachConfig { margin: 2000 }
                .validate()
                .unwrap_err()
                .contains("margin")
        );
        let c: ReachConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, ReachConfig::default());
        assert_eq!(
            ReachConfig::neighbourhood().distance(IN as usize, OUT as usize),
            2
        );
    }
}
