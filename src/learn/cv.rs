//! Stratified k-fold cross-validation with folds split by group (episode): every row of a
//! group lands in the same fold, so no frame of a test episode is ever in training. Seeded.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use crate::learn::dataset::{Dataset, MISSING_CLASS};
use crate::learn::metrics::Confusion;
use crate::learn::{Classifier, LearnError};

/// Splits `rows` into `k` test folds. Rows with the same group id (see
/// [`Dataset::set_groups`]) always share a fold; without group ids every row is its own group.
/// Folds are stratified: each fold's class proportions are kept close to the overall ones.
/// Same data, `k` and `seed` → the same folds, bit for bit.
pub fn stratified_group_folds(
    data: &Dataset,
    rows: &[u32],
    k: usize,
    seed: u64,
) -> Result<Vec<Vec<u32>>, LearnError> {
    if k < 2 {
        return Err(LearnError::BadOption(format!("{k} folds: need at least 2")));
    }
    let nc = data.num_classes();
    let labels = data.labels();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let Some(groups) = data.groups() else {
        // Plain stratification: shuffle each class's rows and deal them round-robin, carrying
        // the dealing position from class to class so fold sizes differ by at most one.
        let mut by_class: Vec<Vec<u32>> = vec![Vec::new(); nc + 1];
        for &r in rows {
            let l = labels[r as usize];
            by_class[if l == MISSING_CLASS { nc } else { l as usize }].push(r);
        }
        let mut folds = vec![Vec::new(); k];
        let mut next = 0;
        for mut c in by_class {
            c.shuffle(&mut rng);
            for r in c {
                folds[next % k].push(r);
                next += 1;
            }
        }
        folds.iter_mut().for_each(|f| f.sort_unstable());
        return Ok(folds);
    };
    // Grouped: class counts per group.
    let mut per_group: BTreeMap<u32, (Vec<u32>, Vec<f64>)> = BTreeMap::new();
    for &r in rows {
        let e = per_group
            .entry(groups[r as usize])
            .or_insert_with(|| (Vec::new(), vec![0.0; nc]));
        e.0.push(r);
        let l = labels[r as usize];
        if l != MISSING_CLASS {
            e.1[l as usize] += 1.0;
        }
    }
    if per_group.len() < k {
        return Err(LearnError::BadOption(format!(
            "{} groups cannot fill {k} folds",
            per_group.len()
        )));
    }
    let mut gs: Vec<(Vec<u32>, Vec<f64>)> = per_group.into_values().collect();
    // Groups in seeded random order; each goes to the fold that keeps the class proportions
    // most even (ties: the smaller fold, then the lower index).
    gs.shuffle(&mut rng);
    let class_total: Vec<f64> = (0..nc)
        .map(|c| gs.iter().map(|g| g.1[c]).sum::<f64>().max(1.0))
        .collect();
    let mut fold_counts = vec![vec![0.0; nc]; k];
    let mut folds: Vec<Vec<u32>> = vec![Vec::new(); k];
    for (g_rows, g_counts) in gs {
        let mut best = (f64::INFINITY, usize::MAX, 0);
        for f in 0..k {
            for c in 0..nc {
                fold_counts[f][c] += g_counts[c];
            }
            let spread = imbalance(&fold_counts, &class_total);
            for c in 0..nc {
                fold_counts[f][c] -= g_counts[c];
            }
            let key = (spread, folds[f].len(), f);
            if key.0 < best.0 - 1e-12 || ((key.0 - best.0).abs() <= 1e-12 && key.1 < best.1) {
                best = key;
            }
        }
        let f = best.2;
        for c in 0..nc {
            fold_counts[f][c] += g_counts[c];
        }
        folds[f].extend(g_rows);
    }
    folds.iter_mut().for_each(|f| f.sort_unstable());
    Ok(folds)
}

/// Sum over classes of the standard deviation, across folds, of the fold's share of the class.
fn imbalance(fold_counts: &[Vec<f64>], class_total: &[f64]) -> f64 {
    let k = fold_counts.len() as f64;
    (0..class_total.len())
        .map(|c| {
            let shares: Vec<f64> = fold_counts.iter().map(|f| f[c] / class_total[c]).collect();
            let mean = shares.iter().sum::<f64>() / k;
            (shares.iter().map(|s| (s - mean) * (s - mean)).sum::<f64>() / k).sqrt()
        })
        .sum()
}

/// Result of a cross-validation: the confusion matrix pooled over folds and per-fold figures.
#[derive(Debug, Clone)]
pub struct CvReport {
    pub confusion: Confusion,
    pub fold_accuracy: Vec<f64>,
    pub fold_r_k: Vec<f64>,
}

impl CvReport {
    pub fn accuracy(&self) -> f64 {
        self.confusion.accuracy()
    }
    /// Gorodkin's R_K of the pooled confusion matrix.
    pub fn r_k(&self) -> f64 {
        self.confusion.r_k()
    }
}

/// k-fold cross-validation of the classifiers `make` builds, folds in parallel (rayon). The
/// pooled result does not depend on the thread count.
pub fn cross_validate<F>(
    make: F,
    data: &Dataset,
    rows: &[u32],
    k: usize,
    seed: u64,
) -> Result<CvReport, LearnError>
where
    F: Fn() -> Box<dyn Classifier> + Sync,
{
    let folds = stratified_group_folds(data, rows, k, seed)?;
    let labels = data.labels();
    let per_fold: Vec<Result<Confusion, LearnError>> = (0..k)
        .into_par_iter()
        .map(|f| {
            let test = &folds[f];
            let train: Vec<u32> = folds
                .iter()
                .enumerate()
                .filter(|(g, _)| *g != f)
                .flat_map(|(_, v)| v.iter().copied())
                .collect();
            let mut clf = make();
            clf.fit(data, &train)?;
            let mut conf = Confusion::new(data.num_classes());
            for &r in test {
                let t = labels[r as usize];
                if t != MISSING_CLASS {
                    conf.add(
                        t as usize,
                        clf.predict(data, r as usize).class,
                        data.weights()[r as usize],
                    );
                }
            }
            Ok(conf)
        })
        .collect();
    let mut confusion = Confusion::new(data.num_classes());
    let (mut fold_accuracy, mut fold_r_k) = (Vec::new(), Vec::new());
    for c in per_fold {
        let c = c?;
        fold_accuracy.push(c.accuracy());
        fold_r_k.push(c.r_k());
        confusion.merge(&c);
    }
    Ok(CvReport {
        confusion,
        fold_accuracy,
        fold_r_k,
    })
}
