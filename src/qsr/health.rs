//! Qualitative health: hit points plus shields as a percentage of their maximum, binned.
//! By default 0–19 % Low, 20–39 % Medium-Low, 40–59 % Medium, 60–79 % Medium-High,
//! ≥ 80 % High; the thresholds are configurable so the learner can search them.

use super::calculi::{Calculus, Features, Own, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use serde::{Deserialize, Serialize};

/// Ascending percentage thresholds t₀ < t₁ < …: bin i holds percentages p with
/// tᵢ₋₁ ≤ p < tᵢ, so k thresholds make k + 1 bins.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct HealthBins {
    pub thresholds: Vec<u8>,
}

impl Default for HealthBins {
    fn default() -> Self {
        HealthBins {
            thresholds: vec![20, 40, 60, 80],
        }
    }
}

/// Names of the default five bins.
pub const DEFAULT_NAMES: [&str; 5] = ["low", "medium_low", "medium", "medium_high", "high"];

impl HealthBins {
    /// Checks the thresholds: strictly ascending, each in 1..=100, at most 15.
    pub fn validate(&self) -> Result<(), String> {
        if self.thresholds.len() > 15 {
            return Err(format!(
                "health thresholds: {} given, at most 15",
                self.thresholds.len()
            ));
        }
        for (i, &t) in self.thresholds.iter().enumerate() {
            if !(1..=100).contains(&t) {
                return Err(format!("health thresholds[{i}] = {t}: must be 1..=100 %"));
            }
            if i > 0 && t <= self.thresholds[i - 1] {
                return Err(format!(
                    "health thresholds[{i}] = {t}: thresholds must be strictly ascending"
                ));
            }
        }
        Ok(())
    }

    /// Number of bins.
    pub fn cardinality(&self) -> usize {
        self.thresholds.len() + 1
    }

    /// The bin of a health percentage (0..=100; integer, rounded down by the caller).
    #[inline]
    pub fn of_percent(&self, pct: i32) -> u8 {
        self.thresholds.iter().filter(|&&t| pct >= t as i32).count() as u8
    }

    /// The bin of `health` out of `max` (hit points plus shields). The percentage is
    /// ⌊100 · health / max⌋ in integers, clamped to 0..=100; max ≤ 0 counts as 0 %.
    #[inline]
    pub fn of(&self, health: i32, max: i32) -> u8 {
        self.of_percent(percent(health, max))
    }

    /// A bin's name: the default names when there are five bins, else `h<i>`.
    pub fn name(&self, bin: u8) -> String {
        if self.cardinality() == DEFAULT_NAMES.len() {
            DEFAULT_NAMES[bin as usize].to_string()
        } else {
            format!("h{bin}")
        }
    }

    /// The neighbourhood: a path from the lowest bin to the highest.
    pub fn neighbourhood(&self) -> Neighbourhood {
        Neighbourhood::path(self.cardinality())
    }

    /// Every bin's name ([`HealthBins::name`]), lowest first.
    pub fn names(&self) -> Vec<String> {
        (0..self.cardinality() as u8)
            .map(|h| self.name(h))
            .collect()
    }
}

/// ⌊100 · health / max⌋ clamped to 0..=100 (0 when max ≤ 0).
pub fn percent(health: i32, max: i32) -> i32 {
    if max <= 0 {
        return 0;
    }
    ((health.max(0) as i64 * 100) / max as i64).min(100) as i32
}

/// Qualitative health in the perspective: of each slot unit.
pub struct Health;

impl Calculus for Health {
    fn name(&self) -> &'static str {
        "health"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Both)
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        let h = &cfg.health;
        out.feature(format_args!("health"), h.cardinality(), &|| {
            (h.neighbourhood(), h.names())
        });
    }
    #[inline]
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        let o = p.other;
        qsr.push(cfg.health.of(o.health(), o.unit_type.data().max_health()));
    }
}

/// Qualitative health in the perspective: the unit's own.
pub struct OwnHealth;

impl Calculus for OwnHealth {
    fn name(&self) -> &'static str {
        "own_health"
    }
    fn scope(&self) -> Scope {
        Scope::Unit
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        let h = &cfg.health;
        out.feature(format_args!("own.health"), h.cardinality(), &|| {
            (h.neighbourhood(), h.names())
        });
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        let max = u.me.unit_type.data().max_health();
        qsr.push(cfg.health.of(u.me.health(), max));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_bins_follow_the_thesis() {
        let h = HealthBins::default();
        assert_eq!(h.of_percent(0), 0);
        assert_eq!(h.of_percent(19), 0);
        assert_eq!(h.of_percent(20), 1);
        assert_eq!(h.of_percent(39), 1);
        assert_eq!(h.of_percent(40), 2);
        assert_eq!(h.of_percent(79), 3);
        assert_eq!(h.of_percent(80), 4);
        assert_eq!(h.of_percent(100), 4);
        // Dragoon: 100 hp + 80 shields = 180. 35/180 = 19.4 % → Low; 36/180 = 20 %.
        assert_eq!(h.of(35, 180), 0);
        assert_eq!(h.of(36, 180), 1);
        assert_eq!(h.of(180, 180), 4);
        assert_eq!(h.of(5, 0), 0);
        assert_eq!(h.name(2), "medium");
    }

    #[test]
    fn custom_thresholds_are_checked() {
        let h = HealthBins {
            thresholds: vec![50],
        };
        h.validate().unwrap();
        assert_eq!(h.cardinality(), 2);
        assert_eq!(h.of(49, 100), 0);
        assert_eq!(h.of(50, 100), 1);
        assert!(
            HealthBins {
                thresholds: vec![50, 50]
            }
            .validate()
            .is_err()
        );
        assert!(
            HealthBins {
                thresholds: vec![0]
            }
            .validate()
            .is_err()
        );
        assert!(
            HealthBins {
                thresholds: vec![101]
            }
            .validate()
            .is_err()
        );
    }
}
