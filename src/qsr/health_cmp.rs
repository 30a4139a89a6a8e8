//! Health comparison: whether a slot unit is weaker, about as healthy, or healthier than
//! the unit itself — hit points plus shields as percentages of their maxima, "similar"
//! within a tolerance. The expert pulls a hurt Dragoon back while a healthier friend takes
//! the fire; two separate health bins say that only through a combination of features.

use super::calculi::{Calculus, Features, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use serde::{Deserialize, Serialize};

/// The other unit is less healthy by more than the tolerance.
pub const WEAKER: u8 = 0;
/// Within the tolerance.
pub const SIMILAR: u8 = 1;
/// The other unit is healthier by more than the tolerance.
pub const HEALTHIER: u8 = 2;
/// Number of relations.
pub const VALUES: usize = 3;
/// Names of the relations, by value.
pub const NAMES: [&str; VALUES] = ["weaker", "similar", "healthier"];

/// The comparison's one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct HealthCmpConfig {
    /// Percentage points of difference still counted as `similar` (0..=100).
    pub tolerance: u8,
}

impl Default for HealthCmpConfig {
    /// 15 percentage points: about one Hydralisk volley on a Dragoon (10 damage of 180).
    fn default() -> Self {
        HealthCmpConfig { tolerance: 15 }
    }
}

impl HealthCmpConfig {
    /// Checks the tolerance; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.tolerance > 100 {
            return Err(format!(
                "health_cmp tolerance = {}: at most 100 percentage points",
                self.tolerance
            ));
        }
        Ok(())
    }

    /// The relation of the other unit (`other` of `other_max`) to me (`mine` of
    /// `my_max`), hit points plus shields; a maximum ≤ 0 counts as 0 %.
    #[inline]
    pub fn of(&self, mine: i32, my_max: i32, other: i32, other_max: i32) -> u8 {
        let pct = |h: i32, m: i32| {
            if m <= 0 {
                0
            } else {
                (100 * h.clamp(0, m) as i64 / m as i64) as i32
            }
        };
        let d = pct(other, other_max) - pct(mine, my_max);
        if d > self.tolerance as i32 {
            HEALTHIER
        } else if -d > self.tolerance as i32 {
            WEAKER
        } else {
            SIMILAR
        }
    }

    /// The neighbourhood: a path weaker – similar – healthier.
    pub fn neighbourhood() -> Neighbourhood {
        Neighbourhood::path(VALUES)
    }

    /// The value names.
    pub fn names() -> Vec<String> {
        NAMES.iter().map(|s| s.to_string()).collect()
    }
}

/// The health comparison in the perspective: each ally slot unit weaker / similar /
/// healthier than the unit.
pub struct HealthCmp;

impl Calculus for HealthCmp {
    fn name(&self) -> &'static str {
        "health_cmp"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Allies)
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("health_cmp"), VALUES, &|| {
            (HealthCmpConfig::neighbourhood(), HealthCmpConfig::names())
        });
    }
    #[inline]
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        let (me, o) = (p.me, p.other);
        qsr.push(cfg.health_cmp.of(
            me.health(),
            me.unit_type.data().max_health(),
            o.health(),
            o.unit_type.data().max_health(),
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dragoons_compared() {
        let c = HealthCmpConfig::default();
        assert_eq!(c.of(180, 180, 180, 180), SIMILAR);
        assert_eq!(c.of(90, 180, 180, 180), HEALTHIER);
        assert_eq!(c.of(180, 180, 90, 180), WEAKER);
        assert_eq!(c.of(160, 180, 180, 180), SIMILAR); // 88 % vs 100 %
        assert_eq!(c.of(10, 0, 90, 180), HEALTHIER, "no maximum counts as 0 %");
        assert_eq!(
            HealthCmpConfig { tolerance: 0 }.of(179, 180, 180, 180),
            HEALTHIER
        );
    }

    #[test]
    fn config_checks_and_loads_with_defaults() {
        assert!(
            HealthCmpConfig { tolerance: 101 }
                .validate()
                .unwrap_err()
                .contains("tolerance")
        );
        let c: HealthCmpConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, HealthCmpConfig::default());
    }
}
