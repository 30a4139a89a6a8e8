//! k-nearest-neighbour classification with per-feature weights, the case-based approach of
//! Floyd's learning by observation in RoboCup: a categorical feature contributes 0 when equal
//! and 1 when not (overlap), a numeric one its difference scaled by the training range, a
//! missing value 1. The distance is the weighted mean of these per-feature distances.
//!
//! The case base is a compact row-major copy of the training rows (serialisable, for
//! behaviour models); prediction from a [`FeatureRow`] does not allocate. Feature weights are
//! given, or each feature's information gain on the class (Floyd's weighting), or both
//! multiplied.

use crate::learn::dataset::{Dataset, MISSING_CLASS};
use crate::learn::row::DataRow;
use crate::learn::{Classifier, FeatureRow, LearnError};

/// Largest k (the neighbour list is a fixed array, so prediction needs no allocation).
pub const MAX_K: usize = 64;

/// k-NN options: the number of neighbours, the feature weights, distance weighting of votes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct KnnOptions {
    /// Neighbours voting, 1..=[`MAX_K`].
    pub k: usize,
    /// One weight ≥ 0 per attribute; empty means all 1.
    pub weights: Vec<f64>,
    /// Weight each neighbour's vote by 1 / (distance + 1e-6) instead of 1.
    pub distance_weighted: bool,
    /// Multiply each feature's weight by its information gain on the class over the
    /// training rows (numeric features: of the split at the median), normalised to mean 1,
    /// each at least 0.01.
    pub gain_weights: bool,
    /// Keep at most this many training rows as cases (a regular stride over them); 0 = all.
    pub max_cases: usize,
}

impl Default for KnnOptions {
    fn default() -> Self {
        Self {
            k: 5,
            weights: Vec::new(),
            distance_weighted: false,
            gain_weights: false,
            max_cases: 0,
        }
    }
}

/// A k-NN classifier: its options and, once fitted, its case base.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Knn {
    pub options: KnnOptions,
    classes: usize,
    /// Per attribute: numeric (else nominal).
    numeric: Vec<bool>,
    /// Per attribute: 1 / (training range) for numeric, 0 for nominal.
    inv_range: Vec<f64>,
    /// The weight of each attribute actually used.
    weights: Vec<f64>,
    /// The cases, row-major (`cases[t * attributes + a]`): nominal codes or values, NaN missing.
    cases: Vec<f64>,
    labels: Vec<u16>,
    case_weights: Vec<f64>,
}

impl Knn {
    pub fn new(options: KnnOptions) -> Self {
        Self {
            options,
            ..Default::default()
        }
    }

    /// Number of classes (0 before fitting).
    pub fn num_classes(&self) -> usize {
        self.classes
    }

    /// Number of cases kept.
    pub fn num_cases(&self) -> usize {
        self.labels.len()
    }

    /// The weight of each attribute in the distance.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The distance between `row` of `data` and the `t`-th case, in [0, 1].
    pub fn distance(&self, data: &Dataset, row: usize, t: usize) -> f64 {
        self.distance_row(&DataRow(data, row), t)
    }

    /// The distance between a feature row and the `t`-th case, in [0, 1].
    pub fn distance_row<R: FeatureRow + ?Sized>(&self, row: &R, t: usize) -> f64 {
        let m = self.numeric.len();
        let case = &self.cases[t * m..(t + 1) * m];
        let mut d = 0.0;
        let mut wsum = 0.0;
        for (a, &w) in self.weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            wsum += w;
            let y = case[a];
            let delta = if self.numeric[a] {
                match row.numeric(a) {
                    Some(x) if !y.is_nan() => ((x - y).abs() * self.inv_range[a]).min(1.0),
                    _ => 1.0,
                }
            } else {
                match row.nominal(a) {
                    Some(x) if !y.is_nan() && x as f64 == y => 0.0,
                    _ => 1.0,
                }
            };
            d += w * delta;
        }
        if wsum == 0.0 { 0.0 } else { d / wsum }
    }

    /// Checks a model read from a file against `k` classes and `m` attributes.
    pub fn check(&self, k: usize, m: usize) -> Result<(), String> {
        let n = self.labels.len();
        let ok = self.classes == k
            && self.numeric.len() == m
            && self.inv_range.len() == m
            && self.weights.len() == m
            && self.cases.len() == n * m
            && self.case_weights.len() == n
            && self.labels.iter().all(|&l| (l as usize) < k)
            && (1..=MAX_K).contains(&self.options.k);
        if ok {
            Ok(())
        } else {
            Err("kNN case base does not match its classes or attributes".into())
        }
    }

    /// The class distribution of a feature row into `out` (length: classes); no allocation.
    /// Ties in distance go to the earlier case, so the result is deterministic.
    pub fn distribution_row<R: FeatureRow + ?Sized>(&self, row: &R, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        let k = self.options.k.clamp(1, MAX_K).min(self.labels.len());
        let mut best = [(f64::INFINITY, u32::MAX); MAX_K];
        let mut held = 0;
        for t in 0..self.labels.len() {
            let d = self.distance_row(row, t);
            if held == k && d >= best[k - 1].0 {
                continue;
            }
            let mut i = held.min(k - 1);
            if held < k {
                held += 1;
            }
            while i > 0 && d < best[i - 1].0 {
                best[i] = best[i - 1];
                i -= 1;
            }
            best[i] = (d, t as u32);
        }
        for &(d, t) in &best[..held] {
            let w = self.case_weights[t as usize]
                * if self.options.distance_weighted {
                    1.0 / (d + 1e-6)
                } else {
                    1.0
                };
            out[self.labels[t as usize] as usize] += w;
        }
        let s: f64 = out.iter().sum();
        if s > 0.0 {
            out.iter_mut().for_each(|v| *v /= s);
        }
    }
}

