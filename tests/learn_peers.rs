//! Naive Bayes and k-NN on small data where the answer is known by hand.

use qsrmicro::learn::dataset::{Attribute, AttributeKind, Dataset, Value};
use qsrmicro::learn::knn::{Knn, KnnOptions};
use qsrmicro::learn::naive_bayes::NaiveBayes;
use qsrmicro::learn::{Classifier, LearnError};

fn nominal(name: &str, values: &[&str]) -> Attribute {
    Attribute {
        name: name.into(),
        kind: AttributeKind::Nominal(values.iter().map(|v| v.to_string()).collect()),
    }
}

fn numeric(name: &str) -> Attribute {
    Attribute {
        name: name.into(),
        kind: AttributeKind::Numeric,
    }
}

#[test]
fn naive_bayes_laplace_posteriors_by_hand() {
    // (x,p) ×3, (y,q), (x,q). Priors (3+1)/(5+2), (2+1)/(5+2); P(x|p) = 4/5, P(x|q) = 2/4.
    let mut d = Dataset::new(
        "nb",
        vec![nominal("a", &["x", "y"])],
        "class",
        vec!["p".into(), "q".into()],
    )
    .unwrap();
    for (v, l) in [(0, 0), (0, 0), (0, 0), (1, 1), (0, 1)] {
        d.push_row(&[Value::Nominal(v)], l, 1.0).unwrap();
    }
    d.push_row(&[Value::Missing], 0, 1.0).unwrap();
    let mut nb = NaiveBayes::new();
    // Fit on the first five rows only.
    nb.fit(&d, &[0, 1, 2, 3, 4]).unwrap();
    let px = nb.distribution(&d, 0);
    assert!((px[0] - 32.0 / 47.0).abs() < 1e-12, "{px:?}");
    let py = nb.distribution(&d, 3);
    assert!((py[0] - 8.0 / 23.0).abs() < 1e-12, "{py:?}");
    // A missing value leaves the prior.
    let pm = nb.distribution(&d, 5);
    assert!((pm[0] - 4.0 / 7.0).abs() < 1e-12, "{pm:?}");
    let p = nb.predict(&d, 3);
    assert_eq!(p.class, 1);
    assert!((p.confidence - 15.0 / 23.0).abs() < 1e-12);
}

#[test]
fn naive_bayes_numeric_attribute_separates_two_normal_classes() {
    let mut d = Dataset::new(
        "g",
        vec![numeric("x")],
        "class",
        vec!["lo".into(), "hi".into()],
    )
    .unwrap();
    for i in 0..20 {
        let l = (i % 2) as u16;
        let x = if l == 0 { 0.0 } else { 10.0 } + (i as f64 * 0.37).sin();
        d.push_row(&[Value::Numeric(x)], l, 1.0).unwrap();
    }
    d.push_row(&[Value::Numeric(1.5)], 0, 1.0).unwrap();
    d.push_row(&[Value::Numeric(8.0)], 1, 1.0).unwrap();
    let mut nb = NaiveBayes::new();
    nb.fit(&d, &(0..20).collect::<Vec<_>>()).unwrap();
    assert_eq!(nb.predict(&d, 20).class, 0);
    assert_eq!(nb.predict(&d, 21).class, 1);
    assert!(matches!(
        NaiveBayes::new().fit(&d, &[]),
        Err(LearnError::EmptyTraining)
    ));
}

