//! Reference frames: which way sector 0 of a star relation points.
//!
//! * [`Frame::Map`] — allocentric (the map's fixed frame, sector 0 = east): what every
//!   relation was before frames existed, and the default.
//! * [`Frame::Enemy`] — relative to the threat: sector 0 points from the acting unit's
//!   centre to the centre of its **nearest visible living enemy** (BW box distance, ties
//!   by id — the same order as the enemy slots, so that enemy is always `enemy0`). With no
//!   enemy in sight it points to where the unit heads for on its way to the map's region
//!   `p<player>_goal` (the map's annotation of where the player's fight is, which the
//!   `builtin` agent attack-moves to): the goal's centre when it can be walked to in a
//!   straight line, else along the walking route (`MapInfo::goal_heading`), so that on a
//!   map of corridors "forward" is along the corridor, the same on a mirrored map, and not
//!   at a goal behind a wall (where "forward" would be the wall and walking on a turn to
//!   the left or right that a mirror swaps); on a map without a goal, the map frame.
//! * [`Frame::Handed`] — the enemy frame, reflected (sectors counted the other way round)
//!   where the walking route to the goal turns left next (on its last straight: turned
//!   left last; [`crate::game::Turn`]), so that the route always turns right. A mirror
//!   swaps the route's left and right turns, and the reflection swaps them back: on a
//!   mirrored map every star relation of this frame is what it was on the map. Rotation
//!   alone (the enemy frame) cannot undo a mirror — on The Fall of the Empire's snake of
//!   corridors the route turns right, left, right (left, right, left mirrored), and what
//!   the expert does beside a wall on its right is learned for a wall on its left. On a
//!   map whose route has no turns (an open arena) it is the enemy frame.
//! * [`Frame::Facing`] — intrinsic, like OPRA's: sector 0 points along the unit's own
//!   heading (`UnitState::angle`).
//!
//! Why the nearest enemy and not the centroid of the k nearest: it is an integer offset,
//! so its rotation is exact (the nearest enemy itself is exactly sector 0, and the
//! star's exactness argument on axes and diagonals still holds for the rotated integer
//! offsets); it is defined from the first enemy slot alone, so every view and every
//! observation agree on it; and it is the unit a kiting unit turns its back on. The price
//! is a frame that jumps when two enemies swap as nearest (the labels jump with it, as
//! both are computed from the same observation).
//!
//! The transforms are nalgebra's: the facing frame is a rotation (`UnitComplex`, built
//! from the heading), the enemy frame a rotation scaled by the length of its integer
//! reference offset (a `Matrix2<i64>`, exact), and the handed frame that rotation followed
//! by the reflection `diag(1, −1)` (exact too). Offsets are rotated into the frame, i.e.
//! by the inverse of the frame's own rotation.
//!
//! A frame is applied by rotating an offset (dx, dy) before its star relation: to the
//! perspective's slots, landmarks and own motion (`qsr::Config::frame`), and to the action
//! QSRs, in labels and in the realisation (`ActionSpec::frame`), from the same
//! [`FrameRefs`] computed once per unit and frame. Distances, QTC's towards/away, RCC5
//! and health do not depend on a frame; QTC's left/right (q4, q5) swap in a reflected
//! frame; QSRlib's cardinal directions stay in the map's frame. No allocation anywhere
//! here.

use super::star::StarConfig;
use crate::game::{MapInfo, Turn, UnitState, box_distance};
use nalgebra::{Matrix2, UnitComplex, Vector2};
use serde::{Deserialize, Serialize};

/// Which way sector 0 of the star relations points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// The map's frame: sector 0 = east (allocentric).
    #[default]
    Map,
    /// Towards the nearest visible living enemy; when none is visible, towards the
    /// player's goal region; else the map's frame.
    Enemy,
    /// Along the unit's own heading (intrinsic).
    Facing,
    /// The enemy frame, reflected where the route to the goal turns left next, so that a
    /// mirrored map looks the same.
    Handed,
}

impl Frame {
    pub const ALL: [Frame; 4] = [Frame::Map, Frame::Enemy, Frame::Facing, Frame::Handed];
    /// The frames a representation search draws from: those that existed before the
    /// handed frame, so that a search draws what it drew before (`handed` is chosen with
    /// `train --frame handed`).
    pub const DRAWN: [Frame; 3] = [Frame::Map, Frame::Enemy, Frame::Facing];

    /// Whether this is the map frame (for `skip_serializing_if`: files written with the
    /// default frame stay byte-identical to those written before frames existed).
    pub fn is_map(&self) -> bool {
        *self == Frame::Map
    }

