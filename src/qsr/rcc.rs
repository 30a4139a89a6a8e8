//! Region Connection Calculus between axis-aligned boxes: RCC8, and RCC5 on top of it,
//! with QSRlib's definitions and its quantisation factor q (a tolerance in the boxes'
//! units).
//!
//! For box a = (ax, ay, bx, by) and box b = (cx, cy, dx, dy) (min and max corners):
//! `eq` if the boxes are equal; `dc` if an axis gap exceeds 2q (ax − q > dx + q, …);
//! `tpp`/`tppi` if one is inside the other and some edge coordinate of the one is within
//! q of an edge coordinate of the other; `ntpp`/`ntppi` if inside otherwise; `ec` if the
//! q-widened boxes meet but the boxes do not overlap by more than the widening; `po`
//! otherwise. With q = 0 touching boxes are `ec`.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::Rect;
use crate::game::Region;
use serde::{Deserialize, Serialize};

/// An axis-aligned box with real coordinates, x1 ≤ x2, y1 ≤ y2. The y direction does not
/// matter to RCC.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxF {
    pub x1: f64,
    pub y1: f64,
    pub x2: f64,
    pub y2: f64,
}

impl BoxF {
    pub const fn new(x1: f64, y1: f64, x2: f64, y2: f64) -> Self {
        BoxF { x1, y1, x2, y2 }
    }

    /// A pixel rectangle with inclusive edges as the continuous area it covers:
    /// [left, right + 1] × [top, bottom + 1]. So two rectangles with adjacent pixel columns
    /// touch (`ec`) rather than overlap, and a 1-pixel point is a 1 × 1 square.
    pub fn from_rect(r: &Rect) -> Self {
        BoxF::new(
            r.left as f64,
            r.top as f64,
            r.right as f64 + 1.0,
            r.bottom as f64 + 1.0,
        )
    }

    /// The box centred at (x, y) with full width w and height h (QSRlib's convention).
    pub fn centred(x: f64, y: f64, w: f64, h: f64) -> Self {
        BoxF::new(x - w / 2.0, y - h / 2.0, x + w / 2.0, y + h / 2.0)
    }
}

/// The eight RCC8 relations of a with respect to b.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rcc8 {
    /// Disconnected.
    Dc = 0,
    /// Externally connected (touching).
    Ec = 1,
    /// Partially overlapping.
    Po = 2,
    /// a is a tangential proper part of b.
    Tpp = 3,
    /// a is a non-tangential proper part of b.
    Ntpp = 4,
    /// b is a tangential proper part of a.
    Tppi = 5,
    /// b is a non-tangential proper part of a.
    Ntppi = 6,
    /// Equal.
    Eq = 7,
}

impl Rcc8 {
    pub const ALL: [Rcc8; 8] = [
        Rcc8::Dc,
        Rcc8::Ec,
        Rcc8::Po,
        Rcc8::Tpp,
        Rcc8::Ntpp,
        Rcc8::Tppi,
        Rcc8::Ntppi,
        Rcc8::Eq,
    ];

    /// RCC8 of a with respect to b, with quantisation factor q (QSRlib's definition).
    pub fn between(a: &BoxF, b: &BoxF, q: f64) -> Rcc8 {
        if a == b {
            return Rcc8::Eq;
        }
        let (ax, ay, bx, by) = (a.x1, a.y1, a.x2, a.y2);
        let (cx, cy, dx, dy) = (b.x1, b.y1, b.x2, b.y2);
        if ax - q > dx + q || bx + q < cx - q || ay - q > dy + q || by + q < cy - q {
            return Rcc8::Dc;
        }
        let b_inside_a = ax <= cx && ay <= cy && bx >= dx && by >= dy;
        let a_inside_b = ax >= cx && ay >= cy && bx <= dx && by <= dy;
        // QSRlib compares each edge coordinate of a with both edges of b on that axis.
        let same_x = (ax - cx).abs() <= q
            || (ax - dx).abs() <= q
            || (bx - cx).abs() <= q
            || (bx - dx).abs() <= q;
        let same_y = (ay - cy).abs() <= q
            || (ay - dy).abs() <= q
            || (by - cy).abs() <= q
            || (by - dy).abs() <= q;
        if a_inside_b && (same_x || same_y) {
            return Rcc8::Tpp;
        }
        if b_inside_a && (same_x || same_y) {
            return Rcc8::Tppi;
        }
        if a_inside_b {
            return Rcc8::Ntpp;
        }
        if b_inside_a {
            return Rcc8::Ntppi;
        }
        // The q-widened edges meet, but the boxes themselves reach no further in.
        if (cx - q <= bx + q && cx - q >= bx)
            || (dx + q >= ax - q && dx + q <= ax)
            || (cy - q <= by + q && cy - q >= by)
            || (dy + q >= ay - q && dy + q <= ay)
        {
            return Rcc8::Ec;
        }
        Rcc8::Po
    }

