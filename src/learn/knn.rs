//! k-nearest-neighbour classification with per-feature weights, the case-based approach of
//! Floyd's learning by observation in RoboCup: a categorical feature contributes 0 when equal
//! and 1 when not (overlap), a numeric one its difference scaled by the training range, a
//! missing value 1. The distance is the weighted mean of these per-feature distances.

use crate::learn::dataset::{Column, Dataset, MISSING_CLASS};
use crate::learn::{Classifier, LearnError};

/// k-NN options: the number of neighbours, the feature weights, distance weighting of votes.
#[derive(Debug, Clone, PartialEq)]
pub struct KnnOptions {
    pub k: usize,
    /// One weight ≥ 0 per attribute; empty means all 1.
    pub weights: Vec<f64>,
    /// Weight each neighbour's vote by 1 / (distance + 1e-6) instead of 1.
    pub distance_weighted: bool,
}

impl Default for KnnOptions {
    fn default() -> Self {
        Self {
            k: 5,
            weights: Vec::new(),
            distance_weighted: false,
        }
    }
}

/// A k-NN classifier (it keeps a copy of its training rows).
#[derive(Debug, Clone, Default)]
pub struct Knn {
    pub options: KnnOptions,
    /// The training rows (with a known class) only.
    train: Option<Dataset>,
    /// Per attribute: 1 / (training range) for numeric, 0 for nominal.
    inv_range: Vec<f64>,
    weights: Vec<f64>,
}

impl Knn {
    pub fn new(options: KnnOptions) -> Self {
        Self {
            options,
            ..Default::default()
        }
    }

    /// The distance between `row` of `data` and the `t`-th training row, in [0, 1].
    pub fn distance(&self, data: &Dataset, row: usize, t: usize) -> f64 {
        let train = self.train.as_ref().expect("fitted");
        let mut d = 0.0;
        let mut wsum = 0.0;
        for (a, &w) in self.weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            wsum += w;
            let delta = match train.column(a) {
                Column::Numeric(_) => match (data.numeric(a, row), train.numeric(a, t)) {
                    (Some(x), Some(y)) => ((x - y).abs() * self.inv_range[a]).min(1.0),
                    _ => 1.0,
                },
                _ => match (data.nominal(a, row), train.nominal(a, t)) {
                    (Some(x), Some(y)) if x == y => 0.0,
                    _ => 1.0,
                },
            };
            d += w * delta;
        }
        if wsum == 0.0 { 0.0 } else { d / wsum }
    }
}

impl Classifier for Knn {
    fn name(&self) -> &'static str {
        "knn"
    }

    fn fit(&mut self, data: &Dataset, rows: &[u32]) -> Result<(), LearnError> {
        let n_att = data.num_attributes();
        if self.options.k == 0 {
            return Err(LearnError::BadOption("k must be at least 1".into()));
        }
        let weights = if self.options.weights.is_empty() {
            vec![1.0; n_att]
        } else {
            self.options.weights.clone()
        };
        if weights.len() != n_att || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(LearnError::BadOption(format!(
                "need {n_att} feature weights, each finite and >= 0"
            )));
        }
        let labels = data.labels();
        let rows: Vec<u32> = rows
            .iter()
            .copied()
            .filter(|&r| labels[r as usize] != MISSING_CLASS)
            .collect();
        if rows.is_empty() {
            return Err(LearnError::EmptyTraining);
        }
        self.inv_range = (0..n_att)
            .map(|a| match data.column(a) {
                Column::Numeric(c) => {
                    let (lo, hi) = rows
                        .iter()
                        .map(|&r| c[r as usize])
                        .filter(|x| !x.is_nan())
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                            (l.min(x), h.max(x))
                        });
                    if hi > lo { 1.0 / (hi - lo) } else { 0.0 }
                }
                _ => 0.0,
            })
            .collect();
        self.weights = weights;
        self.train = Some(data.subset(&rows));
        Ok(())
    }

    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        let Some(train) = &self.train else {
            return vec![0.0; data.num_classes()];
        };
        let mut cand: Vec<(f64, u32)> = (0..train.num_rows() as u32)
            .map(|t| (self.distance(data, row, t as usize), t))
            .collect();
        let k = self.options.k.min(cand.len());
        // Ties in distance go to the earlier training row, so the result is deterministic.
        let order = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if k < cand.len() {
            cand.select_nth_unstable_by(k - 1, order);
        }
        let mut votes = vec![0.0; train.num_classes()];
        for &(d, t) in &cand[..k] {
            let w = train.weights()[t as usize]
                * if self.options.distance_weighted {
                    1.0 / (d + 1e-6)
                } else {
                    1.0
                };
            votes[train.labels()[t as usize] as usize] += w;
        }
        let s: f64 = votes.iter().sum();
        if s > 0.0 {
            votes.iter_mut().for_each(|v| *v /= s);
        }
        votes
    }
}
