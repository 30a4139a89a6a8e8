//! Naive Bayes: categorical attributes with Laplace-smoothed value counts per class, numeric
//! ones (for the metric baseline) with a normal density per class. Missing values are skipped
//! in training and in prediction, as Weka's `NaiveBayes` does.

use crate::learn::dataset::{AttributeKind, Dataset, MISSING_CLASS};
use crate::learn::{Classifier, LearnError};

/// Per-attribute, per-class statistics.
#[derive(Debug, Clone)]
enum Model {
    /// `log P(value | class)` at `[class * values + value]`.
    Nominal { values: usize, log_p: Vec<f64> },
    /// Mean and standard deviation per class.
    Numeric { mean: Vec<f64>, sd: Vec<f64> },
}

/// Naive Bayes with Laplace smoothing (add one to every count).
#[derive(Debug, Clone, Default)]
pub struct NaiveBayes {
    log_prior: Vec<f64>,
    models: Vec<Model>,
}

impl NaiveBayes {
    pub fn new() -> Self {
        Self::default()
    }
}

impl Classifier for NaiveBayes {
    fn name(&self) -> &'static str {
        "nb"
    }

    fn fit(&mut self, data: &Dataset, rows: &[u32]) -> Result<(), LearnError> {
        let k = data.num_classes();
        let labels = data.labels();
        let weights = data.weights();
        let rows: Vec<usize> = rows
            .iter()
            .map(|&r| r as usize)
            .filter(|&r| labels[r] != MISSING_CLASS)
            .collect();
        if rows.is_empty() {
            return Err(LearnError::EmptyTraining);
        }
        let class_w = {
            let mut c = vec![0.0; k];
            for &r in &rows {
                c[labels[r] as usize] += weights[r];
            }
            c
        };
        let total: f64 = class_w.iter().sum();
        self.log_prior = class_w
            .iter()
            .map(|&c| ((c + 1.0) / (total + k as f64)).ln())
            .collect();
        self.models = (0..data.num_attributes())
            .map(|a| match &data.attribute(a).kind {
                AttributeKind::Nominal(vals) => {
                    let v = vals.len();
                    let mut counts = vec![0.0; k * v];
                    let mut known = vec![0.0; k];
                    for &r in &rows {
                        if let Some(x) = data.nominal(a, r) {
                            let c = labels[r] as usize;
                            counts[c * v + x] += weights[r];
                            known[c] += weights[r];
                        }
                    }
                    let log_p = (0..k * v)
                        .map(|i| ((counts[i] + 1.0) / (known[i / v] + v as f64)).ln())
                        .collect();
                    Model::Nominal { values: v, log_p }
                }
                AttributeKind::Numeric => {
                    let (mut sw, mut s1, mut s2) = (vec![0.0; k], vec![0.0; k], vec![0.0; k]);
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for &r in &rows {
                        if let Some(x) = data.numeric(a, r) {
                            let c = labels[r] as usize;
                            sw[c] += weights[r];
                            s1[c] += weights[r] * x;
                            s2[c] += weights[r] * x * x;
                            lo = lo.min(x);
                            hi = hi.max(x);
                        }
                    }
                    // Floor on the spread so a constant attribute within a class does not give an
                    // infinite density: 1/1000 of the attribute's training range (or 1e-6).
                    let floor = if hi > lo { (hi - lo) * 1e-3 } else { 1e-6 };
                    let mean: Vec<f64> = (0..k)
                        .map(|c| if sw[c] > 0.0 { s1[c] / sw[c] } else { 0.0 })
                        .collect();
                    let sd = (0..k)
                        .map(|c| {
                            let var = if sw[c] > 0.0 {
                                (s2[c] / sw[c] - mean[c] * mean[c]).max(0.0)
                            } else {
                                0.0
                            };
                            var.sqrt().max(floor)
                        })
                        .collect();
                    Model::Numeric { mean, sd }
                }
            })
            .collect();
        Ok(())
    }

    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        let k = self.log_prior.len();
        if k == 0 {
            return vec![0.0; data.num_classes()];
        }
        let mut lp = self.log_prior.clone();
        for (a, m) in self.models.iter().enumerate() {
            match m {
                Model::Nominal { values, log_p } => {
                    if let Some(x) = data.nominal(a, row).filter(|&x| x < *values) {
                        for (c, l) in lp.iter_mut().enumerate() {
                            *l += log_p[c * values + x];
                        }
                    }
                }
                Model::Numeric { mean, sd } => {
                    if let Some(x) = data.numeric(a, row) {
                        for (c, l) in lp.iter_mut().enumerate() {
                            let z = (x - mean[c]) / sd[c];
                            *l += -0.5 * z * z - sd[c].ln();
                        }
                    }
                }
            }
        }
        let max = lp.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut p: Vec<f64> = lp.iter().map(|&l| (l - max).exp()).collect();
        let s: f64 = p.iter().sum();
        p.iter_mut().for_each(|x| *x /= s);
        p
    }
}
