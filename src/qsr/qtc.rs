//! The Qualitative Trajectory Calculus (Van de Weghe): how two moving points k and l move
//! relative to each other between two time steps, each component − , 0 or +.
//!
//! Components (QSRlib's "simplified" order q1, q2, q4, q5, plus q3):
//! * q1: k moves towards l (−), away (+), or neither (0), relative to l's previous
//!   position; q2 the same for l relative to k;
//! * q3 (faster/slower): − if k is slower than l, + if faster, 0 if equal. In Brood War a
//!   moving unit moves at its type's top speed, so this compares the two **type speeds**
//!   when both move (as the thesis does); when one moves it is the faster one; when
//!   neither moves it is 0;
//! * q4: k moves to the left (−) or right (+) of the directed line k→l; q5 the same for
//!   l on the line l→k. Left and right are as QSRlib computes them on a **y-up** plane;
//!   callers in screen coordinates (y down) negate y first so "left" is left as seen on
//!   screen.
//!
//! A component is non-zero only when the movement's projection exceeds the quantisation
//! threshold q (same unit as the positions).
//!
//! Values are encoded as `i8` −1, 0, +1; as categorical features (`u8`) they are 0, 1, 2
//! (`sign + 1`), so the per-component neighbourhood is the path − – 0 – +.

use super::calculi::{Calculus, Features, Pair, Scope, Search, Sides};
use super::config::Config;
use super::neighbourhood::Neighbourhood;
use crate::game::UnitState;
use serde::{Deserialize, Serialize};

/// Which QTC variant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QtcVariant {
    /// QTC_B: q1, q2.
    #[default]
    B,
    /// QTC_C: q1, q2, q4, q5.
    C,
    /// QTC_BC: QTC_C when the two are within a distance threshold, else QTC_B.
    Bc,
}

/// A QTC_C state (q1, q2, q4, q5) in −1/0/+1.
pub type QtcState = [i8; 4];

/// The QTC_C state of k moving k0 → k1 and l moving l0 → l1 with threshold q, computed
/// exactly as QSRlib does (its double-cross construction, in the same floating-point
/// order, so the zero cases agree bit for bit on real-valued traces).
///
/// q1 = − if v·(k1 − k0)/|v| > q with v = l0 − k0 (towards), + if < −q; q4 = − if
/// cross(v, k1 − k0)/|v| > q (left, y up), + if < −q; q2, q5 likewise for l.
pub fn qtc_c(k0: [f64; 2], k1: [f64; 2], l0: [f64; 2], l1: [f64; 2], q: f64) -> QtcState {
    let half = |a: f64, b: f64| (a - b) / 2.0;
    // The line through both previous positions, extended half their distance each way.
    let rl_ext = [
        [k0[0] + half(k0[0], l0[0]), k0[1] + half(k0[1], l0[1])],
        [l0[0] + half(l0[0], k0[0]), l0[1] + half(l0[1], k0[1])],
    ];
    // The line through k0 orthogonal to k0→l0.
    let rot = [
        [k0[0], k0[1]],
        [k0[0] + -(l0[1] - k0[1]), k0[1] + (l0[0] - k0[0])],
    ];
    let shift = [(rot[0][0] - rot[1][0]) / 2.0, (rot[0][1] - rot[1][1]) / 2.0];
    let trans_k = [
        [rot[0][0] + shift[0], rot[0][1] + shift[1]],
        [rot[1][0] + shift[0], rot[1][1] + shift[1]],
    ];
    let lk = [l0[0] - k0[0], l0[1] - k0[1]];
    let trans_l = [
        [trans_k[0][0] + lk[0], trans_k[0][1] + lk[1]],
        [trans_k[1][0] + lk[0], trans_k[1][1] + lk[1]],
    ];
    let q1 = test_constraint(k1, trans_k[0], trans_k[1], q);
    let q4 = -test_constraint(k1, rl_ext[0], rl_ext[1], q);
    let q2 = test_constraint(l1, trans_l[1], trans_l[0], q);
    let q5 = -test_constraint(l1, rl_ext[1], rl_ext[0], q);
    [q1, q2, q4, q5]
}

/// Side of `pos` relative to the directed line p1 → p2, −1 (test > 0) or +1 (test < 0),
/// 0 when its distance to the line is not above q.
fn test_constraint(pos: [f64; 2], p1: [f64; 2], p2: [f64; 2], q: f64) -> i8 {
    let (x0, y0) = (pos[0], pos[1]);
    let (x1, y1) = (p1[0], p1[1]);
    let (x2, y2) = (p2[0], p2[1]);
    let test = (x0 - x1) * (y2 - y1) - (x2 - x1) * (y0 - y1);
    let r0 = [x2 - x1, y2 - y1];
    let r1 = [x0 - x1, y0 - y1];
    let norm = (r0[0] * r0[0] + r0[1] * r0[1]).sqrt();
    let d = det2_lu(r0, r1).abs() / norm;
    if test > 0.0 && d.abs() > q {
        -1
    } else if test < 0.0 && d.abs() > q {
        1
    } else {
        0
    }
}

