//! The Star direction calculus (after Renz & Mitra): the direction of a target from a
//! reference point, as one of m sectors, or "same point".
//!
//! Conventions (screen coordinates, as StarCraft and BWAPI):
//! * x grows to the east, **y grows downwards** (south);
//! * the angle of (dx, dy) = target − reference is measured from **east (0°)** and grows
//!   **clockwise on screen** (90° is south, 180° west, 270° north) — BWAPI's `getAngle`;
//! * sector k covers the half-open interval **[bₖ, bₖ₊₁)**: it includes the boundary where
//!   it starts (going clockwise) and excludes the one where it ends; the last sector wraps
//!   round to b₀ + 360°;
//! * m equal sectors have bₖ = k·360°/m, so sector 0 starts at east;
//! * dx = dy = 0 is the extra relation "same point", numbered m.
//!
//! Exactness: integer offsets lie exactly on a multiple of 45° only when dx = 0, dy = 0
//! or |dx| = |dy|; those are decided with integer tests, not `atan2`, so every platform
//! agrees. Every other integer direction has a rational tangent dy/dx ∉ {0, ±1}, which
//! no angle of a rational number of degrees has (Niven's theorem), so it never lies
//! exactly on an equal-sector boundary k·360°/m, and the 1-ulp differences of `atan2`
//! between platforms cannot move it across one (for map-sized offsets the angular gap to
//! a boundary is many orders of magnitude above an ulp).

use super::calculi::{Calculus, Features, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use serde::{Deserialize, Serialize};

/// The largest number of sectors.
pub const MAX_SECTORS: usize = 64;

/// How the circle is cut into sectors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StarConfig {
    /// m equal sectors, 2 ≤ m ≤ 64, sector 0 starting at east.
    Sectors(u8),
    /// Explicit boundaries in degrees, strictly ascending within [0, 360); sector k
    /// starts at `angles[k]`. At least 2, at most 64.
    Angles(Vec<f64>),
}

impl Default for StarConfig {
    fn default() -> Self {
        StarConfig::Sectors(8)
    }
}

