//! Clearance: for each star sector (in the perspective's frame), how far the unit can see
//! open ground along the sector's centre ray — `near` / `mid` / `far` — up to the first
//! blocked walk tile (or the map's edge). It tells a rotation-invariant model where the
//! walls are: the arena's edges, the corridors and pillars of The Fall of the Empire.
//!
//! Two steps, so that a learner's view needs no map: [`profile`] marches [`RAYS`] fixed
//! rays (every 11.25°, ray 0 = east, clockwise on screen) from the unit's centre in
//! [`STEP`] px steps up to [`CAP`] px, once per unit and frame; [`ClearanceConfig::of`]
//! then reads, for sector s of a star configuration in a frame, the ray nearest the
//! sector's centre direction and bins its distance. Rays use integer direction vectors
//! (the 32 directions ×1024, symmetric under 90° turns), so every platform agrees and a
//! map turned by 90° gives the turned profile exactly.
//!
//! Simplification: the ray starts at the unit's centre and ignores its box, and it is
//! sampled every 8 px (one walk tile), so a blocked tile the ray only grazes between two
//! samples is missed.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::domain::{CLEARANCE_FAR, CLEARANCE_NEAR, CLEARANCE_STEP};
use super::config::{Config, jitter};
use super::frame::Axis;
use super::neighbourhood::Neighbourhood;
use super::star::StarConfig;
use crate::game::WalkGrid;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// Fixed rays of a profile.
pub const RAYS: usize = 32;
/// Ray sampling step, pixels (one walk tile).
pub const STEP: i32 = 8;
/// Longest ray, pixels: open ground beyond it is `far`.
pub const CAP: i32 = 256;
/// Values: near, mid, far.
pub const VALUES: usize = 3;

/// Per ray, the distance (in [`STEP`] px) of the first blocked sample; `CAP / STEP + 1`
/// when the ray is open up to [`CAP`].
pub type RayClearances = [u8; RAYS];

/// Ray directions ×1024, ray r at r · 11.25° clockwise from east (y down).
const DIRS: [(i32, i32); RAYS] = [
    (1024, 0),
    (1004, 200),
    (946, 392),
    (851, 569),
    (724, 724),
    (569, 851),
    (392, 946),
    (200, 1004),
    (0, 1024),
    (-200, 1004),
    (-392, 946),
    (-569, 851),
    (-724, 724),
    (-851, 569),
    (-946, 392),
    (-1004, 200),
    (-1024, 0),
    (-1004, -200),
    (-946, -392),
    (-851, -569),
    (-724, -724),
    (-569, -851),
    (-392, -946),
    (-200, -1004),
    (0, -1024),
    (200, -1004),
    (392, -946),
    (569, -851),
    (724, -724),
    (851, -569),
    (946, -392),
    (1004, -200),
];

/// The clearance profile of a unit centred at (x, y) pixels on `walk`. No allocation.
pub fn profile(walk: &WalkGrid, x: i32, y: i32) -> RayClearances {
    let open = (CAP / STEP + 1) as u8;
    let mut p = [open; RAYS];
    for (out, &(dx, dy)) in p.iter_mut().zip(&DIRS) {
        for k in 1..=CAP / STEP {
            let t = k * STEP;
            if !walk.walkable_px(x + dx * t / 1024, y + dy * t / 1024) {
                *out = k as u8;
                break;
            }
        }
    }
    p
}

/// The clearance calculus's thresholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct ClearanceConfig {
    /// Below this many pixels of open ground a sector is `near`.
    pub near: u32,
    /// Below this many pixels it is `mid`; from it on (and open up to the cap) `far`.
    pub far: u32,
}

impl Default for ClearanceConfig {
    /// near < 48 px (a Dragoon's body and a half), mid < 160 px, far beyond.
    fn default() -> Self {
        ClearanceConfig { near: 48, far: 160 }
    }
}

impl ClearanceConfig {
    /// Whether this is the default (for `skip_serializing_if`: model files without the
    /// calculus stay as they were).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks 0 < near < far ≤ the cap; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.near == 0 || self.near >= self.far || self.far > CAP as u32 {
            return Err(format!(
                "clearance near = {}, far = {}: need 0 < near < far <= {CAP} px",
                self.near, self.far
            ));
        }
        Ok(())
    }

    pub fn names() -> Vec<String> {
        ["near", "mid", "far"].map(String::from).to_vec()
    }

    pub fn neighbourhood() -> Neighbourhood {
        Neighbourhood::path(VALUES)
    }

    /// The value of sector `s` of `star` in the frame `axis`, from profile `p`.
    pub fn of(&self, p: &RayClearances, star: &StarConfig, axis: &Axis, s: usize) -> u8 {
        let deg = axis.bearing(sector_centre(star, s));
        let ray = (deg * RAYS as f64 / 360.0).round().rem_euclid(RAYS as f64) as usize % RAYS;
        let d = p[ray] as u32 * STEP as u32;
        if d < self.near {
            0
        } else if d < self.far {
            1
        } else {
            2
        }
    }
}

