//! Scores against hand-computed confusion matrices.

use qsrmicro::learn::metrics::Confusion;

fn m(rows: &[&[f64]]) -> Confusion {
    Confusion::from_matrix(&rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
}

#[test]
fn r_k_of_two_classes_is_the_matthews_correlation() {
    // TP 5, FN 1, FP 2, TN 2: MCC = (5·2 − 2·1) / sqrt(7·6·3·4) = 8 / sqrt(504).
    let c = m(&[&[5.0, 1.0], &[2.0, 2.0]]);
    assert!((c.r_k() - 8.0 / 504f64.sqrt()).abs() < 1e-15);
    assert_eq!(c.accuracy(), 0.7);
}

#[test]
fn r_k_of_three_classes_by_hand() {
    // s = 10, c = 7, t = p = (4, 3, 3): (70 − 34) / sqrt((100 − 34)²) = 36 / 66.
    let c = m(&[&[3.0, 1.0, 0.0], &[0.0, 2.0, 1.0], &[1.0, 0.0, 2.0]]);
    assert!((c.r_k() - 36.0 / 66.0).abs() < 1e-15);
    // t = (4, 3, 3), p = (5, 3, 2): (70 − (20 + 9 + 6)) / sqrt((100 − 38)(100 − 34)).
    let c = m(&[&[3.0, 1.0, 0.0], &[1.0, 2.0, 0.0], &[1.0, 0.0, 2.0]]);
    assert!((c.r_k() - 35.0 / (62.0f64 * 66.0).sqrt()).abs() < 1e-15);
}

#[test]
fn r_k_extremes_and_zero_denominator() {
    assert_eq!(m(&[&[4.0, 0.0], &[0.0, 6.0]]).r_k(), 1.0);
    assert_eq!(m(&[&[0.0, 5.0], &[5.0, 0.0]]).r_k(), -1.0);
    // Everything predicted as class 0: s² − Σ p² = 0, so R_K is defined as 0.
    assert_eq!(m(&[&[3.0, 0.0], &[2.0, 0.0]]).r_k(), 0.0);
    // Only one true class: s² − Σ t² = 0.
    assert_eq!(m(&[&[3.0, 2.0], &[0.0, 0.0]]).r_k(), 0.0);
    assert_eq!(Confusion::new(3).r_k(), 0.0);
    assert_eq!(Confusion::new(3).accuracy(), 0.0);
}

#[test]
fn precision_recall_and_counts() {
    let c = Confusion::from_labels(3, &[0, 0, 1, 1, 2, 2, 2], &[0, 1, 1, 1, 2, 0, 2]);
    assert_eq!(c.get(0, 1), 1.0);
    assert_eq!(c.true_count(2), 3.0);
    assert_eq!(c.predicted_count(0), 2.0);
    assert_eq!(c.precision(1), 2.0 / 3.0);
    assert_eq!(c.recall(2), 2.0 / 3.0);
    assert_eq!(c.precision(0), 0.5);
    // A class never predicted / never present has precision / recall 0, not NaN.
    let d = Confusion::from_labels(3, &[0, 1], &[0, 0]);
    assert_eq!(d.precision(2), 0.0);
    assert_eq!(d.recall(2), 0.0);
    let mut e = c.clone();
    e.merge(&d);
    assert_eq!(e.total(), 9.0);
}
