//! Qualitative shields: Protoss shields (which regenerate, unlike hit points) as a
//! percentage of their maximum, binned — of the unit itself and of its whole team. Hit
//! points plus shields ([`super::health`]) cannot say "the shields are back": a Dragoon
//! that lost hit points never returns to its old health bin, yet the expert walks on to
//! the next fight once the team's shields are at 95 %.
//!
//! Bins as [`super::health::HealthBins`]: k ascending percentage thresholds make k + 1
//! bins; one more value, `none`, for units (or teams) without shields.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::UnitState;
use serde::{Deserialize, Serialize};

/// The shields of `me`'s team and their maximum, shield points: `me` and every other
/// living unit of `team` (which may hold `me` too; it is counted once).
pub fn team_shields(me: &UnitState, team: &[UnitState]) -> (i64, i64) {
    team.iter()
        .filter(|a| a.id != me.id && a.hp > 0)
        .chain(std::iter::once(me))
        .fold((0, 0), |(now, max), a| {
            (
                now + a.shields.max(0) as i64,
                max + a.unit_type.data().shields as i64,
            )
        })
}

/// Ascending percentage thresholds t₀ < t₁ < …: bin i holds ⌊100 · shields / max⌋ with
/// tᵢ₋₁ ≤ p < tᵢ; the value after the last bin is `none` (max shields 0).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShieldBins {
    pub thresholds: Vec<u8>,
}

impl Default for ShieldBins {
    /// 50 % and 95 %: `low` (< 50 %), `charging` (50–94 %), `full` (≥ 95 %, the expert's
    /// "walk on" level).
    fn default() -> Self {
        ShieldBins {
            thresholds: vec![50, 95],
        }
    }
}

impl ShieldBins {
    /// Checks the thresholds: strictly ascending, each in 1..=100, at most 8.
    pub fn validate(&self) -> Result<(), String> {
        if self.thresholds.len() > 8 {
            return Err(format!(
                "shield thresholds: {} given, at most 8",
                self.thresholds.len()
            ));
        }
        for (i, &t) in self.thresholds.iter().enumerate() {
            if !(1..=100).contains(&t) {
                return Err(format!("shield thresholds[{i}] = {t}: must be 1..=100 %"));
            }
            if i > 0 && t <= self.thresholds[i - 1] {
                return Err(format!(
                    "shield thresholds[{i}] = {t}: thresholds must be strictly ascending"
                ));
            }
        }
        Ok(())
    }

    /// Number of values: the bins plus `none`.
    pub fn cardinality(&self) -> usize {
        self.thresholds.len() + 2
    }

    /// The `none` value.
    pub fn none(&self) -> u8 {
        (self.thresholds.len() + 1) as u8
    }

    /// The bin of `shields` out of `max` (both in shield points); `none` when max ≤ 0.
    #[inline]
    pub fn of(&self, shields: i64, max: i64) -> u8 {
        if max <= 0 {
            return self.none();
        }
        let pct = (100 * shields.clamp(0, max) / max) as i32;
        self.thresholds.iter().filter(|&&t| pct >= t as i32).count() as u8
    }

    /// The neighbourhood: a path over the bins, `none` next to the lowest bin.
    pub fn neighbourhood(&self) -> Neighbourhood {
        let n = self.cardinality();
        let mut edges: Vec<(usize, usize)> = (1..n - 1).map(|i| (i - 1, i)).collect();
        edges.push((0, n - 1));
        Neighbourhood::from_edges(n, &edges)
    }

    /// Value names: `low`, `charging`, `full` for the default bins, else `shields<i>`
    /// by bin; then `none`.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = if self.thresholds == [50, 95] {
            ["low", "charging", "full"].map(String::from).to_vec()
        } else {
            (0..=self.thresholds.len())
                .map(|i| format!("shields{i}"))
                .collect()
        };
        v.push("none".to_string());
        v
    }
}

/// Shields in the perspective: the unit's own (`own.shields`) and its whole team's
/// (`team.shields`).
pub struct Shields;

impl Calculus for Shields {
    fn name(&self) -> &'static str {
        "shields"
    }
    fn scope(&self) -> Scope {
        Scope::Unit
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        let s = &cfg.shields;
        let d = || (s.neighbourhood(), s.names());
        out.feature(format_args!("own.shields"), s.cardinality(), &d);
        out.feature(format_args!("team.shields"), s.cardinality(), &d);
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        let max = u.me.unit_type.data().shields as i64;
        qsr.push(cfg.shields.of(u.me.shields as i64, max));
        // The team: the whole team when the caller knows it (a learner's view keeps only
        // the nearest allies), else this unit and the other living allies given (all of
        // them from an observation).
        let (now, max) = u
            .team_shields
            .unwrap_or_else(|| team_shields(u.me, u.allies));
        qsr.push(cfg.shields.of(now, max));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_of_a_dragoons_shields() {
        let b = ShieldBins::default();
        assert_eq!(b.of(0, 80), 0);
        assert_eq!(b.of(39, 80), 0); // 48 %
        assert_eq!(b.of(40, 80), 1); // 50 %
        assert_eq!(b.of(75, 80), 1); // 93 %
        assert_eq!(b.of(76, 80), 2); // 95 %
        assert_eq!(b.of(80, 80), 2);
        assert_eq!(b.of(0, 0), b.none(), "a Vulture has no shields");
        assert_eq!(b.names(), ["low", "charging", "full", "none"]);
    }

    #[test]
    fn neighbourhood_and_config() {
        let b = ShieldBins::default();
        let n = b.neighbourhood();
        assert_eq!(n.len(), 4);
        assert_eq!(n.distance(0, 2), 2);
        assert_eq!(n.distance(3, 0), 1);
        assert!(
            ShieldBins {
                thresholds: vec![60, 40]
            }
            .validate()
            .unwrap_err()
            .contains("ascending")
        );
        let c: ShieldBins = serde_json::from_str("{}").unwrap();
        assert_eq!(c, ShieldBins::default());
    }
}
