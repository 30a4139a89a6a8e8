//! C4.5 fit time on the J48 speed-benchmark shape: 80,000 rows × 200 boolean attributes,
//! 6 classes (labels from a hidden depth-8 tree, 10% label noise), J48 default options.
//! Weka 3.9.7 J48 takes about 4.5 s on such a set on these machines; the target is ≤ 1.1 s.
//! `cargo bench --bench c45_weka_data -- FILE.arff` writes the same set for Weka.

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::learn::c45::{C45Options, C45Tree};
use qsrmicro::learn::synthetic::boolean_tree;

fn fit_80k_x_200(c: &mut Criterion) {
    let data = boolean_tree(80_000, 200, 6, 8, 0.1, 42);
    let rows = data.all_rows();
    let mut g = c.benchmark_group("c45");
    g.sample_size(10);
    g.bench_function("fit_80000x200_bool_6class_default", |b| {
        b.iter(|| C45Tree::fit(&C45Options::default(), &data, &rows).unwrap())
    });
    g.bench_function("fit_80000x200_bool_6class_unpruned", |b| {
        b.iter(|| {
            C45Tree::fit(
                &C45Options {
                    pruned: false,
                    ..Default::default()
                },
                &data,
                &rows,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, fit_80k_x_200);
criterion_main!(benches);
