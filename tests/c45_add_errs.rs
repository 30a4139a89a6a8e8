//! Weka's `Stats.addErrs` values from the J48 reference README, which must match exactly.

use qsrmicro::learn::c45::C45Options;
use qsrmicro::learn::c45::stats::{add_errs, normal_inverse};

#[test]
fn add_errs_matches_weka_table_exactly() {
    let cases: [(&str, [f64; 4]); 3] = [
        (
            "0.25",
            [
                1.2377968440954012,
                1.4605500322408935,
                2.7496114511898675,
                0.8957465216186346,
            ],
        ),
        (
            "0.27",
            [
                1.1763193554570082,
                1.3581442045237329,
                2.5286797749268928,
                0.867507200351742,
            ],
        ),
        (
            "0.1",
            [
                1.9122475755001893,
                2.5947525526720145,
                5.086949748377521,
                1.1328987058380087,
            ],
        ),
    ];
    let args = [(6.0, 0.0), (14.0, 1.0), (100.0, 10.0), (2.0, 0.5)];
    for (cf, want) in cases {
        let cf = C45Options::parse_confidence(cf).unwrap();
        for ((n, e), w) in args.iter().zip(want) {
            assert_eq!(add_errs(*n, *e, cf), w, "addErrs({n}, {e}, {cf})");
        }
    }
}

#[test]
fn z_from_one_minus_cf_in_f32() {
    // 1 − CF in f32 (0.7300000190734863), not in f64 (0.7299999892711639).
    let cf = C45Options::parse_confidence("0.27").unwrap();
    assert_eq!(normal_inverse((1.0f32 - cf) as f64), 0.6128130487022316);
    assert_eq!(normal_inverse(1.0 - cf as f64), 0.6128129585684756);
}

#[test]
fn add_errs_edge_cases() {
    let cf = 0.25f32;
    // All wrong (e + 0.5 >= N): N − e, never below 0.
    assert_eq!(add_errs(3.0, 3.0, cf), 0.0);
    assert_eq!(add_errs(3.0, 2.6, cf), 3.0 - 2.6);
    // Above 0.5 Weka leaves the estimate unmodified.
    assert_eq!(add_errs(10.0, 2.0, 0.6), 0.0);
    // Grows with the confidence asked for (smaller CF, more pessimistic).
    assert!(add_errs(50.0, 5.0, 0.1) > add_errs(50.0, 5.0, 0.25));
}
