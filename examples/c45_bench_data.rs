//! Writes the C4.5 speed-benchmark data set (see `benches/c45.rs`) as ARFF, to time Weka's J48
//! on exactly the same rows: `cargo run --release --example c45_bench_data -- out.arff`.

use std::time::Instant;

use qsrmicro::learn::arff::write_arff;
use qsrmicro::learn::c45::{C45Options, C45Tree};
use qsrmicro::learn::synthetic::boolean_tree;

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "c45_bench_80000x200.arff".into());
    let data = boolean_tree(80_000, 200, 6, 8, 0.1, 42);
    write_arff(&data, &out)?;
    let t = Instant::now();
    let tree = C45Tree::fit(&C45Options::default(), &data, &data.all_rows())?;
    if std::env::var("C45_STAGES").is_ok() {
        for (name, o) in [
            (
                "unpruned, no collapse",
                C45Options {
                    pruned: false,
                    collapse: false,
                    ..Default::default()
                },
            ),
            (
                "unpruned",
                C45Options {
                    pruned: false,
                    ..Default::default()
                },
            ),
            (
                "pruned, no raising",
                C45Options {
                    subtree_raising: false,
                    ..Default::default()
                },
            ),
        ] {
            let t = Instant::now();
            let tr = C45Tree::fit(&o, &data, &data.all_rows())?;
            println!(
                "{name}: {:.3} s, {} leaves",
                t.elapsed().as_secs_f64(),
                tr.num_leaves()
            );
        }
    }
    println!(
        "wrote {out}; our fit {:.3} s, {} leaves, size {}",
        t.elapsed().as_secs_f64(),
        tree.num_leaves(),
        tree.size()
    );
    Ok(())
}
