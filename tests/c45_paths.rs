//! The one-pass counting path (u8 columns, unit weights) and the general path (u16 columns,
//! fractional weights) must grow the same tree: checked on data with missing nominal values.

use qsrmicro::learn::c45::{C45Options, C45Tree};
use qsrmicro::learn::dataset::{Attribute, AttributeKind, Dataset, Value};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// 2,000 rows, 5 nominal attributes of 3–6 values (10% missing), label from a rule plus noise.
/// `pad` declares 300 extra unused values per attribute, which forces `u16` columns.
fn data(pad: bool, seed: u64) -> Dataset {
    let cards = [3usize, 4, 5, 6, 3];
    let attrs: Vec<Attribute> = cards
        .iter()
        .enumerate()
        .map(|(a, &c)| {
            let n = if pad { c + 300 } else { c };
            Attribute {
                name: format!("a{a}"),
                kind: AttributeKind::Nominal((0..n).map(|v| v.to_string()).collect()),
            }
        })
        .collect();
    let mut d = Dataset::new(
        "paths",
        attrs,
        "class",
        vec!["x".into(), "y".into(), "z".into()],
    )
    .unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    for _ in 0..2000 {
        let v: Vec<usize> = cards.iter().map(|&c| rng.random_range(0..c)).collect();
        let label = if v[0] == 0 {
            0
        } else if v[1] < 2 {
            1
        } else if v[3] > 2 {
            2
        } else {
            (v[2] % 3) as u16
        };
        let label = if rng.random::<f64>() < 0.15 {
            rng.random_range(0..3)
        } else {
            label
        };
        let row: Vec<Value> = v
            .iter()
            .map(|&x| {
                if rng.random::<f64>() < 0.1 {
                    Value::Missing
                } else {
                    Value::Nominal(x as u16)
                }
            })
            .collect();
        d.push_row(&row, label, 1.0).unwrap();
    }
    d
}

#[test]
fn fast_and_general_counting_grow_the_same_tree() {
    for seed in [1, 2, 3] {
        let small = data(false, seed);
        let padded = data(true, seed);
        for opts in [
            C45Options::default(),
            C45Options {
                pruned: false,
                ..Default::default()
            },
        ] {
            let a = C45Tree::fit(&opts, &small, &small.all_rows()).unwrap();
            let b = C45Tree::fit(&opts, &padded, &padded.all_rows()).unwrap();
            assert!(a.size() > 5, "a real tree");
            for r in 0..small.num_rows() {
                let (da, db) = (a.distribution(&small, r), b.distribution(&padded, r));
                for (x, y) in da.iter().zip(&db) {
                    assert!(
                        (x - y).abs() < 1e-12,
                        "seed {seed} row {r}: {da:?} vs {db:?}"
                    );
                }
            }
            // Padding adds empty branches (leaves) but no inner nodes.
            let inner = |t: &C45Tree| t.size() - t.num_leaves();
            assert_eq!(inner(&a), inner(&b), "seed {seed}");
        }
    }
}
