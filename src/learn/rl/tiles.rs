//! States as active feature rows of a [`QFunction`]: a QSR state is a tabular key (every
//! relation's value at once) plus one key per relation (its value alone), so a state never
//! seen before still has values from the relations it shares with seen ones; a metric
//! state is tile-coded (several offset grids over each number, and over each slot's
//! (dx, dy) pair). Every state also has a bias row: the value of an action in any state.

use super::QFunction;
use crate::game::splitmix64;
use serde::{Deserialize, Serialize};

/// Which keys a QSR state gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QsrTiling {
    /// The whole state as one key (tabular SARSA).
    pub joint: bool,
    /// Each relation's value as its own key.
    pub single: bool,
}

impl Default for QsrTiling {
    fn default() -> Self {
        QsrTiling {
            joint: true,
            single: true,
        }
    }
}

/// Tile coding of a metric state: `tilings` grids offset by 1/`tilings` of a tile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricTiling {
    pub tilings: u8,
    /// Tile width of each number, in its unit (pixels, frames, pixels per frame, fraction).
    pub widths: Vec<f32>,
    /// Feature pairs tiled together (each slot's dx and dy).
    pub pairs: Vec<(u16, u16)>,
}

impl MetricTiling {
    /// Tiles for metric features named as the perspective names them: offsets and
    /// distances 48 px, velocities 2 px/frame, cooldown 6 frames, health fractions 1/4,
    /// flags and counts 1; each `X.dx` is paired with its `X.dy`.
    pub fn for_names(names: &[String], tilings: u8) -> Self {
        let widths = names
            .iter()
            .map(|n| match n.rsplit('.').next().unwrap_or("") {
                "dx" | "dy" | "dist" => 48.0,
                "dvx" | "dvy" | "vx" | "vy" => 2.0,
                "cooldown" => 6.0,
                "health" => 0.25,
                _ => 1.0,
            })
            .collect();
        let pairs = names
            .iter()
            .enumerate()
            .filter_map(|(i, n)| {
                let base = n.strip_suffix(".dx")?;
                let j = names.iter().position(|m| *m == format!("{base}.dy"))?;
                Some((i as u16, j as u16))
            })
            .collect();
        MetricTiling {
            tilings: tilings.max(1),
            widths,
            pairs,
        }
    }
}

/// How a state's feature vector becomes feature rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum StateCoding {
    /// Categorical QSR codes.
    Qsr(QsrTiling),
    /// Numbers, tile-coded.
    Metric(MetricTiling),
}

const BIAS: u64 = 0xB1A5;
const JOINT: u64 = 1 << 60;
const SINGLE: u64 = 2 << 60;
const TILE: u64 = 3 << 60;
const PAIR: u64 = 4 << 60;