    pub fn name(self) -> &'static str {
        match self {
            Frame::Map => "map",
            Frame::Enemy => "enemy",
            Frame::Facing => "facing",
            Frame::Handed => "handed",
        }
    }

    /// Whether the frame points at the nearest enemy (and, with none in sight, along the
    /// route to the goal): the enemy and handed frames.
    pub fn follows_enemy(self) -> bool {
        matches!(self, Frame::Enemy | Frame::Handed)
    }
}

impl std::str::FromStr for Frame {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Frame::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown frame `{s}` (known: map, enemy, facing, handed)"))
    }
}

/// What any frame of one unit in one frame (of the game) is computed from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameRefs {
    /// Offset (pixels, y down) from the unit's centre to its nearest visible living
    /// enemy's centre (box distance, ties by id); `None` when no enemy is visible.
    pub enemy: Option<(i32, i32)>,
    /// The unit's facing, radians, 0 = east, clockwise on screen.
    pub facing: f64,
    /// Offset (pixels) from the unit's centre to where it heads for on its way to its
    /// player's goal region (`p0_goal` for player 0; `MapInfo::goal_heading`), `None`
    /// when the map names none: the enemy frame's direction while no enemy is in sight.
    pub goal: Option<(i32, i32)>,
    /// The side the unit's route to its goal turns to next (`MapInfo::goal_turn`): the
    /// handed frame reflects where it is `Left`.
    pub turn: Turn,
}

impl FrameRefs {
    /// The references of `me` among `enemies` (those visible and alive count) on `map`.
    pub fn of(me: &UnitState, enemies: &[UnitState], map: &MapInfo) -> FrameRefs {
        FrameRefs {
            enemy: nearest_enemy(me, enemies).map(|e| (e.x - me.x, e.y - me.y)),
            facing: me.angle,
            goal: map.goal_heading(me),
            turn: map.goal_turn(me),
        }
    }

    /// The axis of frame `f`.
    pub fn axis(&self, f: Frame) -> Axis {
        match f {
            Frame::Map => Axis::Map,
            Frame::Enemy => match (self.enemy, self.goal) {
                (Some((x, y)), _) if (x, y) != (0, 0) => Axis::Toward(x, y),
                (None, Some((x, y))) if (x, y) != (0, 0) => Axis::Toward(x, y),
                _ => Axis::Map,
            },
            Frame::Facing => Axis::angle(self.facing),
            Frame::Handed => match self.axis(Frame::Enemy) {
                Axis::Toward(x, y) if self.turn == Turn::Left => Axis::Reflected(x, y),
                a => a,
            },
        }
    }
}

/// The nearest visible living unit of `enemies` to `me` by (BW box distance, id): the
/// enemy slots' order.
pub fn nearest_enemy<'a>(me: &UnitState, enemies: &'a [UnitState]) -> Option<&'a UnitState> {
    let my_box = me.bbox();
    enemies
        .iter()
        .filter(|e| e.visible && e.hp > 0)
        .min_by_key(|e| (box_distance(&my_box, &e.bbox()), e.id))
}

/// A frame's 0 direction for one unit: offsets are rotated so that it becomes east.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// No rotation.
    Map,
    /// Towards an integer offset (pixels): rotations in exact integer arithmetic.
    Toward(i32, i32),
    /// Along a direction: the rotation from east to it (clockwise on screen).
    Angle(UnitComplex<f64>),
    /// Towards an integer offset like `Toward`, then reflected across that direction:
    /// sectors count counter-clockwise on screen (a mirrored map's clockwise).
    Reflected(i32, i32),
}

/// The rotation that takes the integer direction r to east, scaled by |r|: row-major
/// [rx ry; −ry rx], which maps r to (|r|², 0) and changes no direction.
#[inline]
fn toward_matrix<T: nalgebra::Scalar + std::ops::Neg<Output = T> + Copy>(
    rx: T,
    ry: T,
) -> Matrix2<T> {
    Matrix2::new(rx, ry, -ry, rx)
}

/// [`toward_matrix`] followed by the reflection diag(1, −1) across east: row-major
/// [rx ry; ry −rx].
#[inline]
fn reflected_matrix<T: nalgebra::Scalar + std::ops::Neg<Output = T> + Copy>(
    rx: T,
    ry: T,
) -> Matrix2<T> {
    Matrix2::new(rx, ry, ry, -rx)
}

impl Axis {
    /// The axis at `radians` from east, clockwise on screen.
    pub fn angle(radians: f64) -> Axis {
        if radians == 0.0 || !radians.is_finite() {
            // Exactly east (or no heading known): no rotation, exactly.
            return Axis::Map;
        }
        Axis::Angle(UnitComplex::new(radians))
    }

    /// The axis's direction, degrees clockwise from east (0 for the map frame).
    pub fn degrees(&self) -> f64 {
        match *self {
            Axis::Map => 0.0,
            Axis::Toward(rx, ry) | Axis::Reflected(rx, ry) => {
                (ry as f64).atan2(rx as f64).to_degrees()
            }
            Axis::Angle(r) => r.angle().to_degrees(),
        }
    }

