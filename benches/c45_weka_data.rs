//! Writes the C4.5 speed-benchmark data set (see `benches/c45.rs`) as ARFF, to time Weka's J48
//! on exactly the same rows: `cargo bench --bench c45_weka_data -- out.arff` (a
//! data writer, not a criterion bench).

use std::time::Instant;

use qsrmicro::learn::arff::write_arff;
use qsrmicro::learn::c45::{C45Options, C45Tree};
use qsrmicro::learn::synthetic::boolean_tree;

/// CPU time of this process so far, seconds (Linux `/proc/self/stat`, 100 ticks per second).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let f: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with("--"))
        .unwrap_or_else(|| "c45_bench_80000x200.arff".into());
    let data = boolean_tree(80_000, 200, 6, 8, 0.1, 42);
    write_arff(&data, &out)?;
    let (t, cpu) = (Instant::now(), cpu_seconds());
    let tree = C45Tree::fit(&C45Options::default(), &data, &data.all_rows())?;
    let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - cpu);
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
        "wrote {out}; our fit {wall:.3} s wall, {cpu:.2} s CPU, {} leaves, size {}",
        tree.num_leaves(),
        tree.size()
    );
    Ok(())
}
