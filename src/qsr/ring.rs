//! Ring distance: how far a target is from a reference, as one of n concentric rings of
//! uniform width w pixels, the last one open-ended; plus QSRlib's `argd` (arbitrary
//! ascending thresholds with labels).
//!
//! What is measured (pixels, Brood War arithmetic):
//! * between two units: BW's [`box_distance`] between their unit boxes — the distance
//!   weapon ranges are compared with, so "ring 0" with w = weapon range means "in range";
//! * from a unit to a point: BW's [`approx_distance`] from the unit's **centre** to the
//!   point (a point has no box; move targets are points).

use super::calculi::{Calculus, Features, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::{Rect, approx_distance, box_distance};
use serde::{Deserialize, Serialize};

/// Uniform rings: ring r holds distances in [r·w, (r+1)·w), ring n−1 everything beyond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RingConfig {
    /// Width of a ring, pixels (≥ 1).
    pub width: u32,
    /// Number of rings n (1..=64); the last one is open-ended.
    pub count: u8,
}

impl Default for RingConfig {
    fn default() -> Self {
        RingConfig {
            width: 64,
            count: 5,
        }
    }
}

impl RingConfig {
    /// Checks the parameters; the error names the offending one.
    pub fn validate(&self) -> Result<(), String> {
        if self.width == 0 {
            return Err("ring width = 0: must be ≥ 1 px".into());
        }
        if !(1..=64).contains(&self.count) {
            return Err(format!("ring count = {}: must be 1..=64", self.count));
        }
        Ok(())
    }

    /// Number of relations.
    pub fn cardinality(&self) -> usize {
        self.count as usize
    }

    /// The ring of a distance in pixels (negative counts as 0).
    #[inline]
    pub fn of_distance(&self, d: i32) -> u8 {
        let r = d.max(0) as u32 / self.width.max(1);
        r.min(self.count.saturating_sub(1) as u32) as u8
    }

    /// The ring between two unit boxes (BW's box distance).
    pub fn between_boxes(&self, a: &Rect, b: &Rect) -> u8 {
        self.of_distance(box_distance(a, b))
    }

    /// The ring of point (px, py) around a unit centred at (cx, cy) (BW's approximate
    /// distance to the centre).
    pub fn to_point(&self, cx: i32, cy: i32, px: i32, py: i32) -> u8 {
        self.of_distance(approx_distance(px - cx, py - cy))
    }

    /// The neighbourhood: a path 0 – 1 – … – (n−1).
    pub fn neighbourhood(&self) -> Neighbourhood {
        Neighbourhood::path(self.cardinality())
    }

    /// The ring names, `ring0` outwards.
    pub fn names(&self) -> Vec<String> {
        (0..self.count).map(|r| format!("ring{r}")).collect()
    }
}

/// QSRlib's `argd`: labelled distance thresholds. The relation is the first label (in
/// ascending threshold order) whose threshold t satisfies d ≤ t; beyond the largest
/// threshold, the largest's label.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Argd {
    /// (label, threshold) sorted by ascending threshold.
    relations: Vec<(String, f64)>,
}

impl Argd {
    /// From (label, threshold) pairs in any order.
    ///
    /// # Errors
    /// If there are none, or a threshold is not a finite number.
    pub fn new(mut relations: Vec<(String, f64)>) -> Result<Self, String> {
        if relations.is_empty() {
            return Err("argd needs at least one (label, threshold)".into());
        }
        if let Some((l, t)) = relations.iter().find(|(_, t)| !t.is_finite()) {
            return Err(format!(
                "argd threshold of `{l}` is {t}: must be a finite number"
            ));
        }
        // Stable sort: equal thresholds keep their given order.
        relations.sort_by(|a, b| a.1.total_cmp(&b.1));
        Ok(Argd { relations })
    }

    /// Index (in ascending threshold order) of the relation of distance d.
    pub fn index_of(&self, d: f64) -> usize {
        self.relations
            .iter()
            .position(|&(_, t)| d <= t)
            .unwrap_or(self.relations.len() - 1)
    }

    /// Label of the relation of distance d.
    pub fn label_of(&self, d: f64) -> &str {
        &self.relations[self.index_of(d)].0
    }

    /// Labels in ascending threshold order.
    pub fn labels(&self) -> impl Iterator<Item = &str> {
        self.relations.iter().map(|(l, _)| l.as_str())
    }

    /// Number of relations.
    pub fn cardinality(&self) -> usize {
        self.relations.len()
    }

    /// The neighbourhood: a path in threshold order.
    pub fn neighbourhood(&self) -> Neighbourhood {
        Neighbourhood::path(self.cardinality())
    }
}

/// The ring calculus in the perspective: the box distance to each slot unit.
pub struct Ring;

impl Calculus for Ring {
    fn name(&self) -> &'static str {
        "ring"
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
        let r = &cfg.ring;
        out.feature(format_args!("ring"), r.cardinality(), &|| {
            (r.neighbourhood(), r.names())
        });
    }
    #[inline]
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        qsr.push(cfg.ring.of_distance(p.dist));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;

    #[test]
    fn rings_are_half_open_and_the_last_is_open_ended() {
        let r = RingConfig {
            width: 32,
            count: 3,
        };
        assert_eq!(r.of_distance(0), 0);
        assert_eq!(r.of_distance(31), 0);
        assert_eq!(r.of_distance(32), 1);
        assert_eq!(r.of_distance(63), 1);
        assert_eq!(r.of_distance(64), 2);
        assert_eq!(r.of_distance(100_000), 2);
        assert_eq!(r.of_distance(-5), 0);
    }

    #[test]
    fn units_measure_between_boxes_points_to_the_centre() {
        let r = RingConfig {
            width: 8,
            count: 10,
        };
        let a = Rect::unit_box(UnitType::ProtossDragoon, 100, 100);
        let b = Rect::unit_box(UnitType::ProtossDragoon, 140, 100);
        // gap 8 px (see game::distance): ring 1, although the centres are 40 px apart.
        assert_eq!(r.between_boxes(&a, &b), 1);
        assert_eq!(r.to_point(100, 100, 140, 100), 5);
    }

    #[test]
    fn argd_takes_the_first_threshold_at_or_above() {
        let a = Argd::new(vec![
            ("far".into(), 30.0),
            ("close".into(), 10.0),
            ("near".into(), 20.0),
        ])
        .unwrap();
        assert_eq!(a.label_of(0.0), "close");
        assert_eq!(a.label_of(10.0), "close");
        assert_eq!(a.label_of(10.5), "near");
        assert_eq!(a.label_of(30.0), "far");
        assert_eq!(a.label_of(99.0), "far");
        assert!(Argd::new(vec![]).is_err());
        assert!(Argd::new(vec![("x".into(), f64::NAN)]).is_err());
    }
}
