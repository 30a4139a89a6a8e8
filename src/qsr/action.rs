//! Action QSRs: the qualitative description of a command's target, with the same
//! [`Config`] as the perspective, so a move is "the point in sector s, ring r" and an
//! attack "the enemy in sector s, ring r, health h". Deployment samples candidate points
//! or targets, computes these, and ranks them by CN distance to the predicted action.
//!
//! * A target **point**: star sector of the point from the unit's centre, ring of the
//!   point's distance to the unit's **centre** (BW approximate distance), and RCC5 of the
//!   unit's box placed at the point against the walkable area (and, separately, against
//!   named regions) — where the unit would stand.
//! * A target **unit**: star sector between centres, ring of the BW **box distance**,
//!   qualitative health of the target.

use super::config::Config;
use super::neighbourhood::{Neighbourhood, TupleMetric};
use super::rcc::Rcc5;
use crate::game::{Rect, UnitState, UnitType, WALK_TILE, WalkGrid, box_distance};

/// The QSRs of a move target point relative to a unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PointQsr {
    pub star: u8,
    pub ring: u8,
    /// The unit's box at the point against the walkable area.
    pub walk: Rcc5,
}

impl PointQsr {
    /// As a tuple for [`point_metric`]: [star, ring, walk].
    pub fn tuple(&self) -> [u8; 3] {
        [self.star, self.ring, self.walk as u8]
    }
}

/// The QSRs of an attack target relative to a unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetQsr {
    pub star: u8,
    pub ring: u8,
    pub health: u8,
}

impl TargetQsr {
    /// As a tuple for [`target_metric`]: [star, ring, health].
    pub fn tuple(&self) -> [u8; 3] {
        [self.star, self.ring, self.health]
    }
}

/// The QSRs of point (x, y), pixels, relative to `unit`.
pub fn point_qsr(cfg: &Config, unit: &UnitState, x: i32, y: i32, walk: &WalkGrid) -> PointQsr {
    PointQsr {
        star: cfg.star.relation(x - unit.x, y - unit.y),
        ring: cfg.ring.to_point(unit.x, unit.y, x, y),
        walk: walk_rcc5(walk, &Rect::unit_box(unit.unit_type, x, y)),
    }
}

/// RCC5 of a unit of type `t` standing at (x, y) against a named region's rectangle.
pub fn point_region_rcc5(t: UnitType, x: i32, y: i32, region: &Rect) -> Rcc5 {
    Rcc5::between_rects(&Rect::unit_box(t, x, y), region)
}

/// RCC5 of a pixel rectangle against the walkable area of the grid, at walk-tile
/// resolution: `pp` if every walk tile under it is walkable, `dr` if none is, `po`
/// otherwise. Simplification: the walkable area is treated as one region larger than
/// any unit, so `eq` and `ppi` do not occur.
pub fn walk_rcc5(walk: &WalkGrid, r: &Rect) -> Rcc5 {
    let (x0, x1) = (r.left.div_euclid(WALK_TILE), r.right.div_euclid(WALK_TILE));
    let (y0, y1) = (r.top.div_euclid(WALK_TILE), r.bottom.div_euclid(WALK_TILE));
    let (mut any, mut all) = (false, true);
    for ty in y0..=y1 {
        for tx in x0..=x1 {
            if walk.walkable(tx, ty) {
                any = true;
            } else {
                all = false;
            }
        }
    }
    match (any, all) {
        (true, true) => Rcc5::Pp,
        (false, _) => Rcc5::Dr,
        (true, false) => Rcc5::Po,
    }
}

/// The QSRs of `target` relative to `unit`.
pub fn target_qsr(cfg: &Config, unit: &UnitState, target: &UnitState) -> TargetQsr {
    TargetQsr {
        star: cfg.star.relation(target.x - unit.x, target.y - unit.y),
        ring: cfg
            .ring
            .of_distance(box_distance(&unit.bbox(), &target.bbox())),
        health: cfg
            .health
            .of(target.health(), target.unit_type.data().max_health()),
    }
}

/// The CN distance over [`PointQsr::tuple`]s.
pub fn point_metric(cfg: &Config) -> TupleMetric {
    TupleMetric::new(&[
        cfg.star.neighbourhood(),
        cfg.ring.neighbourhood(),
        Rcc5::neighbourhood(),
    ])
}

/// The CN distance over [`TargetQsr::tuple`]s.
pub fn target_metric(cfg: &Config) -> TupleMetric {
    let n: [Neighbourhood; 3] = [
        cfg.star.neighbourhood(),
        cfg.ring.neighbourhood(),
        cfg.health.neighbourhood(),
    ];
    TupleMetric::new(&n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;
    use crate::qsr::{RingConfig, StarConfig};

    fn unit(x: i32, y: i32) -> UnitState {
        UnitState {
            id: 1,
            unit_type: UnitType::ProtossDragoon,
            player: 0,
            x,
            y,
            vx: 0.0,
            vy: 0.0,
            angle: 0.0,
            hp: 100,
            shields: 80,
            cooldown: 0,
            attacking: false,
            order: Default::default(),
            order_target: None,
            order_position: None,
            visible: true,
        }
    }

    #[test]
    fn point_and_target_qsrs() {
        let cfg = Config {
            star: StarConfig::Sectors(4),
            ring: RingConfig {
                width: 32,
                count: 4,
            },
            ..Config::default()
        };
        let mut walk = WalkGrid::open(64, 64);
        for ty in 0..64 {
            walk.set(40, ty, false); // a wall at x = 320..327 px
        }
        let me = unit(200, 200);
        let p = point_qsr(&cfg, &me, 260, 200, &walk);
        assert_eq!(p.star, 0); // east
        assert_eq!(p.ring, 1); // 60 px to the centre
        assert_eq!(p.walk, Rcc5::Pp);
        assert_eq!(point_qsr(&cfg, &me, 320, 200, &walk).walk, Rcc5::Po);
        assert_eq!(point_qsr(&cfg, &me, 200, -400, &walk).walk, Rcc5::Dr);
        let mut e = unit(200, 300);
        e.unit_type = UnitType::ZergHydralisk;
        e.hp = 20; // 20/80 = 25 %: medium-low
        e.shields = 0;
        let t = target_qsr(&cfg, &me, &e);
        assert_eq!(t.star, 1); // south (y down)
        assert_eq!(t.health, 1);
        let m = target_metric(&cfg);
        assert_eq!(m.distance(&t.tuple(), &[1, t.ring, 4]), 3);
        let r = Rect::new(250, 150, 400, 250);
        assert_eq!(
            point_region_rcc5(UnitType::ProtossDragoon, 300, 200, &r),
            Rcc5::Pp
        );
        assert_eq!(
            point_region_rcc5(UnitType::ProtossDragoon, 100, 200, &r),
            Rcc5::Dr
        );
    }
}
