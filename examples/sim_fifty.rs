//! A fixed-work driver for instruction-count profiling of the emulator
//! (`valgrind --tool=cachegrind target/release/examples/sim_fifty 5`): plays N full
//! 50 vs 50 Dragoons fights (builtin/builtin, seeds 1..=N) and prints each result.

use qsrmicro::agents::builtin::Builtin;
use qsrmicro::sim::{Scenario, run_episode};
use std::path::Path;

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let big =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/fifty_v_fifty.json"))
            .expect("benches/fifty_v_fifty.json");
    for seed in 1..=n {
        let (mut a, mut o) = (Builtin::new(), Builtin::new());
        let r = run_episode(&big, [&mut a, &mut o], seed);
        println!("{seed}: {r:?}");
    }
}