/// The determinant of the 2 × 2 matrix with rows r0, r1 as LAPACK's LU with partial
/// pivoting computes it (numpy's `linalg.det`), so rounding matches QSRlib.
fn det2_lu(r0: [f64; 2], r1: [f64; 2]) -> f64 {
    let (p, o, sign) = if r1[0].abs() > r0[0].abs() {
        (r1, r0, -1.0)
    } else {
        (r0, r1, 1.0)
    };
    if p[0] == 0.0 {
        return 0.0;
    }
    let l = o[0] / p[0];
    let u22 = o[1] - l * p[1];
    sign * (p[0] * u22)
}

/// q3, faster/slower, from the two units' type speeds (px/frame) and whether each moved.
pub fn speed_component(k_moves: bool, l_moves: bool, k_speed: f64, l_speed: f64) -> i8 {
    match (k_moves, l_moves) {
        (false, false) => 0,
        (true, false) => 1,
        (false, true) => -1,
        (true, true) => {
            if k_speed > l_speed {
                1
            } else if k_speed < l_speed {
                -1
            } else {
                0
            }
        }
    }
}

/// QSRlib's text form of components: "-", "0", "+" joined by commas.
pub fn format(components: &[i8]) -> String {
    let mut s = String::with_capacity(components.len() * 2);
    for (i, &c) in components.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push(match c {
            -1 => '-',
            0 => '0',
            _ => '+',
        });
    }
    s
}

/// Van de Weghe's conceptual-neighbourhood rule between two QTC states of equal length:
/// no component jumps − ↔ +, and no two components change in opposite "directions"
/// (one 0 → ± while another ± → 0). Equal states are not neighbours (distance 0).
pub fn neighbours(a: &[i8], b: &[i8]) -> bool {
    if a.len() != b.len() || a == b {
        return false;
    }
    let mut leaves_zero = false;
    let mut enters_zero = false;
    for (&x, &y) in a.iter().zip(b) {
        if (x - y).abs() > 1 {
            return false;
        }
        if x == 0 && y != 0 {
            leaves_zero = true;
        }
        if x != 0 && y == 0 {
            enters_zero = true;
        }
    }
    !(leaves_zero && enters_zero)
}

/// Index of a state of `n` components in 0..3ⁿ (component i contributes (sᵢ + 1)·3ⁿ⁻¹⁻ⁱ).
pub fn state_index(s: &[i8]) -> usize {
    s.iter().fold(0, |acc, &c| acc * 3 + (c + 1) as usize)
}

/// The state with index `i` of `n` components.
pub fn state_of_index(mut i: usize, n: usize) -> Vec<i8> {
    let mut v = vec![0i8; n];
    for k in (0..n).rev() {
        v[k] = (i % 3) as i8 - 1;
        i /= 3;
    }
    v
}

/// The neighbourhood graph of whole QTC states with `n` components (3ⁿ states, indexed
/// by [`state_index`]) under Van de Weghe's rule. Its diameter is 2, too coarse to rank
/// candidates: use [`component_neighbourhood`] per component for that.
pub fn state_neighbourhood(n: usize) -> Neighbourhood {
    let count = 3usize.pow(n as u32);
    let states: Vec<Vec<i8>> = (0..count).map(|i| state_of_index(i, n)).collect();
    let mut edges = Vec::new();
    for i in 0..count {
        for j in i + 1..count {
            if neighbours(&states[i], &states[j]) {
                edges.push((i, j));
            }
        }
    }
    Neighbourhood::from_edges(count, &edges)
}

/// The per-component neighbourhood − – 0 – + (values 0, 1, 2 = sign + 1).
pub fn component_neighbourhood() -> Neighbourhood {
    Neighbourhood::path(3)
}

/// QTC in the perspective: q1, q2, with `speed` q3, with QTC_C or QTC_BC q4, q5 (left and
/// right, swapped in a reflected frame as its sectors are), with each slot unit.
pub struct Qtc;

