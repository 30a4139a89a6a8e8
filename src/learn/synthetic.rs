//! Seeded synthetic data sets: boolean attributes with labels from a hidden decision tree plus
//! label noise (the shape of the J48 speed benchmark: 80,000 rows × 200 attributes, 6 classes).

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::learn::dataset::{Attribute, AttributeKind, Dataset};

/// `rows` rows of `attributes` boolean attributes (values `0`/`1`, each attribute with its own
/// bias in [0.2, 0.8]) and `classes` classes (`c0`…). The label comes from a hidden tree of
/// depth `depth` over random attributes; then a `noise` fraction of rows gets a uniform label.
pub fn boolean_tree(
    rows: usize,
    attributes: usize,
    classes: usize,
    depth: u32,
    noise: f64,
    seed: u64,
) -> Dataset {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let bias: Vec<f64> = (0..attributes)
        .map(|_| rng.random_range(0.2..0.8))
        .collect();
    let columns: Vec<Vec<u8>> = bias
        .iter()
        .map(|&p| {
            (0..rows)
                .map(|_| u8::from(rng.random::<f64>() < p))
                .collect()
        })
        .collect();
    // Hidden tree as a complete binary tree: inner node i tests `split[i]`, leaves get a class.
    let inner = (1usize << depth) - 1;
    let split: Vec<usize> = (0..inner)
        .map(|_| rng.random_range(0..attributes))
        .collect();
    let leaf_class: Vec<u16> = (0..=inner)
        .map(|_| rng.random_range(0..classes as u16))
        .collect();
    let labels: Vec<u16> = (0..rows)
        .map(|r| {
            let mut node = 0;
            while node < inner {
                node = 2 * node + 1 + columns[split[node]][r] as usize;
            }
            if rng.random::<f64>() < noise {
                rng.random_range(0..classes as u16)
            } else {
                leaf_class[node - inner]
            }
        })
        .collect();
    let attrs = (0..attributes)
        .map(|a| Attribute {
            name: format!("a{a}"),
            kind: AttributeKind::Nominal(vec!["0".into(), "1".into()]),
        })
        .collect();
    let class_values = (0..classes).map(|c| format!("c{c}")).collect();
    Dataset::from_u8_columns(
        "boolean_tree",
        attrs,
        columns,
        "class",
        class_values,
        labels,
    )
    .expect("generated columns are consistent")
}
