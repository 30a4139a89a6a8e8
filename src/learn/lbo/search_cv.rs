//! Cross-validation as the search runs it: `learn::cv`'s stratified folds by episode,
//! computed once per search (they depend only on the labels and episodes, not on the
//! representation) and `learn::metrics`' confusion matrix. Each fold fits on a row subset
//! of the representation's `learn::Dataset` and predicts the encoded rows of its [`Table`];
//! the folds run in parallel.

use super::classifiers::{FittedLearner, LearnerParams};
use super::observed::Table;
use crate::learn::c45::{C45Tree, Prepared};
use crate::learn::cv::stratified_group_folds;
use crate::learn::metrics::Confusion;
use crate::learn::{Dataset, LearnError};
use rayon::prelude::*;

/// The test folds of a cross-validation (row indices of the table), and whether training is
/// on the other folds or (fewer than two episodes) on every row.
#[derive(Clone, Debug, PartialEq)]
pub struct Folds {
    pub test: Vec<Vec<u32>>,
    /// Training rows of each fold (the other folds', ascending).
    pub train: Vec<Vec<u32>>,
}

impl Folds {
    /// Stratified folds by episode over all rows of `t` (labels and episodes only), seeded.
    /// With fewer episodes than `k` there are as many folds as episodes; with a single
    /// episode one "fold" trains and tests on everything.
    pub fn new(t: &Table, class_values: Vec<String>, k: usize, seed: u64) -> Self {
        let n = t.len() as u32;
        let mut groups = t.groups.clone();
        groups.sort_unstable();
        groups.dedup();
        let k = k.min(groups.len());
        if k < 2 {
            let all: Vec<u32> = (0..n).collect();
            return Folds {
                test: vec![all.clone()],
                train: vec![all],
            };
        }
        let folds =
            Dataset::from_columns("folds", vec![], vec![], "action", class_values, t.y.clone())
                .and_then(|mut d| d.set_groups(t.groups.clone()).map(|_| d))
                .map_err(LearnError::from)
                .and_then(|d| stratified_group_folds(&d, &(0..n).collect::<Vec<_>>(), k, seed))
                .expect("labels in range, one group per row, at least k groups");
        let mut fold_of = vec![0usize; n as usize];
        for (f, rows) in folds.iter().enumerate() {
            for &r in rows {
                fold_of[r as usize] = f;
            }
        }
        let train = (0..folds.len())
            .map(|f| (0..n).filter(|&r| fold_of[r as usize] != f).collect())
            .collect();
        Folds { test: folds, train }
    }

    pub fn len(&self) -> usize {
        self.test.len()
    }

    pub fn is_empty(&self) -> bool {
        self.test.is_empty()
    }
}

/// Cross-validates `learner` on a representation: fits on each fold's training rows of `d`,
/// predicts its test rows from `t` (the same rows, encoded). The folds run in parallel
/// (rayon; nested in the search's parallel candidates, so a thread that finishes its
/// candidate early helps with another's folds); each fold's confusion matrix is merged in
/// fold order, and its counts are whole numbers, so the result does not depend on the
/// number of threads. The pooled confusion matrix.
pub fn cross_validate(
    t: &Table,
    d: &Dataset,
    learner: &LearnerParams,
    folds: &Folds,
) -> Result<Confusion, LearnError> {
    cross_validate_prepared(t, d, learner, folds, learner.prepare(d).as_ref())
}

/// [`cross_validate`] with the learner's split-selection data of `d` built by the caller
/// (`prepared`, [`LearnerParams::prepare`]), shared by candidates that learn on one table.
pub fn cross_validate_prepared(
    t: &Table,
    d: &Dataset,
    learner: &LearnerParams,
    folds: &Folds,
    prepared: Option<&Prepared>,
) -> Result<Confusion, LearnError> {
    let per_fold: Vec<Confusion> = folds
        .test
        .par_iter()
        .zip(&folds.train)
        .map(|(test, train)| {
            Ok(test_fold(
                t,
                &learner.fit_prepared(d, train, prepared)?,
                test,
            ))
        })
        .collect::<Result<_, LearnError>>()?;
    Ok(pooled(t, per_fold.iter()))
}

/// [`cross_validate_prepared`] of C4.5 with minimum leaf size `min_obj` and each pruning
/// confidence factor of `cfs`: per fold the tree is grown once and pruned per factor
/// ([`C45Tree::fit_prepared_cfs`]), the same trees and so the same pooled confusion
/// matrices, one per factor.
pub fn cross_validate_cfs(
    t: &Table,
    d: &Dataset,
    min_obj: u32,
    cfs: &[f32],
    folds: &Folds,
    prepared: Option<&Prepared>,
) -> Result<Vec<Confusion>, LearnError> {
    let options = LearnerParams::c45_options(cfs.first().copied().unwrap_or(0.25), min_obj);
    let per_fold: Vec<Vec<Confusion>> = folds
        .test
        .par_iter()
        .zip(&folds.train)
        .map(|(test, train)| {
            let trees = C45Tree::fit_prepared_cfs(&options, cfs, d, train, prepared)?;
            Ok(trees
                .into_iter()
                .map(|tree| test_fold(t, &FittedLearner::C45(tree), test))
                .collect())
        })
        .collect::<Result<_, LearnError>>()?;
    Ok((0..cfs.len())
        .map(|i| pooled(t, per_fold.iter().map(|f| &f[i])))
        .collect())
}

/// The confusion matrix of `fitted` on the rows `test` of `t`.
fn test_fold(t: &Table, fitted: &FittedLearner, test: &[u32]) -> Confusion {
    let mut conf = Confusion::new(t.classes);
    let mut dist = vec![0.0f64; t.classes];
    for &r in test {
        let y = t.y[r as usize];
        if y as usize >= t.classes {
            continue;
        }
        let (p, _) = fitted.predict(t.row(r as usize), &mut dist);
        conf.add(y as usize, p as usize, 1.0);
    }
    conf
}

/// The folds' confusion matrices merged in fold order.
fn pooled<'a>(t: &Table, per_fold: impl Iterator<Item = &'a Confusion>) -> Confusion {
    let mut conf = Confusion::new(t.classes);
    for c in per_fold {
        conf.merge(c);
    }
    conf
}