/// Information gain of each attribute on the class over `rows` (numeric attributes: of the
/// split at the median), normalised to mean 1, each at least 0.01 (all 1 without any gain).
pub fn information_gains(data: &Dataset, rows: &[u32]) -> Vec<f64> {
    let k = data.num_classes();
    let labels = data.labels();
    let entropy = |c: &[f64]| {
        let n: f64 = c.iter().sum();
        if n <= 0.0 {
            return 0.0;
        }
        c.iter()
            .filter(|&&x| x > 0.0)
            .map(|&x| -(x / n) * (x / n).log2())
            .sum::<f64>()
    };
    let mut total = vec![0.0; k];
    for &r in rows {
        total[labels[r as usize] as usize] += 1.0;
    }
    let n = rows.len() as f64;
    let h = entropy(&total);
    let gains: Vec<f64> = (0..data.num_attributes())
        .map(|a| {
            let att = data.attribute(a);
            // Bags: the values (or below/above the median), then missing.
            let (bags, code): (usize, Box<dyn Fn(u32) -> usize>) = if att.is_numeric() {
                let mut v: Vec<f64> = rows
                    .iter()
                    .filter_map(|&r| data.numeric(a, r as usize))
                    .collect();
                v.sort_by(f64::total_cmp);
                let med = v.get(v.len() / 2).copied().unwrap_or(0.0);
                (
                    3,
                    Box::new(move |r| match data.numeric(a, r as usize) {
                        Some(x) => usize::from(x > med),
                        None => 2,
                    }),
                )
            } else {
                let card = att.cardinality();
                (
                    card + 1,
                    Box::new(move |r| data.nominal(a, r as usize).unwrap_or(card).min(card)),
                )
            };
            let mut c = vec![0.0; bags * k];
            for &r in rows {
                c[code(r) * k + labels[r as usize] as usize] += 1.0;
            }
            let rem: f64 = (0..bags)
                .map(|b| {
                    let cb = &c[b * k..(b + 1) * k];
                    cb.iter().sum::<f64>() / n.max(1.0) * entropy(cb)
                })
                .sum();
            (h - rem).max(0.0)
        })
        .collect();
    let mean = gains.iter().sum::<f64>() / gains.len().max(1) as f64;
    gains
        .iter()
        .map(|&g| {
            if mean > 0.0 {
                (g / mean).max(0.01)
            } else {
                1.0
            }
        })
        .collect()
}

impl Classifier for Knn {
    fn name(&self) -> &'static str {
        "knn"
    }

    fn fit(&mut self, data: &Dataset, rows: &[u32]) -> Result<(), LearnError> {
        let m = data.num_attributes();
        if !(1..=MAX_K).contains(&self.options.k) {
            return Err(LearnError::BadOption(format!(
                "k = {}: must be 1..={MAX_K}",
                self.options.k
            )));
        }
        let mut weights = if self.options.weights.is_empty() {
            vec![1.0; m]
        } else {
            self.options.weights.clone()
        };
        if weights.len() != m || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(LearnError::BadOption(format!(
                "need {m} feature weights, each finite and >= 0"
            )));
        }
        let labels = data.labels();
        let mut rows: Vec<u32> = rows
            .iter()
            .copied()
            .filter(|&r| labels[r as usize] != MISSING_CLASS)
            .collect();
        if rows.is_empty() {
            return Err(LearnError::EmptyTraining);
        }
        if self.options.gain_weights {
            for (w, g) in weights.iter_mut().zip(information_gains(data, &rows)) {
                *w *= g;
            }
        }
        if self.options.max_cases > 0 && rows.len() > self.options.max_cases {
            let stride = rows.len().div_ceil(self.options.max_cases);
            rows = rows.into_iter().step_by(stride).collect();
        }
        self.numeric = data.attributes().iter().map(|a| a.is_numeric()).collect();
        self.inv_range = (0..m)
            .map(|a| {
                if !self.numeric[a] {
                    return 0.0;
                }
                let (lo, hi) = rows
                    .iter()
                    .filter_map(|&r| data.numeric(a, r as usize))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                        (l.min(x), h.max(x))
                    });
                if hi > lo { 1.0 / (hi - lo) } else { 0.0 }
            })
            .collect();
        self.cases = Vec::with_capacity(rows.len() * m);
        for &r in &rows {
            for a in 0..m {
                let v = if self.numeric[a] {
                    data.numeric(a, r as usize)
                } else {
                    data.nominal(a, r as usize).map(|c| c as f64)
                };
                self.cases.push(v.unwrap_or(f64::NAN));
            }
        }
        self.labels = rows.iter().map(|&r| labels[r as usize]).collect();
        self.case_weights = rows.iter().map(|&r| data.weights()[r as usize]).collect();
        self.weights = weights;
        self.classes = data.num_classes();
        Ok(())
    }

    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        let mut votes = vec![0.0; data.num_classes()];
        if self.classes == data.num_classes() {
            self.distribution_row(&DataRow(data, row), &mut votes);
        }
        votes
    }
}