#[test]
fn naive_bayes_numeric_classes_unseen_or_constant_in_training_do_not_take_over() {
    // Three classes; "absent" has no training row, "flat" always has x = 0 (an empty
    // slot), "spread" has x around 0 and 1. A query x = 0.01 is nearly 0: with the old
    // 1/1000-of-range floor, "absent" (mean 0, floor-wide) beat everything on any 0.
    let mut d = Dataset::new(
        "z",
        vec![numeric("x")],
        "class",
        vec!["spread".into(), "flat".into(), "absent".into()],
    )
    .unwrap();
    for i in 0..40 {
        let (x, l) = if i % 4 == 0 {
            (0.0, 1)
        } else {
            ((i % 3) as f64 * 0.5, 0)
        };
        d.push_row(&[Value::Numeric(x)], l, 1.0).unwrap();
    }
    d.push_row(&[Value::Numeric(0.0)], 1, 1.0).unwrap();
    d.push_row(&[Value::Numeric(0.5)], 0, 1.0).unwrap();
    let mut nb = NaiveBayes::new();
    nb.fit(&d, &(0..40).collect::<Vec<_>>()).unwrap();
    let p0 = nb.distribution(&d, 40);
    assert_ne!(nb.predict(&d, 40).class, 2, "{p0:?}");
    assert!(
        p0[2] < 0.05,
        "an unseen class gets no boost from x = 0: {p0:?}"
    );
    // Away from 0 the constant class's density is finite and the spread class wins.
    assert_eq!(nb.predict(&d, 41).class, 0, "{:?}", nb.distribution(&d, 41));
}

/// Train rows (n, c, class): (0,r,A) (1,r,A) (10,g,B) (11,g,B); queries after them.
fn knn_data() -> Dataset {
    let mut d = Dataset::new(
        "knn",
        vec![numeric("n"), nominal("c", &["r", "g"])],
        "class",
        vec!["A".into(), "B".into()],
    )
    .unwrap();
    for (n, c, l) in [
        (0.0, 0, 0),
        (1.0, 0, 0),
        (10.0, 1, 1),
        (11.0, 1, 1),
        (2.0, 1, 0),
        (9.0, 0, 1),
    ] {
        d.push_row(&[Value::Numeric(n), Value::Nominal(c)], l, 1.0)
            .unwrap();
    }
    d
}

#[test]
fn knn_weighted_overlap_and_scaled_numeric_distance() {
    let d = knn_data();
    let train = [0, 1, 2, 3];
    let mut knn = Knn::new(KnnOptions {
        k: 1,
        ..Default::default()
    });
    knn.fit(&d, &train).unwrap();
    // Query (2, g): to (1, r) = (1/11 + 1) / 2, to (10, g) = (8/11 + 0) / 2, so B is nearer.
    assert!((knn.distance(&d, 4, 1) - (1.0 / 11.0 + 1.0) / 2.0).abs() < 1e-15);
    assert!((knn.distance(&d, 4, 2) - (8.0 / 11.0) / 2.0).abs() < 1e-15);
    assert_eq!(knn.predict(&d, 4).class, 1);
    // With the categorical feature weighted 0, only the number counts: (1, r) is nearest.
    let mut knn = Knn::new(KnnOptions {
        k: 1,
        weights: vec![1.0, 0.0],
        ..Default::default()
    });
    knn.fit(&d, &train).unwrap();
    assert_eq!(knn.predict(&d, 4).class, 0);
    // k = 3 on the number alone for 9: (10), (11), then (1) → 2 B votes of 3.
    let mut knn = Knn::new(KnnOptions {
        k: 3,
        weights: vec![1.0, 0.0],
        ..Default::default()
    });
    knn.fit(&d, &train).unwrap();
    let p = knn.predict(&d, 5);
    assert_eq!(p.class, 1);
    assert!((p.distribution[1] - 2.0 / 3.0).abs() < 1e-15);
}

#[test]
fn knn_rejects_bad_options() {
    let d = knn_data();
    assert!(matches!(
        Knn::new(KnnOptions {
            k: 0,
            ..Default::default()
        })
        .fit(&d, &[0, 1]),
        Err(LearnError::BadOption(_))
    ));
    assert!(matches!(
        Knn::new(KnnOptions {
            weights: vec![1.0],
            ..Default::default()
        })
        .fit(&d, &[0, 1]),
        Err(LearnError::BadOption(_))
    ));
    assert!(matches!(
        Knn::new(KnnOptions {
            weights: vec![1.0, -1.0],
            ..Default::default()
        })
        .fit(&d, &[0, 1]),
        Err(LearnError::BadOption(_))
    ));
}
