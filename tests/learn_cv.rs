//! Cross-validation folds: a partition of the rows, never splitting a group (episode),
//! stratified, and the same for the same seed.

use std::collections::{HashMap, HashSet};

use qsrmicro::learn::c45::C45;
use qsrmicro::learn::cv::{cross_validate, stratified_group_folds};
use qsrmicro::learn::dataset::Dataset;
use qsrmicro::learn::knn::{Knn, KnnOptions};
use qsrmicro::learn::naive_bayes::NaiveBayes;
use qsrmicro::learn::synthetic::boolean_tree;
use qsrmicro::learn::{Classifier, LearnError};

/// 3,000 rows in 60 episodes of 20–80 frames.
fn episodes() -> Dataset {
    let mut d = boolean_tree(3000, 12, 3, 3, 0.1, 7);
    let mut groups = Vec::new();
    let mut g = 0;
    while groups.len() < 3000 {
        let len = 20 + (g * 37) % 61;
        groups.extend(std::iter::repeat_n(g as u32, len));
        g += 1;
    }
    groups.truncate(3000);
    d.set_groups(groups).unwrap();
    d
}

fn check_partition(folds: &[Vec<u32>], n: usize) {
    let mut seen = vec![0; n];
    for f in folds {
        for &r in f {
            seen[r as usize] += 1;
        }
    }
    assert!(
        seen.iter().all(|&s| s == 1),
        "every row in exactly one fold"
    );
}

#[test]
fn grouped_folds_never_split_an_episode_and_are_stratified() {
    let d = episodes();
    let groups = d.groups().unwrap();
    let folds = stratified_group_folds(&d, &d.all_rows(), 10, 1).unwrap();
    assert_eq!(folds.len(), 10);
    check_partition(&folds, d.num_rows());
    let mut fold_of: HashMap<u32, usize> = HashMap::new();
    for (f, rows) in folds.iter().enumerate() {
        for &r in rows {
            let g = groups[r as usize];
            assert_eq!(
                *fold_of.entry(g).or_insert(f),
                f,
                "group {g} split across folds"
            );
        }
    }
    // Class shares per fold stay near the overall shares.
    let overall = d.class_counts(&d.all_rows());
    let n = d.num_rows() as f64;
    for rows in &folds {
        let c = d.class_counts(rows);
        let m: f64 = c.iter().sum();
        for (k, &ck) in c.iter().enumerate() {
            assert!(
                (ck / m - overall[k] / n).abs() < 0.06,
                "fold class share {} vs {}",
                ck / m,
                overall[k] / n
            );
        }
        assert!(m > 150.0 && m < 450.0, "fold size {m}");
    }
}

#[test]
fn ungrouped_folds_are_exactly_stratified() {
    let plain = boolean_tree(1003, 5, 4, 2, 0.0, 3);
    let folds = stratified_group_folds(&plain, &plain.all_rows(), 5, 9).unwrap();
    check_partition(&folds, plain.num_rows());
    for k in 0..plain.num_classes() {
        let per: Vec<f64> = folds.iter().map(|f| plain.class_counts(f)[k]).collect();
        let (lo, hi) = per
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
        assert!(hi - lo <= 1.0, "class {k} per fold {per:?}");
    }
    let sizes: HashSet<usize> = folds.iter().map(Vec::len).collect();
    assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
}

#[test]
fn folds_are_seeded() {
    let d = episodes();
    let a = stratified_group_folds(&d, &d.all_rows(), 10, 5).unwrap();
    let b = stratified_group_folds(&d, &d.all_rows(), 10, 5).unwrap();
    let c = stratified_group_folds(&d, &d.all_rows(), 10, 6).unwrap();
    assert!(a == b, "same seed, same folds");
    assert!(a != c, "another seed, other folds");
    assert!(matches!(
        stratified_group_folds(&d, &d.all_rows(), 1, 0),
        Err(LearnError::BadOption(_))
    ));
    assert!(matches!(
        stratified_group_folds(&d, &d.all_rows()[..30], 10, 0),
        Err(LearnError::BadOption(_))
    ));
}

#[test]
fn cross_validation_scores_every_row_once_and_is_reproducible() {
    let d = episodes();
    let make_c45 = || Box::new(C45::default()) as Box<dyn Classifier>;
    let r1 = cross_validate(make_c45, &d, &d.all_rows(), 10, 3).unwrap();
    let r2 = cross_validate(make_c45, &d, &d.all_rows(), 10, 3).unwrap();
    assert_eq!(r1.confusion.total(), d.num_rows() as f64);
    assert_eq!(r1.confusion, r2.confusion);
    assert_eq!(r1.fold_accuracy.len(), 10);
    // Labels come from a depth-3 tree with 10% noise: C4.5 should recover most of it.
    assert!(r1.accuracy() > 0.8, "C4.5 CV accuracy {}", r1.accuracy());
    assert!(r1.r_k() > 0.6, "C4.5 CV R_K {}", r1.r_k());
    let nb = cross_validate(
        || Box::new(NaiveBayes::new()) as Box<dyn Classifier>,
        &d,
        &d.all_rows(),
        10,
        3,
    )
    .unwrap();
    assert_eq!(nb.confusion.total(), d.num_rows() as f64);
    assert!(
        nb.accuracy() < r1.accuracy(),
        "a tree concept suits C4.5 better than NB"
    );
    let make_knn = || Box::new(Knn::new(KnnOptions::default())) as Box<dyn Classifier>;
    let knn = cross_validate(make_knn, &d, &d.all_rows(), 10, 3).unwrap();
    assert_eq!(knn.confusion.total(), d.num_rows() as f64);
    // 12 boolean features, 3 classes: neighbours mostly share the concept's leaf.
    assert!(knn.accuracy() > 0.6, "kNN CV accuracy {}", knn.accuracy());
}
