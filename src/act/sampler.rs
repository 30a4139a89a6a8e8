//! Monte-Carlo candidate points around a unit: the raw material from which a predicted
//! QSR move ("the point in sector s, ring r") becomes a map point.

use crate::game::{MapInfo, Position, Rect, UnitType};
use rand::RngExt;

/// Draws `n` points uniformly from the disc of radius `radius` (pixels) around `centre`,
/// keeping only those where a unit of type `unit` fits on walkable ground, into `out`
/// (cleared first). Rejection sampling in integer pixels (no trigonometry), so the same
/// seed gives the same points on every platform. At most `4 n` draws are made, so on a
/// mostly blocked map fewer than `n` points may come back.
pub fn sample_walkable_points<R: rand::Rng + ?Sized>(
    rng: &mut R,
    map: &MapInfo,
    unit: UnitType,
    centre: Position,
    radius: i32,
    n: usize,
    out: &mut Vec<Position>,
) {
    out.clear();
    let r = radius.max(1);
    let r2 = r as i64 * r as i64;
    let mut draws = 0;
    while out.len() < n && draws < 4 * n {
        draws += 1;
        let dx = rng.random_range(-r..=r);
        let dy = rng.random_range(-r..=r);
        if (dx as i64).pow(2) + (dy as i64).pow(2) > r2 {
            continue;
        }
        let p = Position::new(centre.x + dx, centre.y + dy);
        if fits(map, unit, p) {
            out.push(p);
        }
    }
}

/// Whether a unit of type `unit` centred at `p` stands wholly on walkable tiles inside the map.
pub fn fits(map: &MapInfo, unit: UnitType, p: Position) -> bool {
    let b = Rect::unit_box(unit, p.x, p.y);
    b.left >= 0
        && b.top >= 0
        && b.right < map.width as i32
        && b.bottom < map.height as i32
        && (unit.data().flyer || map.walk.rect_walkable(&b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn points_are_in_the_disc_walkable_and_seeded() {
        let mut map = MapInfo::open("t", 640, 640);
        for ty in 0..80 {
            map.walk.set(40, ty, false); // a wall at x = 320..327
        }
        let c = Position::new(300, 300);
        let mut a = Vec::new();
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        sample_walkable_points(
            &mut rng,
            &map,
            UnitType::ProtossDragoon,
            c,
            100,
            200,
            &mut a,
        );
        assert!(a.len() > 100);
        for p in &a {
            let (dx, dy) = (p.x - c.x, p.y - c.y);
            assert!(dx * dx + dy * dy <= 100 * 100);
            let b = Rect::unit_box(UnitType::ProtossDragoon, p.x, p.y);
            assert!(b.right < 320 || b.left > 327, "{p:?} overlaps the wall");
        }
        let mut b = Vec::new();
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        sample_walkable_points(
            &mut rng,
            &map,
            UnitType::ProtossDragoon,
            c,
            100,
            200,
            &mut b,
        );
        assert_eq!(a, b);
    }
}