impl StarConfig {
    /// Checks the parameters; the error names the offending one.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            StarConfig::Sectors(m) => {
                if (2..=MAX_SECTORS).contains(&(*m as usize)) {
                    Ok(())
                } else {
                    Err(format!("star sectors = {m}: must be 2..={MAX_SECTORS}"))
                }
            }
            StarConfig::Angles(a) => {
                if !(2..=MAX_SECTORS).contains(&a.len()) {
                    return Err(format!(
                        "star angles: {} boundaries, must be 2..={MAX_SECTORS}",
                        a.len()
                    ));
                }
                for (i, &x) in a.iter().enumerate() {
                    if !(0.0..360.0).contains(&x) {
                        return Err(format!("star angles[{i}] = {x}: must be in [0, 360)"));
                    }
                    if i > 0 && x <= a[i - 1] {
                        return Err(format!(
                            "star angles[{i}] = {x}: boundaries must be strictly ascending"
                        ));
                    }
                }
                Ok(())
            }
        }
    }

    /// Number of sectors m.
    pub fn sectors(&self) -> usize {
        match self {
            StarConfig::Sectors(m) => *m as usize,
            StarConfig::Angles(a) => a.len(),
        }
    }

    /// Number of relations: m sectors plus "same point".
    pub fn cardinality(&self) -> usize {
        self.sectors() + 1
    }

    /// The relation index of "same point".
    pub fn same(&self) -> u8 {
        self.sectors() as u8
    }

    /// The relation of target offset (dx, dy) = target − reference, pixels, y down.
    pub fn relation(&self, dx: i32, dy: i32) -> u8 {
        self.relation_i64(dx as i64, dy as i64)
    }

    /// [`relation`](Self::relation) of a wider integer offset (a rotated one,
    /// [`super::frame`]); exact on the axes and diagonals, and off them for the same
    /// reason (a rational tangent). Offsets up to 2⁵³ convert to `f64` exactly.
    pub fn relation_i64(&self, dx: i64, dy: i64) -> u8 {
        if dx == 0 && dy == 0 {
            return self.same();
        }
        match exact_octant(dx, dy) {
            Some(deg) => self.sector_of_exact(deg),
            None => self.sector_of_angle(angle_deg(dx as f64, dy as f64)),
        }
    }

    /// The relation of a real-valued offset; exact on the axes and diagonals too.
    pub fn relation_f64(&self, dx: f64, dy: f64) -> u8 {
        if dx == 0.0 && dy == 0.0 {
            return self.same();
        }
        let deg = if dy == 0.0 {
            Some(if dx > 0.0 { 0 } else { 180 })
        } else if dx == 0.0 {
            Some(if dy > 0.0 { 90 } else { 270 })
        } else if dx.abs() == dy.abs() {
            Some(match (dx > 0.0, dy > 0.0) {
                (true, true) => 45,
                (false, true) => 135,
                (false, false) => 225,
                (true, false) => 315,
            })
        } else {
            None
        };
        match deg {
            Some(d) => self.sector_of_exact(d),
            None => self.sector_of_angle(angle_deg(dx, dy)),
        }
    }

    /// Sector of an exact integer angle in degrees (a multiple of 45).
    fn sector_of_exact(&self, deg: u32) -> u8 {
        match self {
            // floor(deg · m / 360) in integers: the sector whose [start, end) holds deg.
            StarConfig::Sectors(m) => ((deg * *m as u32) / 360) as u8,
            StarConfig::Angles(_) => self.sector_of_angle(deg as f64),
        }
    }

    /// Sector of an angle in [0, 360) degrees.
    fn sector_of_angle(&self, deg: f64) -> u8 {
        match self {
            StarConfig::Sectors(m) => {
                let m = *m as usize;
                ((deg * m as f64 / 360.0).floor() as usize).min(m.saturating_sub(1)) as u8
            }
            // Never panics on an unvalidated (empty) configuration.
            StarConfig::Angles(a) if a.is_empty() => 0,
            StarConfig::Angles(a) => {
                // The last boundary at or before deg; before the first, the last sector
                // (it wraps round through 360°).
                let k = a.partition_point(|&b| b <= deg);
                if k == 0 {
                    (a.len() - 1) as u8
                } else {
                    (k - 1) as u8
                }
            }
        }
    }

    /// Human-readable name of relation r.
    pub fn relation_name(&self, r: u8) -> String {
        if r == self.same() {
            "same".to_string()
        } else {
            format!("s{r}")
        }
    }

    /// The neighbourhood: a ring of sectors (k next to k ± 1 mod m) plus "same point"
    /// next to every sector.
    pub fn neighbourhood(&self) -> Neighbourhood {
        let m = self.sectors();
        let mut edges: Vec<(usize, usize)> = (1..m).map(|k| (k - 1, k)).collect();
        if m > 2 {
            edges.push((m - 1, 0));
        }
        edges.extend((0..m).map(|k| (k, m)));
        Neighbourhood::from_edges(m + 1, &edges)
    }
}

/// The exact angle in degrees (0, 45, …, 315) when (dx, dy) ≠ 0 lies on an axis or a
/// diagonal, decided in integers.
fn exact_octant(dx: i64, dy: i64) -> Option<u32> {
    if dy == 0 {
        Some(if dx > 0 { 0 } else { 180 })
    } else if dx == 0 {
        Some(if dy > 0 { 90 } else { 270 })
    } else if dx.abs() == dy.abs() {
        Some(match (dx > 0, dy > 0) {
            (true, true) => 45,
            (false, true) => 135,
            (false, false) => 225,
            (true, false) => 315,
        })
    } else {
        None
    }
}

/// Angle of (dx, dy) in degrees in [0, 360), clockwise from east on a y-down screen.
fn angle_deg(dx: f64, dy: f64) -> f64 {
    let a = dy.atan2(dx).to_degrees();
    let a = if a < 0.0 { a + 360.0 } else { a };
    if a >= 360.0 { 0.0 } else { a }
}

/// The star calculus in the perspective: the direction of each slot unit, in the frame.
pub struct Star;

impl Calculus for Star {
    fn name(&self) -> &'static str {
        "star"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Both)
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.75)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        let n = cfg.star.cardinality();
        out.feature(format_args!("star"), n, &|| {
            (cfg.star.neighbourhood(), star_names(&cfg.star))
        });
    }
    #[inline]
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        qsr.push(p.axis.star(&cfg.star, p.dx, p.dy));
    }
}