    /// QSRlib's label.
    pub fn label(self) -> &'static str {
        match self {
            Rcc8::Dc => "dc",
            Rcc8::Ec => "ec",
            Rcc8::Po => "po",
            Rcc8::Tpp => "tpp",
            Rcc8::Ntpp => "ntpp",
            Rcc8::Tppi => "tppi",
            Rcc8::Ntppi => "ntppi",
            Rcc8::Eq => "eq",
        }
    }

    /// The RCC5 relation this one falls into.
    pub fn to_rcc5(self) -> Rcc5 {
        match self {
            Rcc8::Dc | Rcc8::Ec => Rcc5::Dr,
            Rcc8::Po => Rcc5::Po,
            Rcc8::Tpp | Rcc8::Ntpp => Rcc5::Pp,
            Rcc8::Tppi | Rcc8::Ntppi => Rcc5::Ppi,
            Rcc8::Eq => Rcc5::Eq,
        }
    }

    /// The RCC8 neighbourhood (Egenhofer's): DC–EC–PO, PO–TPP–NTPP, PO–TPPi–NTPPi,
    /// TPP–EQ, TPPi–EQ, indexed by `Rcc8 as usize`.
    pub fn neighbourhood() -> Neighbourhood {
        use Rcc8::*;
        let e = [
            (Dc, Ec),
            (Ec, Po),
            (Po, Tpp),
            (Tpp, Ntpp),
            (Po, Tppi),
            (Tppi, Ntppi),
            (Tpp, Eq),
            (Tppi, Eq),
        ];
        let edges: Vec<_> = e.iter().map(|&(a, b)| (a as usize, b as usize)).collect();
        Neighbourhood::from_edges(8, &edges)
    }
}

/// The five RCC5 relations of a with respect to b.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rcc5 {
    /// Discrete (disconnected or touching).
    Dr = 0,
    /// Partially overlapping.
    Po = 1,
    /// a is a proper part of b.
    Pp = 2,
    /// b is a proper part of a.
    Ppi = 3,
    /// Equal.
    Eq = 4,
}

impl Rcc5 {
    pub const ALL: [Rcc5; 5] = [Rcc5::Dr, Rcc5::Po, Rcc5::Pp, Rcc5::Ppi, Rcc5::Eq];
    /// Number of relations.
    pub const CARDINALITY: usize = 5;

    /// RCC5 of a with respect to b, with quantisation factor q.
    pub fn between(a: &BoxF, b: &BoxF, q: f64) -> Rcc5 {
        Rcc8::between(a, b, q).to_rcc5()
    }

    /// RCC5 of pixel rectangle a with respect to b (q = 0, see [`BoxF::from_rect`]).
    pub fn between_rects(a: &Rect, b: &Rect) -> Rcc5 {
        Self::between(&BoxF::from_rect(a), &BoxF::from_rect(b), 0.0)
    }

    /// From its index.
    pub fn from_index(i: u8) -> Option<Rcc5> {
        Self::ALL.get(i as usize).copied()
    }

    /// QSRlib's label.
    pub fn label(self) -> &'static str {
        match self {
            Rcc5::Dr => "dr",
            Rcc5::Po => "po",
            Rcc5::Pp => "pp",
            Rcc5::Ppi => "ppi",
            Rcc5::Eq => "eq",
        }
    }

    /// The neighbourhood DR–PO, PO–PP, PO–PPi, PP–EQ, PPi–EQ, indexed by `Rcc5 as usize`.
    pub fn neighbourhood() -> Neighbourhood {
        use Rcc5::*;
        let e = [(Dr, Po), (Po, Pp), (Po, Ppi), (Pp, Eq), (Ppi, Eq)];
        let edges: Vec<_> = e.iter().map(|&(a, b)| (a as usize, b as usize)).collect();
        Neighbourhood::from_edges(5, &edges)
    }
}