    /// Whether directions in this frame are reflected (counted the other way round).
    pub fn is_reflected(&self) -> bool {
        matches!(self, Axis::Reflected(..))
    }

    /// The map's bearing (degrees clockwise from east) of the direction `degrees`
    /// clockwise from this frame's sector 0 (what the per-sector calculi probe).
    pub fn bearing(&self, degrees: f64) -> f64 {
        if self.is_reflected() {
            self.degrees() - degrees
        } else {
            self.degrees() + degrees
        }
    }

    /// Offset (dx, dy) in this frame, as an integer offset when the transform is exact:
    /// `Toward(rx, ry)` maps (dx, dy) to (dx·rx + dy·ry, dy·rx − dx·ry) — the rotation
    /// scaled by |r|, which changes no direction.
    #[inline]
    fn exact(&self, dx: i32, dy: i32) -> Option<(i64, i64)> {
        let d = Vector2::new(dx as i64, dy as i64);
        let v = match *self {
            Axis::Map => d,
            Axis::Toward(rx, ry) => toward_matrix(rx as i64, ry as i64) * d,
            Axis::Reflected(rx, ry) => reflected_matrix(rx as i64, ry as i64) * d,
            Axis::Angle(_) => return None,
        };
        Some((v.x, v.y))
    }

    /// Offset (dx, dy) in this frame (real-valued; the direction is what matters).
    #[inline]
    pub fn rotate_f64(&self, dx: f64, dy: f64) -> (f64, f64) {
        let d = Vector2::new(dx, dy);
        let v = match *self {
            Axis::Map => d,
            Axis::Toward(rx, ry) => toward_matrix(rx as f64, ry as f64) * d,
            Axis::Reflected(rx, ry) => reflected_matrix(rx as f64, ry as f64) * d,
            Axis::Angle(r) => r.inverse_transform_vector(&d),
        };
        (v.x, v.y)
    }

    /// The star relation of integer offset (dx, dy) in this frame; `Map` is exactly
    /// `star.relation(dx, dy)`.
    #[inline]
    pub fn star(&self, star: &StarConfig, dx: i32, dy: i32) -> u8 {
        match (self, self.exact(dx, dy)) {
            (Axis::Map, _) => star.relation(dx, dy),
            (_, Some((x, y))) => star.relation_i64(x, y),
            (_, None) => {
                if dx == 0 && dy == 0 {
                    return star.same();
                }
                let (x, y) = self.rotate_f64(dx as f64, dy as f64);
                star.relation_f64(x, y)
            }
        }
    }

