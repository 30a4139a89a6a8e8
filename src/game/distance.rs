//! Brood War's distance arithmetic: the engine's approximate distance and the gap
//! between unit boxes that weapon ranges are measured on.

use super::Rect;

/// BW's integer approximation of the Euclidean length of (dx, dy), pixels.
///
/// With max = max(|dx|, |dy|), min = min(|dx|, |dy|): if min ≤ max/4 the result is
/// max, otherwise (3·min/8)/32 + 3·min/8 + max − max/16 − max/64, all in integer
/// arithmetic (bw_units.md). It overestimates by up to ~6 % and underestimates by ~3 %.
pub fn approx_distance(dx: i32, dy: i32) -> i32 {
    let (a, b) = (dx.unsigned_abs(), dy.unsigned_abs());
    let (min, max) = if a < b { (a, b) } else { (b, a) };
    if min <= max / 4 {
        return max as i32;
    }
    let min_calc = (3 * min) / 8;
    (min_calc / 32 + min_calc + max - max / 16 - max / 64) as i32
}

/// The per-axis gaps between two boxes, pixels (0 on an axis where they overlap),
/// as BWAPI's `Unit::getDistance` computes them: left − (other.right + 1).
pub fn box_gaps(a: &Rect, b: &Rect) -> (i32, i32) {
    let gap = |lo_a: i32, hi_a: i32, lo_b: i32, hi_b: i32| {
        let g = lo_a - (hi_b + 1);
        if g >= 0 {
            g
        } else {
            (lo_b - (hi_a + 1)).max(0)
        }
    };
    (
        gap(a.left, a.right, b.left, b.right),
        gap(a.top, a.bottom, b.top, b.bottom),
    )
}

/// BW's distance between two unit boxes, pixels: the approximate length of the gaps.
/// Weapon ranges compare against this.
pub fn box_distance(a: &Rect, b: &Rect) -> i32 {
    let (dx, dy) = box_gaps(a, b);
    approx_distance(dx, dy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;

    #[test]
    fn approx_distance_is_bw_arithmetic() {
        assert_eq!(approx_distance(0, 0), 0);
        assert_eq!(approx_distance(100, 0), 100);
        assert_eq!(approx_distance(0, -100), 100);
        assert_eq!(approx_distance(100, 25), 100); // min <= max/4
        // 3*100/8 = 37; 37/32 = 1; 1 + 37 + 100 - 6 - 1 = 131 (true length 141.4)
        assert_eq!(approx_distance(100, 100), 131);
        assert_eq!(approx_distance(-100, 100), 131);
    }

    #[test]
    fn box_distance_measures_between_edges() {
        // Two Dragoons side by side, centres 40 px apart: boxes 15/16 px wide each side.
        let a = Rect::unit_box(UnitType::ProtossDragoon, 100, 100);
        let b = Rect::unit_box(UnitType::ProtossDragoon, 140, 100);
        // a.right = 116, b.left = 125: gap = 125 - 117 = 8
        assert_eq!(box_gaps(&a, &b), (8, 0));
        assert_eq!(box_distance(&a, &b), 8);
        assert_eq!(box_distance(&b, &a), 8);
        let c = Rect::unit_box(UnitType::ProtossDragoon, 110, 100);
        assert_eq!(box_distance(&a, &c), 0);
    }
}