/// RCC5 in the perspective: of the unit's box with each named map region.
pub struct Regions;

impl Calculus for Regions {
    fn name(&self) -> &'static str {
        "regions"
    }
    fn scope(&self) -> Scope {
        Scope::Region
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("rcc5"), Rcc5::CARDINALITY, &|| {
            let names = Rcc5::ALL.iter().map(|r| r.label().to_string()).collect();
            (Rcc5::neighbourhood(), names)
        });
    }
    #[inline]
    fn region(&self, _cfg: &Config, u: &Own, r: &Region, qsr: &mut Vec<u8>) {
        qsr.push(Rcc5::between_rects(&u.my_box, &r.rect) as u8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(x1: f64, y1: f64, x2: f64, y2: f64) -> BoxF {
        BoxF::new(x1, y1, x2, y2)
    }

    #[test]
    fn rcc8_relations_with_and_without_quantisation() {
        let a = b(0.0, 0.0, 2.0, 2.0);
        assert_eq!(Rcc8::between(&a, &a, 0.0), Rcc8::Eq);
        assert_eq!(Rcc8::between(&a, &b(3.0, 0.0, 5.0, 2.0), 0.0), Rcc8::Dc);
        assert_eq!(Rcc8::between(&a, &b(2.0, 0.0, 4.0, 2.0), 0.0), Rcc8::Ec);
        assert_eq!(Rcc8::between(&a, &b(1.0, 1.0, 3.0, 3.0), 0.0), Rcc8::Po);
        assert_eq!(Rcc8::between(&a, &b(0.0, 0.0, 4.0, 4.0), 0.0), Rcc8::Tpp);
        assert_eq!(Rcc8::between(&a, &b(-1.0, -1.0, 4.0, 4.0), 0.0), Rcc8::Ntpp);
        assert_eq!(
            Rcc8::between(&b(-1.0, -1.0, 4.0, 4.0), &a, 0.0),
            Rcc8::Ntppi
        );
        assert_eq!(Rcc8::between(&b(0.0, 0.0, 4.0, 4.0), &a, 0.0), Rcc8::Tppi);
        // A 1-unit gap is dc with q = 0 but ec with q = 0.5 (gap ≤ 2q).
        let far = b(3.0, 0.0, 5.0, 2.0);
        assert_eq!(Rcc8::between(&a, &far, 0.5), Rcc8::Ec);
        assert_eq!(Rcc8::between(&a, &far, 0.49), Rcc8::Dc);
    }

    #[test]
    fn adjacent_pixel_rects_touch() {
        let a = Rect::new(0, 0, 9, 9);
        assert_eq!(Rcc5::between_rects(&a, &Rect::new(10, 0, 19, 9)), Rcc5::Dr);
        assert_eq!(Rcc5::between_rects(&a, &Rect::new(9, 0, 19, 9)), Rcc5::Po);
        assert_eq!(Rcc5::between_rects(&Rect::new(2, 2, 3, 3), &a), Rcc5::Pp);
        assert_eq!(Rcc5::between_rects(&a, &Rect::new(2, 2, 3, 3)), Rcc5::Ppi);
        assert_eq!(Rcc5::between_rects(&a, &a), Rcc5::Eq);
    }

    #[test]
    fn neighbourhoods() {
        let n = Rcc5::neighbourhood();
        assert_eq!(n.distance(Rcc5::Dr as usize, Rcc5::Eq as usize), 3);
        assert_eq!(n.distance(Rcc5::Pp as usize, Rcc5::Ppi as usize), 2);
        assert!(n.adjacent(Rcc5::Po as usize, Rcc5::Ppi as usize));
        let n8 = Rcc8::neighbourhood();
        assert_eq!(n8.distance(Rcc8::Dc as usize, Rcc8::Ntpp as usize), 4);
    }
}