fn mix(h: u64, x: u64) -> u64 {
    splitmix64(h ^ x.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

impl StateCoding {
    /// The rows of state `x` (the representation's features, as `StateSpec::encode_on`
    /// writes them) into `out` (cleared first). No allocation once `out` has grown.
    pub fn rows(&self, q: &QFunction, x: &[f32], out: &mut Vec<u32>) {
        out.clear();
        out.push(q.row(BIAS));
        match self {
            StateCoding::Qsr(t) => {
                if t.joint {
                    let h = x.iter().fold(JOINT, |h, v| mix(h, v.to_bits() as u64));
                    out.push(q.row(h));
                }
                if t.single {
                    for (i, v) in x.iter().enumerate() {
                        out.push(q.row(SINGLE | (i as u64) << 32 | v.to_bits() as u64));
                    }
                }
            }
            StateCoding::Metric(t) => {
                let cell = |i: usize, v: f32, k: u8| -> i64 {
                    let w = t.widths.get(i).copied().unwrap_or(1.0);
                    (v / w + k as f32 / t.tilings as f32).floor() as i64
                };
                for k in 0..t.tilings {
                    for (i, &v) in x.iter().enumerate() {
                        let h = mix(TILE | (k as u64) << 40 | i as u64, cell(i, v, k) as u64);
                        out.push(q.row(h));
                    }
                    for &(i, j) in &t.pairs {
                        let (i, j) = (i as usize, j as usize);
                        let (Some(&a), Some(&b)) = (x.get(i), x.get(j)) else {
                            continue;
                        };
                        let h = mix(
                            mix(
                                PAIR | (k as u64) << 40 | (i as u64) << 20 | j as u64,
                                cell(i, a, k) as u64,
                            ),
                            cell(j, b, k) as u64,
                        );
                        out.push(q.row(h));
                    }
                }
            }
        }
    }

    /// Checks the coding against a representation of `width` features.
    pub fn validate(&self, width: usize) -> Result<(), String> {
        match self {
            StateCoding::Qsr(t) if !t.joint && !t.single => {
                Err("qsr coding: neither joint nor single keys".into())
            }
            StateCoding::Metric(t) => {
                if t.widths.len() != width {
                    return Err(format!(
                        "metric coding: {} tile widths for {width} features",
                        t.widths.len()
                    ));
                }
                if let Some(w) = t.widths.iter().find(|w| !(**w > 0.0 && w.is_finite())) {
                    return Err(format!("metric coding: tile width {w} is not positive"));
                }
                if let Some(p) = t
                    .pairs
                    .iter()
                    .find(|p| p.0 as usize >= width || p.1 as usize >= width)
                {
                    return Err(format!(
                        "metric coding: pair {p:?} outside {width} features"
                    ));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_qsr_state_has_a_bias_a_joint_and_one_key_per_relation() {
        let q = QFunction::new(2, 16);
        let c = StateCoding::Qsr(QsrTiling::default());
        let mut a = Vec::new();
        let mut b = Vec::new();
        c.rows(&q, &[1.0, 2.0, 3.0], &mut a);
        c.rows(&q, &[1.0, 2.0, 4.0], &mut b);
        assert_eq!(a.len(), 5);
        // Same bias and first two relations; a different joint key and third relation.
        assert_eq!(a[0], b[0]);
        assert_ne!(a[1], b[1]);
        assert_eq!(a[2..4], b[2..4]);
        assert_ne!(a[4], b[4]);
    }

    #[test]
    fn near_metric_states_share_most_tiles_and_far_ones_few() {
        let names: Vec<String> = ["enemy0.dx", "enemy0.dy", "own.cooldown"]
            .map(String::from)
            .to_vec();
        let t = MetricTiling::for_names(&names, 4);
        assert_eq!(t.pairs, vec![(0, 1)]);
        let c = StateCoding::Metric(t);
        let q = QFunction::new(2, 20);
        let rows = |x: &[f32]| {
            let mut v = Vec::new();
            c.rows(&q, x, &mut v);
            v
        };
        let shared = |a: &[u32], b: &[u32]| a.iter().zip(b).filter(|(x, y)| x == y).count();
        let a = rows(&[10.0, 10.0, 0.0]);
        let near = rows(&[14.0, 10.0, 0.0]);
        let far = rows(&[300.0, -200.0, 0.0]);
        assert_eq!(a.len(), 1 + 4 * 4);
        assert!(shared(&a, &near) > shared(&a, &far));
        // The far state shares only the bias and the cooldown's tiles.
        assert_eq!(shared(&a, &far), 1 + 4);
    }

    #[test]
    fn a_coding_that_does_not_fit_its_representation_is_refused() {
        let t = MetricTiling::for_names(&["a.dx".to_string()], 2);
        assert!(StateCoding::Metric(t.clone()).validate(1).is_ok());
        let e = StateCoding::Metric(t).validate(3).unwrap_err();
        assert!(e.contains("1 tile widths for 3 features"), "{e}");
        let none = StateCoding::Qsr(QsrTiling {
            joint: false,
            single: false,
        });
        assert!(none.validate(4).is_err());
    }
}
