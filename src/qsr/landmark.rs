//! Landmarks: the star sector and ring of a fixed map point — here each named region's
//! centre — from a unit. Inside one big region RCC5 never changes; the direction and
//! distance of the region centres say where in the arena (so where the walls are) and
//! which way along a corridor the unit stands.
//!
//! Distance: BW's approximate distance from the unit's centre to the point (pixels), as
//! for move targets ([`RingConfig::to_point`]); direction: the star sector of the offset
//! (the perspective's star configuration).

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::frame::Axis;
use super::ring::RingConfig;
use super::star::StarConfig;
use crate::game::Region;
use serde::{Deserialize, Serialize};

/// The landmark calculus's parameters (the direction uses the perspective's star).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct LandmarkConfig {
    /// Rings of the distance to a landmark (pixels); coarser than the unit rings, as
    /// landmarks are across the map.
    pub ring: RingConfig,
}

impl Default for LandmarkConfig {
    /// Rings 128 px wide, 4 of them: 0–127, 128–255, 256–383, 384 px and more.
    fn default() -> Self {
        LandmarkConfig {
            ring: RingConfig {
                width: 128,
                count: 4,
            },
        }
    }
}

impl LandmarkConfig {
    /// Checks the rings; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.ring.validate().map_err(|e| format!("landmark {e}"))
    }

    /// (star sector in the frame `axis`, ring) of point (px, py) from a unit centred at
    /// (cx, cy); a unit on the point gets the star's "same".
    #[inline]
    pub fn of(
        &self,
        star: &StarConfig,
        axis: &Axis,
        cx: i32,
        cy: i32,
        px: i32,
        py: i32,
    ) -> (u8, u8) {
        (
            axis.star(star, px - cx, py - cy),
            self.ring.to_point(cx, cy, px, py),
        )
    }
}

/// Landmarks in the perspective: the star sector (in the frame) and ring of each named
/// region's centre.
pub struct Landmarks;

impl Calculus for Landmarks {
    fn name(&self) -> &'static str {
        "landmarks"
    }
    fn scope(&self) -> Scope {
        Scope::Region
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("star"), cfg.star.cardinality(), &|| {
            (cfg.star.neighbourhood(), super::star::star_names(&cfg.star))
        });
        let r = &cfg.landmark.ring;
        out.feature(format_args!("ring"), r.cardinality(), &|| {
            (r.neighbourhood(), r.names())
        });
    }
    fn region(&self, cfg: &Config, u: &Own, r: &Region, qsr: &mut Vec<u8>) {
        let (px, py) = r.rect.centre();
        let (s, g) = cfg.landmark.of(&cfg.star, u.axis, u.me.x, u.me.y, px, py);
        qsr.push(s);
        qsr.push(g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_and_distance_of_a_point() {
        let l = LandmarkConfig::default();
        let s = StarConfig::Sectors(4);
        // Point due east, 200 px: the east sector, ring 1 (128..255).
        let (sec, ring) = l.of(&s, &Axis::Map, 100, 100, 300, 100);
        assert_eq!(sec, s.relation(1, 0));
        assert_eq!(ring, 1);
        // On the point: "same", ring 0.
        assert_eq!(l.of(&s, &Axis::Map, 5, 5, 5, 5), (s.same(), 0));
        // Far away: the open last ring.
        assert_eq!(l.of(&s, &Axis::Map, 0, 0, 0, 2000).1, 3);
    }

    #[test]
    fn config_checks_and_loads_with_defaults() {
        let bad = LandmarkConfig {
            ring: RingConfig { width: 0, count: 3 },
        };
        assert!(bad.validate().unwrap_err().contains("landmark ring width"));
        let c: LandmarkConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, LandmarkConfig::default());
    }
}
