//! Selection functions: which of the candidate points that match a predicted QSR action
//! the bot moves to (the thesis's `closest`, `furthest`, `max_x` … choices).

use crate::game::Position;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// How to pick one point among equally good candidates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Selection {
    /// The candidate nearest the unit (the default: the smallest move that realises the QSR).
    #[default]
    Closest,
    /// The candidate furthest from the unit.
    Furthest,
    MaxX,
    MaxY,
    MinX,
    MinY,
    /// The candidate nearest the centroid of the candidates: the middle of the matching
    /// QSR cell (sector × ring), the least-biased guess of the point the expert chose.
    Centre,
}

impl Selection {
    pub const ALL: [Selection; 7] = [
        Selection::Closest,
        Selection::Furthest,
        Selection::MaxX,
        Selection::MaxY,
        Selection::MinX,
        Selection::MinY,
        Selection::Centre,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Selection::Closest => "closest",
            Selection::Furthest => "furthest",
            Selection::MaxX => "max_x",
            Selection::MaxY => "max_y",
            Selection::MinX => "min_x",
            Selection::MinY => "min_y",
            Selection::Centre => "centre",
        }
    }

    /// The key to minimise for this selection (squared pixels or pixels).
    fn key(self, origin: Position, p: Position) -> i64 {
        let (dx, dy) = ((p.x - origin.x) as i64, (p.y - origin.y) as i64);
        match self {
            Selection::Closest => dx * dx + dy * dy,
            Selection::Furthest => -(dx * dx + dy * dy),
            Selection::MaxX => -(p.x as i64),
            Selection::MaxY => -(p.y as i64),
            Selection::MinX => p.x as i64,
            Selection::MinY => p.y as i64,
            // Keyed against the centroid in `pick`.
            Selection::Centre => dx * dx + dy * dy,
        }
    }

    /// Picks one candidate; ties go to the earliest candidate, so the choice is
    /// deterministic for a given sample order.
    pub fn pick(self, origin: Position, candidates: &[Position]) -> Option<Position> {
        let origin = if self == Selection::Centre && !candidates.is_empty() {
            let n = candidates.len() as i64;
            let sx: i64 = candidates.iter().map(|p| p.x as i64).sum();
            let sy: i64 = candidates.iter().map(|p| p.y as i64).sum();
            Position::new((sx / n) as i32, (sy / n) as i32)
        } else {
            origin
        };
        let mut best: Option<(i64, Position)> = None;
        for &p in candidates {
            let k = self.key(origin, p);
            if best.is_none_or(|(bk, _)| k < bk) {
                best = Some((k, p));
            }
        }
        best.map(|(_, p)| p)
    }
}

impl FromStr for Selection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Selection::ALL
            .into_iter()
            .find(|sel| sel.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown selection `{s}` (known: closest, furthest, max_x, max_y, min_x, min_y, centre)"
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_selection_picks_its_extreme_and_ties_go_first() {
        let o = Position::new(100, 100);
        let c = [
            Position::new(110, 100),
            Position::new(60, 100),
            Position::new(100, 150),
            Position::new(100, 90),
            Position::new(90, 100),
        ];
        assert_eq!(Selection::Closest.pick(o, &c), Some(c[0]));
        assert_eq!(Selection::Furthest.pick(o, &c), Some(c[2]));
        assert_eq!(Selection::MaxX.pick(o, &c), Some(c[0]));
        assert_eq!(Selection::MinX.pick(o, &c), Some(c[1]));
        assert_eq!(Selection::MaxY.pick(o, &c), Some(c[2]));
        assert_eq!(Selection::MinY.pick(o, &c), Some(c[3]));
        assert_eq!(Selection::Closest.pick(o, &[]), None);
        // Centroid (92, 108): (90, 100) is nearest it (distance² 68).
        assert_eq!(Selection::Centre.pick(o, &c), Some(c[4]));
        let square = [
            Position::new(0, 0),
            Position::new(20, 0),
            Position::new(10, 10),
            Position::new(0, 20),
            Position::new(20, 20),
        ];
        assert_eq!(Selection::Centre.pick(o, &square), Some(square[2]));
        for s in Selection::ALL {
            assert_eq!(s.name().parse::<Selection>().unwrap(), s);
        }
        assert!(
            "nearest"
                .parse::<Selection>()
                .unwrap_err()
                .contains("closest")
        );
    }
}
