//! J48 parity: our C4.5 against Weka 3.9.7 J48's figures in `../shared/data/c45/`
//! (leaves, size, every test prediction, accuracy, R_K, distributions, printed trees).

use std::io::Read;
use std::path::{Path, PathBuf};

use qsrmicro::learn::arff::read_arff;
use qsrmicro::learn::c45::{C45Options, C45Tree};
use qsrmicro::learn::dataset::Dataset;
use qsrmicro::learn::metrics::Confusion;

mod common;

/// `../shared/data/c45`, or `None` (skip) when absent; a failure under
/// `QSRMICRO_REQUIRE_SHARED=1`.
fn data_dir() -> Option<PathBuf> {
    common::shared_data("c45", "")
}

fn read_gz_lines(path: &Path) -> Vec<String> {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut s = String::new();
    flate2::read::GzDecoder::new(f)
        .read_to_string(&mut s)
        .unwrap();
    s.lines().map(str::to_string).collect()
}

/// (setting name, options) for the five settings of the README.
fn settings() -> Vec<(&'static str, C45Options)> {
    let d = C45Options::default();
    vec![
        ("C025_M2", d.clone()),
        (
            "C027_M2",
            C45Options {
                confidence: C45Options::parse_confidence("0.27").unwrap(),
                ..d.clone()
            },
        ),
        (
            "U_M2",
            C45Options {
                pruned: false,
                ..d.clone()
            },
        ),
        (
            "C025_M2_S",
            C45Options {
                subtree_raising: false,
                ..d.clone()
            },
        ),
        (
            "C01_M5",
            C45Options {
                confidence: C45Options::parse_confidence("0.1").unwrap(),
                min_obj: 5,
                ..d
            },
        ),
    ]
}

fn check_dataset(name: &str, train_file: &str, test_file: &str) {
    let Some(dir) = data_dir() else { return };
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    let train = read_arff(dir.join(train_file)).unwrap();
    let test = read_arff(dir.join(test_file)).unwrap();
    for (setting, opts) in settings() {
        let e = &expected[name][setting];
        let tree = C45Tree::fit(&opts, &train, &train.all_rows()).unwrap();
        tree.check_header(&test).unwrap();
        assert_eq!(
            tree.num_leaves() as u64,
            e["leaves"].as_u64().unwrap(),
            "{name} {setting} leaves"
        );
        assert_eq!(
            tree.size() as u64,
            e["size"].as_u64().unwrap(),
            "{name} {setting} size"
        );

        let want = read_gz_lines(&dir.join(e["predictions_file"].as_str().unwrap()));
        assert_eq!(want.len(), test.num_rows());
        let mut conf = Confusion::new(test.num_classes());
        let mut mismatches = Vec::new();
        for (r, w) in want.iter().enumerate() {
            let p = tree.classify(&test, r);
            if test.class_values()[p] != *w {
                mismatches.push((r + 1, test.class_values()[p].clone(), w.clone()));
            }
            conf.add(test.labels()[r] as usize, p, 1.0);
        }
        assert!(
            mismatches.is_empty(),
            "{name} {setting}: {} prediction mismatches (line, ours, J48): {:?}",
            mismatches.len(),
            &mismatches[..mismatches.len().min(10)]
        );
        let acc = e["test_accuracy"].as_f64().unwrap();
        assert!(
            (conf.accuracy() - acc).abs() < 1e-12,
            "{name} {setting} accuracy {} vs {acc}",
            conf.accuracy()
        );
        let rk = e["r_k"].as_f64().unwrap();
        assert!(
            (conf.r_k() - rk).abs() < 1e-12,
            "{name} {setting} R_K {} vs {rk}",
            conf.r_k()
        );
        for (t, row) in e["confusion"].as_array().unwrap().iter().enumerate() {
            for (p, c) in row.as_array().unwrap().iter().enumerate() {
                assert_eq!(
                    conf.get(t, p),
                    c.as_f64().unwrap(),
                    "{name} {setting} confusion[{t}][{p}]"
                );
            }
        }
        check_distributions(
            &dir.join(e["distributions_file"].as_str().unwrap()),
            &tree,
            &test,
            name,
            setting,
        );
    }
}

fn check_distributions(path: &Path, tree: &C45Tree, test: &Dataset, name: &str, setting: &str) {
    for (r, line) in read_gz_lines(path).iter().enumerate() {
        let want: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        let got = tree.distribution(test, r);
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() < 1e-9,
                "{name} {setting} row {}: distribution {got:?} vs J48 {want:?}",
                r + 1
            );
        }
    }
}

#[test]
fn categorical_matches_j48_in_all_five_settings() {
    check_dataset("categorical", "train.arff.gz", "test.arff.gz");
}

#[test]
fn mixed_matches_j48_in_all_five_settings() {
    check_dataset("mixed", "mixed_train.arff.gz", "mixed_test.arff.gz");
}

#[test]
fn printed_trees_match_j48_to_string() {
    let Some(dir) = data_dir() else { return };
    for (train, tree_file) in [
        ("train.arff.gz", "tree_categorical_C025_M2.txt"),
        ("mixed_train.arff.gz", "tree_mixed_C025_M2.txt"),
    ] {
        let data = read_arff(dir.join(train)).unwrap();
        let tree = C45Tree::fit(&C45Options::default(), &data, &data.all_rows()).unwrap();
        let want = std::fs::read_to_string(dir.join(tree_file)).unwrap();
        let got = tree.to_weka_string();
        if got != want {
            let line = got.lines().zip(want.lines()).position(|(a, b)| a != b);
            panic!("{tree_file}: first differing line {line:?}");
        }
    }
}

#[test]
fn unpruned_without_collapse_matches_j48_dash_o() {
    // README: `-U -O -M 2` gives 10010 leaves, size 12387, accuracy 0.6760 (categorical) and
    // 3999 leaves, size 5212, accuracy 0.6420 (mixed).
    let Some(dir) = data_dir() else { return };
    let opts = C45Options {
        pruned: false,
        collapse: false,
        ..Default::default()
    };
    for (train, test, leaves, size, acc) in [
        ("train.arff.gz", "test.arff.gz", 10010, 12387, 0.6760),
        (
            "mixed_train.arff.gz",
            "mixed_test.arff.gz",
            3999,
            5212,
            0.6420,
        ),
    ] {
        let tr = read_arff(dir.join(train)).unwrap();
        let te = read_arff(dir.join(test)).unwrap();
        let tree = C45Tree::fit(&opts, &tr, &tr.all_rows()).unwrap();
        assert_eq!((tree.num_leaves(), tree.size()), (leaves, size), "{train}");
        let correct = (0..te.num_rows())
            .filter(|&r| tree.classify(&te, r) == te.labels()[r] as usize)
            .count();
        assert!(
            (correct as f64 / te.num_rows() as f64 - acc).abs() < 1e-9,
            "{train}: accuracy {correct}/{}",
            te.num_rows()
        );
    }
}
