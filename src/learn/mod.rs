//! Learning by observation: classifiers (C4.5 as Weka J48 does it, naive Bayes, kNN), ARFF,
//! cross-validation and scores.
//!
//! Every learner implements [`Classifier`]: fit on a row subset of a [`Dataset`], then give a
//! class distribution (and a prediction with its confidence) for any row of a data set with
//! the same attributes. The representation search builds one data set per representation and
//! cross-validates learners on it through this trait.

pub mod arff;
pub mod c45;
pub mod cv;
pub mod dataset;
pub mod knn;
pub mod lbo;
pub mod metrics;
pub mod naive_bayes;
pub mod rl;
pub mod row;
pub mod synthetic;

pub use dataset::{Attribute, AttributeKind, Column, Dataset, DatasetError, Value};
pub use row::FeatureRow;

/// Errors of fitting or applying a learner.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    #[error("no training rows (with a known class)")]
    EmptyTraining,
    #[error("the data set's attributes or classes differ from the training data's")]
    HeaderMismatch,
    #[error("bad option: {0}")]
    BadOption(String),
    #[error(transparent)]
    Dataset(#[from] DatasetError),
}

/// A prediction for one row: the class, its probability, and the whole class distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub class: usize,
    /// Probability of `class` in the normalised distribution (0 when the distribution is all 0).
    pub confidence: f64,
    pub distribution: Vec<f64>,
}

/// A classifier the representation search can fit and score.
pub trait Classifier: Send + Sync {
    /// Short name ("c45", "nb", "knn").
    fn name(&self) -> &'static str;

    /// Fits on `rows` of `data`, replacing any earlier fit.
    fn fit(&mut self, data: &Dataset, rows: &[u32]) -> Result<(), LearnError>;

    /// Class distribution for `row` of `data` (same header as the training data).
    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64>;

    /// The class a distribution predicts: by default the largest, ties to the lowest index.
    fn predict_class(&self, dist: &[f64]) -> usize {
        let mut best = 0;
        for (c, &p) in dist.iter().enumerate() {
            if p > dist[best] {
                best = c;
            }
        }
        best
    }

    /// Predicted class for `row` with its confidence.
    fn predict(&self, data: &Dataset, row: usize) -> Prediction {
        let distribution = self.distribution(data, row);
        let class = self.predict_class(&distribution);
        let sum: f64 = distribution.iter().sum();
        let confidence = if sum > 0.0 {
            distribution[class] / sum
        } else {
            0.0
        };
        Prediction {
            class,
            confidence,
            distribution,
        }
    }
}

/// A learner with default options by its short name: `c45`, `nb` or `knn` (for `--learner`).
pub fn classifier_by_name(name: &str) -> Result<Box<dyn Classifier>, LearnError> {
    match name {
        "c45" | "j48" => Ok(Box::new(c45::C45::default())),
        "nb" => Ok(Box::new(naive_bayes::NaiveBayes::new())),
        "knn" => Ok(Box::new(knn::Knn::new(knn::KnnOptions::default()))),
        other => Err(LearnError::BadOption(format!(
            "unknown learner `{other}` (c45, nb, knn)"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learners_by_name() {
        for n in ["c45", "nb", "knn"] {
            assert_eq!(classifier_by_name(n).unwrap().name(), n);
        }
        assert!(
            matches!(classifier_by_name("svm"), Err(LearnError::BadOption(m)) if m.contains("svm"))
        );
    }
}