/// The centre direction of sector `s`, degrees clockwise from the sector frame's east.
pub(crate) fn sector_centre(star: &StarConfig, s: usize) -> f64 {
    match star {
        StarConfig::Sectors(m) => (s as f64 + 0.5) * 360.0 / *m as f64,
        StarConfig::Angles(a) if a.is_empty() => 0.0,
        StarConfig::Angles(a) => {
            let start = a[s % a.len()];
            let end = if s + 1 < a.len() {
                a[s + 1]
            } else {
                a[0] + 360.0
            };
            (start + end) / 2.0
        }
    }
}

/// Clearance in the perspective: open ground along each star sector (`clear.s<k>`; every
/// sector `far` without a profile).
pub struct Clearance;

impl Calculus for Clearance {
    fn name(&self) -> &'static str {
        "clearance"
    }
    fn scope(&self) -> Scope {
        Scope::Around
    }
    fn search(&self) -> Search {
        Search::Last
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        for s in 0..cfg.star.sectors() {
            out.feature(format_args!("clear.s{s}"), VALUES, &|| {
                (ClearanceConfig::neighbourhood(), ClearanceConfig::names())
            });
        }
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        for s in 0..cfg.star.sectors() {
            qsr.push(match u.open {
                Some(p) => cfg.clearance.of(p, &cfg.star, u.axis, s),
                None => (VALUES - 1) as u8,
            });
        }
    }
    fn sample_params(&self, cfg: &mut Config, rng: &mut dyn Rng) {
        let steps = |(lo, hi): (u32, u32)| (hi - lo) / CLEARANCE_STEP;
        cfg.clearance.near =
            CLEARANCE_NEAR.0 + CLEARANCE_STEP * rng.random_range(0..=steps(CLEARANCE_NEAR));
        cfg.clearance.far =
            CLEARANCE_FAR.0 + CLEARANCE_STEP * rng.random_range(0..=steps(CLEARANCE_FAR));
    }
    fn perturb_params(&self, cfg: &mut Config, rng: &mut dyn Rng, sigma: f64) {
        let (near, far) = (cfg.clearance.near, cfg.clearance.far);
        cfg.clearance.near = jitter(rng, near, sigma, CLEARANCE_NEAR, CLEARANCE_STEP);
        cfg.clearance.far = jitter(rng, far, sigma, CLEARANCE_FAR, CLEARANCE_STEP);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_to_the_east_is_near_there_and_far_elsewhere() {
        let mut walk = WalkGrid::open(64, 64); // 512 × 512 px
        for ty in 0..64 {
            walk.set(40, ty, false); // a wall at x = 320..327 px
        }
        let p = profile(&walk, 296, 256);
        assert_eq!(p[0], 3); // 24 px east: the sample at 24 px is the first blocked
        assert_eq!(p[16], (CAP / STEP + 1) as u8); // open westwards up to the cap
        let c = ClearanceConfig::default();
        let s = StarConfig::Sectors(4); // centres at 45°, 135°, 225°, 315°
        // South-east and north-east reach the wall within 40 px: near; the rest is far.
        assert_eq!(c.of(&p, &s, &Axis::Map, 0), 0);
        assert_eq!(c.of(&p, &s, &Axis::Map, 3), 0);
        assert_eq!(c.of(&p, &s, &Axis::Map, 1), 2);
        // In a frame facing west (towards an enemy there), the wall is behind: sectors 1, 2.
        let west = Axis::Toward(-10, 0);
        assert_eq!(c.of(&p, &s, &west, 1), 0);
        assert_eq!(c.of(&p, &s, &west, 0), 2);
        // The map's edge blocks too.
        assert_eq!(profile(&walk, 10, 256)[16], 2);
        assert!(ClearanceConfig { near: 50, far: 40 }.validate().is_err());
        assert!(c.validate().is_ok());
        // Symmetric directions: a 90° turn maps ray r to r + 8.
        for r in 0..RAYS {
            let (dx, dy) = DIRS[r];
            assert_eq!(DIRS[(r + 8) % RAYS], (-dy, dx));
        }
    }
}
