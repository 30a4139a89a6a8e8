//! A fixed-work driver for instruction-count profiling of the emulator:
//! `valgrind --tool=cachegrind target/release/examples/sim_fifty 5` plays 5 full 50 vs 50
//! Dragoons fights (benches/fifty_v_fifty.json, builtin on both sides, seeds 1..=5);
//! `sim_fifty 100 dvh` plays 100 fights of maps/dragoons_vs_hydralisks.json instead.
//! Prints each result, so two builds can be checked for the same outcomes.

use qsrmicro::agents::builtin::Builtin;
use qsrmicro::run::run_episode;
use qsrmicro::sim::Scenario;
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let file = match args.next().as_deref() {
        Some("dvh") => "maps/dragoons_vs_hydralisks.json",
        _ => "benches/fifty_v_fifty.json",
    };
    let scenario = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(file))
        .unwrap_or_else(|e| panic!("{file}: {e}"));
    for seed in 1..=n {
        let (mut a, mut o) = (Builtin::new(), Builtin::new());
        let r = run_episode(&scenario, [&mut a, &mut o], seed);
        println!("{seed}: {r:?}");
    }
}
