//! The `play`, `bench` and `maps check` subcommands: what `main.rs` calls after parsing.
//! Each returns the text to print on stdout.

use super::{BenchOptions, format_csv, format_episode, format_report, run_bench};
use crate::agents::by_name;
use crate::run::run_episode;
use crate::sim::Scenario;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Set by Ctrl-C (see [`install_ctrlc`]): benchmarks stop between episodes and print
/// what they have.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler that sets [`STOP`] (once per process; a second install is
/// ignored). A second Ctrl-C after the first ends the process at once.
pub fn install_ctrlc() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, std::sync::atomic::Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\ninterrupted: finishing the episodes in progress, then printing partial results (Ctrl-C again to quit)");
        });
    });
}

/// Makes Ctrl-C set [`STOP`] (a second Ctrl-C exits at once); the same handler as
/// [`install_ctrlc`].
pub fn stop_on_ctrl_c() {
    install_ctrlc();
}

/// `qsrmicro play`: one episode of `map` with `agent` as player 0.
pub fn play(map: &Path, agent: &str, seed: u64, json: bool) -> anyhow::Result<String> {
    let s = Scenario::load(map)?;
    let mut a = by_name(agent)?;
    let mut b = by_name(s.opponent())?;
    let name = a.name();
    let r = run_episode(&s, [a.as_mut(), b.as_mut()], seed);
    Ok(if json {
        let mut v = serde_json::to_value(&r)?;
        v["map"] = s.name().into();
        v["agent"] = name.into();
        format!("{v}\n")
    } else {
        format!("{}\n", format_episode(s.name(), &name, &r))
    })
}

/// `qsrmicro bench`: every agent on the same `episodes` seeded episodes of `map`.
pub fn bench(
    map: &Path,
    agents: &[String],
    episodes: u32,
    seed: u64,
    json: bool,
    parallel: bool,
    csv: Option<&Path>,
) -> anyhow::Result<String> {
    install_ctrlc();
    let s = Scenario::load(map)?;
    let opts = BenchOptions {
        episodes,
        seed,
        progress: std::io::stderr().is_terminal(),
        parallel,
    };
    let report = run_bench(&s, agents, &opts, &STOP)?;
    if let Some(path) = csv {
        std::fs::write(path, format_csv(&report))
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    Ok(if json {
        format!("{}\n", serde_json::to_string(&report)?)
    } else {
        format_report(&report)
    })
}

/// `qsrmicro maps check`: validates each file; a summary per file, or the first error.
pub fn check_maps(files: &[PathBuf]) -> anyhow::Result<String> {
    let mut out = String::new();
    for f in files {
        let s = Scenario::load(f)?;
        let file = s.file();
        let m = s.map();
        let blocked = (0..m.walk.height as i32)
            .flat_map(|y| (0..m.walk.width as i32).map(move |x| (x, y)))
            .filter(|&(x, y)| !m.walk.walkable(x, y))
            .count();
        out.push_str(&format!(
            "{}: ok — `{}` {}×{} px, {} blocked walk tiles, {} regions, units {} vs {}, {} waves, {} triggers, scoring {:?}, opponent `{}`, frame limit {}\n",
            f.display(),
            s.name(),
            m.width,
            m.height,
            blocked,
            m.regions.len(),
            s.initial_units(0),
            s.initial_units(1),
            file.waves.len(),
            file.triggers.len(),
            s.scoring(),
            s.opponent(),
            file.end.frame_limit
        ));
    }
    Ok(out)
}