/// The name of each relation of `star` (`s0` … and `same`).
pub fn star_names(star: &StarConfig) -> Vec<String> {
    (0..star.cardinality() as u8)
        .map(|r| star.relation_name(r))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_sectors_follow_the_documented_conventions() {
        let s = StarConfig::Sectors(4);
        // sector 0 = [0°, 90°): east (included) round to just before south.
        assert_eq!(s.relation(10, 0), 0); // east: boundary 0° starts sector 0
        assert_eq!(s.relation(10, 3), 0); // east-south-east on screen (y down)
        assert_eq!(s.relation(0, 10), 1); // south: boundary 90° starts sector 1
        assert_eq!(s.relation(-10, 0), 2); // west
        assert_eq!(s.relation(0, -10), 3); // north (up on screen)
        assert_eq!(s.relation(10, -1), 3); // just above east: last sector, wraps
        assert_eq!(s.relation(0, 0), 4); // same point
    }

    #[test]
    fn diagonals_are_exact_boundaries() {
        let s = StarConfig::Sectors(8); // boundaries every 45°
        assert_eq!(s.relation(5, 5), 1); // 45° starts sector 1
        assert_eq!(s.relation(-5, 5), 3); // 135°
        assert_eq!(s.relation(-5, -5), 5); // 225°
        assert_eq!(s.relation(5, -5), 7); // 315°
        assert_eq!(s.relation(5, 4), 0); // just before 45°
        assert_eq!(s.relation(4, 5), 1);
        assert_eq!(s.relation(i32::MAX, i32::MAX), 1);
        assert_eq!(s.relation(i32::MIN, 0), 4);
        let three = StarConfig::Sectors(3); // 0°, 120°, 240°
        assert_eq!(three.relation(0, 1), 0); // 90°
        assert_eq!(three.relation(-1, 0), 1); // 180°
        assert_eq!(three.relation(0, -1), 2); // 270°
        assert_eq!(s.relation_f64(2.5, 2.5), 1);
        assert_eq!(s.relation_f64(0.0, -0.5), 6);
    }

    #[test]
    fn axes_and_diagonals_match_the_integer_formula_for_every_m() {
        // On a multiple of 45° the sector is ⌊deg · m / 360⌋ exactly, for every m.
        for m in 2..=64u8 {
            let s = StarConfig::Sectors(m);
            for d in [1, 2, 7, 1000, 65_535, i32::MAX / 2] {
                for (dx, dy, deg) in [
                    (d, 0, 0),
                    (d, d, 45),
                    (0, d, 90),
                    (-d, d, 135),
                    (-d, 0, 180),
                    (-d, -d, 225),
                    (0, -d, 270),
                    (d, -d, 315),
                ] {
                    let want = (deg * m as u32 / 360) as u8;
                    assert_eq!(s.relation(dx, dy), want, "m {m} ({dx}, {dy})");
                    assert_eq!(s.relation_f64(dx as f64, dy as f64), want, "m {m} f64");
                }
            }
        }
    }

    #[test]
    fn explicit_angles_wrap_and_include_their_start() {
        let s = StarConfig::Angles(vec![45.0, 135.0, 225.0, 315.0]); // sectors centred on axes
        s.validate().unwrap();
        assert_eq!(s.relation(10, 0), 3); // east lies in [315°, 45°+360°)
        assert_eq!(s.relation(5, 5), 0); // 45° starts sector 0
        assert_eq!(s.relation(0, 10), 0); // south
        assert_eq!(s.relation(-10, 0), 1);
        assert_eq!(s.relation(0, -10), 2);
        assert_eq!(s.relation(5, -5), 3);
        assert!(StarConfig::Angles(vec![10.0, 10.0]).validate().is_err());
        assert!(StarConfig::Angles(vec![10.0, 370.0]).validate().is_err());
        assert!(StarConfig::Sectors(1).validate().is_err());
        assert!(StarConfig::Sectors(65).validate().is_err());
    }

    #[test]
    fn neighbourhood_is_a_ring_with_a_hub() {
        let s = StarConfig::Sectors(8);
        let n = s.neighbourhood();
        assert_eq!(n.distance(0, 7), 1);
        assert_eq!(n.distance(0, 1), 1);
        assert_eq!(n.distance(0, 2), 2);
        assert_eq!(n.distance(0, 4), 2); // through "same point"
        assert_eq!(n.distance(8, 5), 1);
    }
}
