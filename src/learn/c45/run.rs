//! The `qsrmicro c45` run: fit on a train ARFF, score on a test ARFF, report J48's figures.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::learn::LearnError;
use crate::learn::arff::{ArffError, read_arff};
use crate::learn::dataset::MISSING_CLASS;
use crate::learn::metrics::Confusion;

use super::{C45Options, C45Tree};

/// Failure of a `c45` run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Arff(#[from] ArffError),
    #[error("{}: {source}", path.display())]
    Learn {
        path: std::path::PathBuf,
        source: LearnError,
    },
}

/// What a `c45` run reports (`--json` prints these fields).
#[derive(Debug, Clone, Serialize)]
pub struct C45Report {
    pub leaves: usize,
    pub size: usize,
    /// Correct test rows / test rows with a known class.
    pub test_accuracy: f64,
    /// Gorodkin's R_K on the test rows.
    pub r_k: f64,
    /// Wall-clock time of the fit alone, seconds.
    pub fit_seconds: f64,
    /// Predicted class label per test row, in file order.
    #[serde(skip)]
    pub predictions: Vec<String>,
    /// The tree in Weka's `J48.toString()` form.
    #[serde(skip)]
    pub tree: String,
}

/// Fits C4.5 with `options` on `train` and scores it on `test` (both ARFF, optionally gzip).
pub fn run(train: &Path, test: &Path, options: &C45Options) -> Result<C45Report, RunError> {
    let tr = read_arff(train)?;
    let te = read_arff(test)?;
    let start = Instant::now();
    let tree = C45Tree::fit(options, &tr, &tr.all_rows()).map_err(|source| RunError::Learn {
        path: train.into(),
        source,
    })?;
    let fit_seconds = start.elapsed().as_secs_f64();
    tree.check_header(&te).map_err(|source| RunError::Learn {
        path: test.into(),
        source,
    })?;
    let mut confusion = Confusion::new(te.num_classes());
    let mut predictions = Vec::with_capacity(te.num_rows());
    for r in 0..te.num_rows() {
        let p = tree.classify(&te, r);
        predictions.push(te.class_values()[p].clone());
        let t = te.labels()[r];
        if t != MISSING_CLASS {
            confusion.add(t as usize, p, 1.0);
        }
    }
    Ok(C45Report {
        leaves: tree.num_leaves(),
        size: tree.size(),
        test_accuracy: confusion.accuracy(),
        r_k: confusion.r_k(),
        fit_seconds,
        predictions,
        tree: tree.to_weka_string(),
    })
}
