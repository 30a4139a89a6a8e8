//! Weapon timing: the unit's own weapon cooldown as three qualitative bins — `ready`
//! (0 frames left), `soon` (1..=`soon` frames left: time to turn back and be in range when
//! it is ready) and `cooling` (more). Finer than the binary `weapon` calculus, coarser
//! than the metric cooldown in frames.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use serde::{Deserialize, Serialize};

/// The weapon is ready.
pub const READY: u8 = 0;
/// Ready within the `soon` threshold.
pub const SOON: u8 = 1;
/// Ready later.
pub const COOLING: u8 = 2;
/// Number of timing bins.
pub const VALUES: usize = 3;
/// Names of the bins, by value.
pub const NAMES: [&str; VALUES] = ["ready", "soon", "cooling"];

/// The timing calculus's one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct TimingConfig {
    /// The most frames left that still count as `soon` (0 = never soon).
    pub soon: u32,
}

impl Default for TimingConfig {
    /// 8 frames: about the time a Vulture or a Dragoon needs to turn round (a quarter of
    /// their 30-frame cooldown).
    fn default() -> Self {
        TimingConfig { soon: 8 }
    }
}

impl TimingConfig {
    /// Checks the threshold (at most 255 frames); the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.soon > 255 {
            return Err(format!("timing soon = {}: at most 255 frames", self.soon));
        }
        Ok(())
    }

    /// The bin of `cooldown` frames left (≤ 0 is ready).
    #[inline]
    pub fn of(&self, cooldown: i32) -> u8 {
        if cooldown <= 0 {
            READY
        } else if cooldown as i64 <= self.soon as i64 {
            SOON
        } else {
            COOLING
        }
    }

    /// The neighbourhood: a path ready – soon – cooling (cooldown only counts down).
    pub fn neighbourhood() -> Neighbourhood {
        Neighbourhood::path(VALUES)
    }

    /// The bin names, `ready`, `soon`, `cooling`.
    pub fn names() -> Vec<String> {
        NAMES.iter().map(|s| s.to_string()).collect()
    }
}

/// Weapon timing in the perspective: the unit's own cooldown.
pub struct Timing;

impl Calculus for Timing {
    fn name(&self) -> &'static str {
        "timing"
    }
    fn scope(&self) -> Scope {
        Scope::Unit
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("own.timing"), VALUES, &|| {
            (TimingConfig::neighbourhood(), TimingConfig::names())
        });
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        qsr.push(cfg.timing.of(u.me.cooldown));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins() {
        let t = TimingConfig { soon: 8 };
        assert_eq!(t.of(-3), READY);
        assert_eq!(t.of(0), READY);
        assert_eq!(t.of(1), SOON);
        assert_eq!(t.of(8), SOON);
        assert_eq!(t.of(9), COOLING);
        assert_eq!(TimingConfig { soon: 0 }.of(1), COOLING);
    }

    #[test]
    fn config_checks_and_loads_with_defaults() {
        assert!(
            TimingConfig { soon: 300 }
                .validate()
                .unwrap_err()
                .contains("soon")
        );
        let c: TimingConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, TimingConfig::default());
    }
}