impl Calculus for Qtc {
    fn name(&self) -> &'static str {
        "qtc"
    }
    fn scope(&self) -> Scope {
        Scope::Slot(Sides::Both)
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        let signs = || ["-", "0", "+"].map(String::from).to_vec();
        let comp = || (component_neighbourhood(), signs());
        out.feature(format_args!("qtc_q1"), 3, &comp);
        out.feature(format_args!("qtc_q2"), 3, &comp);
        if cfg.qtc.speed {
            out.feature(format_args!("qtc_q3"), 3, &comp);
        }
        match cfg.qtc.variant {
            QtcVariant::B => {}
            QtcVariant::C => {
                out.feature(format_args!("qtc_q4"), 3, &comp);
                out.feature(format_args!("qtc_q5"), 3, &comp);
            }
            QtcVariant::Bc => {
                // −, 0, +, "far" (no left/right beyond the BC distance).
                let far = || {
                    let n = Neighbourhood::from_edges(4, &[(0, 1), (1, 2), (0, 3), (1, 3), (2, 3)]);
                    let mut v = signs();
                    v.push("far".to_string());
                    (n, v)
                };
                out.feature(format_args!("qtc_q4"), 4, &far);
                out.feature(format_args!("qtc_q5"), 4, &far);
            }
        }
    }
    fn pair(&self, cfg: &Config, p: &Pair, qsr: &mut Vec<u8>) {
        let (me, o) = (p.me, p.other);
        // Previous positions from this frame's velocities; y negated (screen → y up).
        let k1 = [me.x as f64, -(me.y as f64)];
        let k0 = [k1[0] - me.vx, k1[1] + me.vy];
        let l1 = [o.x as f64, -(o.y as f64)];
        let l0 = [l1[0] - o.vx, l1[1] + o.vy];
        let q = cfg.qtc.threshold;
        let s = qtc_c(k0, k1, l0, l1, q);
        qsr.push((s[0] + 1) as u8);
        qsr.push((s[1] + 1) as u8);
        if cfg.qtc.speed {
            let moves = |u: &UnitState| {
                let v = u.vx.hypot(u.vy);
                v > q && v > 0.0
            };
            let q3 = speed_component(
                moves(me),
                moves(o),
                me.unit_type.data().top_speed(),
                o.unit_type.data().top_speed(),
            );
            qsr.push((q3 + 1) as u8);
        }
        // Left and right swap in a reflected frame, as its sectors do.
        let side = |q: i8| (if p.axis.is_reflected() { -q } else { q } + 1) as u8;
        match cfg.qtc.variant {
            QtcVariant::B => {}
            QtcVariant::C => {
                qsr.push(side(s[2]));
                qsr.push(side(s[3]));
            }
            QtcVariant::Bc => {
                if p.dist as i64 <= cfg.qtc.bc_distance as i64 {
                    qsr.push(side(s[2]));
                    qsr.push(side(s[3]));
                } else {
                    qsr.push(3);
                    qsr.push(3);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn towards_away_left_right_y_up() {
        let k0 = [0.0, 0.0];
        let l0 = [10.0, 0.0];
        // k steps towards l, l stands still.
        assert_eq!(qtc_c(k0, [1.0, 0.0], l0, l0, 0.0), [-1, 0, 0, 0]);
        // k steps away, l steps towards k.
        assert_eq!(qtc_c(k0, [-1.0, 0.0], l0, [9.0, 0.0], 0.0), [1, -1, 0, 0]);
        // k steps up (y up): left of k→l; l steps up: right of l→k.
        assert_eq!(qtc_c(k0, [0.0, 1.0], l0, [10.0, 1.0], 0.0), [0, 0, -1, 1]);
        // Below the threshold nothing counts.
        assert_eq!(qtc_c(k0, [0.5, 0.5], l0, l0, 0.6), [0, 0, 0, 0]);
        assert_eq!(qtc_c(k0, [0.5, 0.7], l0, l0, 0.6), [0, 0, -1, 0]);
    }

    #[test]
    fn speed_compares_type_speeds_when_both_move() {
        assert_eq!(speed_component(true, true, 6.67, 5.49), 1);
        assert_eq!(speed_component(true, true, 5.0, 5.0), 0);
        assert_eq!(speed_component(true, true, 4.0, 5.0), -1);
        assert_eq!(speed_component(false, false, 4.0, 5.0), 0);
        assert_eq!(speed_component(true, false, 1.0, 5.0), 1);
        assert_eq!(speed_component(false, true, 9.0, 5.0), -1);
    }

    #[test]
    fn van_de_weghe_rule() {
        assert!(neighbours(&[-1, 0], &[0, 0]));
        assert!(!neighbours(&[-1, 0], &[1, 0])); // − ↔ +
        assert!(!neighbours(&[-1, 0], &[0, -1])); // one enters 0, one leaves
        assert!(neighbours(&[-1, -1], &[0, 0]));
        assert!(neighbours(&[0, 0], &[1, -1]));
        assert!(!neighbours(&[0, 0], &[0, 0]));
        let b = state_neighbourhood(2);
        assert_eq!(b.len(), 9);
        assert_eq!(b.diameter(), 2);
        let c = state_neighbourhood(4);
        assert_eq!(c.len(), 81);
        assert_eq!(c.diameter(), 2);
        assert_eq!(
            state_of_index(state_index(&[1, -1, 0, 1]), 4),
            vec![1, -1, 0, 1]
        );
        assert_eq!(format(&[-1, 0, 1]), "-,0,+");
    }
}
