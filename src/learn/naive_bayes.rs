//! Naive Bayes: categorical attributes with Laplace-smoothed value counts per class, numeric
//! ones (for the metric baseline) with a normal density per class. Missing values are skipped
//! in training and in prediction, as Weka's `NaiveBayes` does. Serialisable, and predicting
//! from a [`FeatureRow`] without allocating (for behaviour models).

use crate::learn::dataset::{AttributeKind, Dataset, MISSING_CLASS};
use crate::learn::{Classifier, FeatureRow, LearnError};

/// Per-attribute, per-class statistics.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Model {
    /// `log P(value | class)` at `[class * values + value]`.
    Nominal { values: usize, log_p: Vec<f64> },
    /// Mean and standard deviation per class.
    Numeric { mean: Vec<f64>, sd: Vec<f64> },
}

/// Naive Bayes with additive smoothing of the nominal value counts (Laplace: add one).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NaiveBayes {
    /// Added to every nominal value count (1 = Laplace, Weka's choice).
    #[serde(default = "one")]
    pub alpha: f64,
    log_prior: Vec<f64>,
    models: Vec<Model>,
}

fn one() -> f64 {
    1.0
}

impl Default for NaiveBayes {
    fn default() -> Self {
        Self::with_alpha(1.0)
    }
}

impl NaiveBayes {
    /// Laplace smoothing (add one).
    pub fn new() -> Self {
        Self::default()
    }

    /// Additive smoothing by `alpha` (> 0) instead of one.
    pub fn with_alpha(alpha: f64) -> Self {
        Self {
            alpha,
            log_prior: Vec::new(),
            models: Vec::new(),
        }
    }

    /// Number of classes (0 before fitting).
    pub fn num_classes(&self) -> usize {
        self.log_prior.len()
    }

    /// `ln P(class)` and the per-attribute statistics, for summaries of a fitted model.
    pub fn log_prior(&self) -> &[f64] {
        &self.log_prior
    }
    pub fn models(&self) -> &[Model] {
        &self.models
    }

    /// Checks a model read from a file against `k` classes and the attributes' cardinalities
    /// (0 for numeric), so that prediction cannot index out of bounds.
    pub fn check(&self, k: usize, cards: &[usize]) -> Result<(), String> {
        if self.log_prior.len() != k || self.models.len() != cards.len() {
            return Err("naive Bayes tables do not match the classes or attributes".into());
        }
        for (a, (m, &card)) in self.models.iter().zip(cards).enumerate() {
            let ok = match m {
                Model::Nominal { values, log_p } => *values == card && log_p.len() == k * card,
                Model::Numeric { mean, sd } => card == 0 && mean.len() == k && sd.len() == k,
            };
            if !ok {
                return Err(format!("naive Bayes table of attribute {a} does not match"));
            }
        }
        Ok(())
    }

    /// The class distribution of a feature row into `out` (length: classes); no allocation.
    pub fn distribution_row<R: FeatureRow + ?Sized>(&self, row: &R, out: &mut [f64]) {
        out.copy_from_slice(&self.log_prior);
        for (a, m) in self.models.iter().enumerate() {
            match m {
                Model::Nominal { values, log_p } => {
                    if let Some(x) = row.nominal(a).filter(|&x| x < *values) {
                        for (c, l) in out.iter_mut().enumerate() {
                            *l += log_p[c * values + x];
                        }
                    }
                }
                Model::Numeric { mean, sd } => {
                    if let Some(x) = row.numeric(a) {
                        for (c, l) in out.iter_mut().enumerate() {
                            let z = (x - mean[c]) / sd[c];
                            *l += -0.5 * z * z - sd[c].ln();
                        }
                    }
                }
            }
        }
        let max = out.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut s = 0.0;
        for l in out.iter_mut() {
            *l = (*l - max).exp();
            s += *l;
        }
        out.iter_mut().for_each(|x| *x /= s);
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
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            return Err(LearnError::BadOption(format!(
                "smoothing alpha {} must be > 0",
                self.alpha
            )));
        }
        let alpha = self.alpha;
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
                        .map(|i| ((counts[i] + alpha) / (known[i / v] + alpha * v as f64)).ln())
                        .collect();
                    Model::Nominal { values: v, log_p }
                }
                AttributeKind::Numeric => {
                    let (mut sw, mut s1, mut s2) = (vec![0.0; k], vec![0.0; k], vec![0.0; k]);
                    let mut seen = Vec::with_capacity(rows.len());
                    for &r in &rows {
                        if let Some(x) = data.numeric(a, r) {
                            let c = labels[r] as usize;
                            sw[c] += weights[r];
                            s1[c] += weights[r] * x;
                            s2[c] += weights[r] * x * x;
                            seen.push(x);
                        }
                    }
                    let floor = sd_floor(&mut seen);
                    let moments = |w: f64, t1: f64, t2: f64| {
                        let m = t1 / w;
                        (m, (t2 / w - m * m).max(0.0).sqrt().max(floor))
                    };
                    // A class with no value of this attribute in training says nothing
                    // about it: all classes' pooled normal (a zero-mean, floor-wide
                    // normal would reward every 0 — an empty slot — with a huge density).
                    let (tw, t1, t2) = (sw.iter().sum(), s1.iter().sum(), s2.iter().sum());
                    let pooled = if tw > 0.0 {
                        moments(tw, t1, t2)
                    } else {
                        (0.0, floor)
                    };
                    let (mean, sd): (Vec<f64>, Vec<f64>) = (0..k)
                        .map(|c| {
                            if sw[c] > 0.0 {
                                moments(sw[c], s1[c], s2[c])
                            } else {
                                pooled
                            }
                        })
                        .unzip();
                    Model::Numeric { mean, sd }
                }
            })
            .collect();
        Ok(())
    }

    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        let mut p = vec![0.0; self.log_prior.len()];
        if p.is_empty() {
            return vec![0.0; data.num_classes()];
        }
        self.distribution_row(&crate::learn::row::DataRow(data, row), &mut p);
        p
    }
}

/// The smallest standard deviation of a numeric attribute, from its training values
/// (reordered): a sixth of their precision, the mean gap between distinct values, as
/// Weka's `NaiveBayes` does, so a value constant within a class (an empty slot's 0) does
/// not make every other value infinitely unlikely. 1e-6 when fewer than two distinct.
fn sd_floor(values: &mut [f64]) -> f64 {
    values.sort_unstable_by(f64::total_cmp);
    let (mut gaps, mut distinct, mut last) = (0.0, 0usize, None::<f64>);
    for &x in values.iter() {
        if last.is_none_or(|l| x > l) {
            if let Some(l) = last {
                gaps += x - l;
            }
            distinct += 1;
            last = Some(x);
        }
    }
    if distinct < 2 {
        1e-6
    } else {
        (gaps / (distinct - 1) as f64 / 6.0).max(1e-6)
    }
}