    /// The star relation of a real-valued offset (a velocity) in this frame; `Map` is
    /// exactly `star.relation_f64(dx, dy)`.
    #[inline]
    pub fn star_f64(&self, star: &StarConfig, dx: f64, dy: f64) -> u8 {
        if dx == 0.0 && dy == 0.0 {
            return star.same();
        }
        let (x, y) = self.rotate_f64(dx, dy);
        star.relation_f64(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;
    use proptest::prelude::*;

    /// An offset as the frames' transforms are written out by hand: (dx·rx + dy·ry,
    /// dy·rx − dx·ry) towards r, (dx·rx + dy·ry, dx·ry − dy·rx) reflected, and
    /// (dx·cos + dy·sin, dy·cos − dx·sin) along a heading. Trained models depend on every
    /// relation, so nalgebra's transforms must give these bit for bit.
    fn by_hand(axis: &Axis, radians: f64, dx: f64, dy: f64) -> (f64, f64) {
        match *axis {
            Axis::Map => (dx, dy),
            Axis::Toward(rx, ry) => {
                let (rx, ry) = (rx as f64, ry as f64);
                (dx * rx + dy * ry, dy * rx - dx * ry)
            }
            Axis::Reflected(rx, ry) => {
                let (rx, ry) = (rx as f64, ry as f64);
                (dx * rx + dy * ry, dx * ry - dy * rx)
            }
            Axis::Angle(_) => {
                let (cos, sin) = (radians.cos(), radians.sin());
                (dx * cos + dy * sin, dy * cos - dx * sin)
            }
        }
    }

    proptest! {
        #[test]
        fn transforms_are_the_hand_written_rotations_bit_for_bit(
            rx in -4000i32..4000, ry in -4000i32..4000,
            dx in -4000i32..4000, dy in -4000i32..4000,
            radians in -7.0f64..7.0,
            fx in -600.0f64..600.0, fy in -600.0f64..600.0,
        ) {
            let s = StarConfig::Sectors(16);
            let axes = [Axis::Toward(rx, ry), Axis::Reflected(rx, ry), Axis::angle(radians)];
            for a in axes {
                for (x, y) in [(dx as f64, dy as f64), (fx, fy)] {
                    let (nx, ny) = a.rotate_f64(x, y);
                    let (hx, hy) = by_hand(&a, radians, x, y);
                    prop_assert_eq!((nx.to_bits(), ny.to_bits()), (hx.to_bits(), hy.to_bits()));
                }
                if let Some((ex, ey)) = a.exact(dx, dy) {
                    let (hx, hy) = by_hand(&a, radians, dx as f64, dy as f64);
                    prop_assert_eq!((ex as f64, ey as f64), (hx, hy));
                    prop_assert_eq!(a.star(&s, dx, dy), s.relation_i64(ex, ey));
                }
            }
            let deg = Axis::angle(radians).degrees();
            prop_assert_eq!(deg.to_bits(), radians.sin().atan2(radians.cos()).to_degrees().to_bits());
        }
    }

    #[test]
    fn the_enemy_frame_points_at_the_nearest_enemy() {
        let s = StarConfig::Sectors(8);
        let me = UnitState::new(1, UnitType::ProtossDragoon, 0, 500, 500);
        let mut far = UnitState::new(9, UnitType::ZergHydralisk, 1, 500, 100);
        let near = UnitState::new(8, UnitType::ZergHydralisk, 1, 500, 700); // south
        let mut hidden = UnitState::new(7, UnitType::ZergHydralisk, 1, 520, 500);
        hidden.visible = false;
        let open = MapInfo::open("open", 1000, 1000);
        let refs = FrameRefs::of(&me, &[far.clone(), near.clone(), hidden.clone()], &open);
        assert_eq!(refs.enemy, Some((0, 200)));
        let a = refs.axis(Frame::Enemy);
        // The nearest enemy is sector 0; what is south of it in the map frame (behind
        // the unit, seen from the enemy) is sector 4; east of the unit is "to its left
        // facing the enemy": 270° clockwise from the enemy's direction.
        assert_eq!(a.star(&s, 0, 200), 0);
        assert_eq!(a.star(&s, 0, -50), 4);
        assert_eq!(a.star(&s, 30, 0), 6);
        assert_eq!(a.star(&s, 0, 0), 8);
        assert_eq!(a.star_f64(&s, 0.0, 3.0), 0);
        assert_eq!(Axis::Map.star(&s, 30, 0), s.relation(30, 0));
        // No enemy in sight (or only a dead one): the map frame.
        far.hp = 0;
        assert_eq!(
            FrameRefs::of(&me, &[far.clone(), hidden.clone()], &open).axis(Frame::Enemy),
            Axis::Map
        );
        // ... unless the map names the player's goal: then towards it (only player 0's).
        let region = |name: &str, x: i32| crate::game::Region {
            name: name.into(),
            rect: crate::game::Rect::new(x - 10, 490, x + 10, 510),
        };
        let mut goals = open.clone();
        goals.regions = vec![region("p1_goal", 100), region("p0_goal", 900)];
        let r = FrameRefs::of(&me, &[far.clone(), hidden.clone()], &goals);
        assert_eq!(r.goal, Some((400, 0)));
        assert_eq!(r.axis(Frame::Enemy), Axis::Toward(400, 0));
        assert_eq!(r.axis(Frame::Map), Axis::Map);
        // A visible enemy still decides.
        let with_enemy = FrameRefs::of(&me, std::slice::from_ref(&near), &goals);
        assert_eq!(with_enemy.axis(Frame::Enemy), Axis::Toward(0, 200));
        // A wall between the unit and its goal (a corridor's end): towards the gap in it
        // that the walking route takes, not at the goal behind the wall.
        let mut walled = MapInfo::open("walled", 1000, 1000);
        for ty in 0..125 {
            if !(10..20).contains(&ty) {
                walled.walk.set(87, ty, false);
            }
        }
        walled.regions = goals.regions.clone();
        let w = FrameRefs::of(&me, &[far, hidden], &walled);
        let (gx, gy) = w.goal.unwrap();
        assert!(
            gy < -200 && gx > 0,
            "heads for ({gx}, {gy}): up to the gap at y 80..160"
        );
        assert_eq!(w.axis(Frame::Enemy), Axis::Toward(gx, gy));
        // Facing south: the same as the enemy frame towards the south here.
        let f = FrameRefs {
            enemy: None,
            facing: std::f64::consts::FRAC_PI_2,
            goal: None,
            turn: Turn::Straight,
        }
        .axis(Frame::Facing);
        for (dx, dy) in [(0, 200), (0, -50), (30, 0), (17, -90)] {
            assert_eq!(f.star(&s, dx, dy), a.star(&s, dx, dy), "({dx}, {dy})");
        }
        assert_eq!("enemy".parse::<Frame>().unwrap(), Frame::Enemy);
        assert!("ego".parse::<Frame>().unwrap_err().contains("facing"));
    }
}
