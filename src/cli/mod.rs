//! The `qsrmicro` command line: one argument struct per command, each turning itself into
//! the library's options (`options()`) and running (`run()`); the argument groups several
//! commands share, with the library's defaults ([`args`]); and `qsrmicro --help` with the
//! commands grouped by task ([`GROUPS`]).

pub mod args;
pub mod connect;
pub mod dagger;
pub mod human;
pub mod learn;
pub mod measure;
pub mod merge;
pub mod reference;
pub mod rl;
pub mod ui;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::sync::atomic::AtomicBool;

/// Learn StarCraft: Brood War micro-management by observation with qualitative spatial relations.
#[derive(Parser)]
#[command(name = "qsrmicro", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Cmd,
}

/// The commands; [`GROUPS`] orders them by task for `--help`.
#[derive(Subcommand)]
pub enum Cmd {
    /// Play one episode of a map in the emulator and print its result.
    Play(measure::PlayArgs),
    /// Benchmark agents on the same seeded episodes of a map.
    Bench(measure::BenchArgs),
    /// Merge the parts of a sharded job (`--shard I/N`) into the unsharded job's output.
    Merge(merge::MergeArgs),
    /// List the unit types qsrmicro knows, with their BWAPI figures.
    Units,
    /// Map files.
    Maps(measure::MapsArgs),
    /// Record an agent's play (player 0) on seeded episodes into a learning trace.
    Record(learn::RecordArgs),
    /// Learn a behaviour model from traces (representation search, per-class model).
    Train(learn::TrainArgs),
    /// Compare learners and QSR vs metric representations on traces (each after its own
    /// search).
    Compare(learn::CompareArgs),
    /// Print a behaviour model's rules in QSR words.
    Explain(learn::ExplainArgs),
    /// Export the data set of traces (default representation) for Weka or sklearn.
    Export(learn::ExportArgs),
    /// DAgger: the learner plays, the expert labels the states it visits, refit; repeat.
    Dagger(dagger::DaggerArgs),
    /// The thesis-style study end to end: record, train, benchmark, write docs/results.md.
    ///
    /// Records the expert, trains QSR and metric models, benchmarks everything and writes
    /// docs/results.md with tables and SVG plots.
    Reproduce(dagger::ReproduceArgs),
    /// The thesis's human study: subjects' play, models learned from them, learning curves.
    ///
    /// Synthetic subjects (human:subject1…5) play 30 episodes per map, any traces people
    /// recorded join them; models are learned from each subject, the best, all, and all
    /// without practice; everything is benchmarked on held-out episodes and written to a page.
    HumanStudy(human::HumanStudyArgs),
    /// Reinforcement learning past the learned model: SARSA(λ), EXPERT-LbO.
    Rl(rl::RlArgs),
    /// The emulator as a server: bots connect over TCP (protocol: bridge/PROTOCOL.md).
    Serve(connect::ServeArgs),
    /// A bot process: plays an agent against a server (emulator or BWAPI relay).
    Bot(connect::BotArgs),
    /// Play the maps in a browser (a local web server), recorded as learning traces.
    Ui(ui::UiArgs),
    /// QSRlib-compatible mode: read a QSRlib CSV trace, print one JSON line per relation.
    Qsrlib(reference::QsrlibArgs),
    /// Fit C4.5 (as Weka's J48) on a train ARFF and score it on a test ARFF.
    C45(reference::C45Args),
}

/// The commands by task, as `qsrmicro --help` lists them.
pub const GROUPS: &[(&str, &[&str])] = &[
    (
        "Play and measure",
        &["play", "ui", "bench", "units", "maps"],
    ),
    (
        "Learn",
        &[
            "record",
            "train",
            "compare",
            "explain",
            "export",
            "dagger",
            "rl",
            "reproduce",
            "human-study",
        ],
    ),
    ("Run on a cluster", &["merge"]),
    ("Connect", &["serve", "bot"]),
    ("Reference implementations", &["qsrlib", "c45"]),
];

/// The command line's definition, its help listing the commands by task.
pub fn command() -> clap::Command {
    let cmd = Cli::command();
    let width = GROUPS
        .iter()
        .flat_map(|(_, names)| names.iter().map(|n| n.len()))
        .max()
        .unwrap_or(0);
    let mut list = String::new();
    for (title, names) in GROUPS {
        list.push_str(&format!("{title}:\n"));
        for name in *names {
            let about = cmd
                .find_subcommand(name)
                .and_then(|c| c.get_about())
                .map(|a| a.to_string())
                .unwrap_or_default();
            list.push_str(&format!("  {name:<width$}  {about}\n"));
        }
        list.push('\n');
    }
    cmd.help_template(format!(
        "{{about-with-newline}}\n{{usage-heading}} {{usage}}\n\n{list}\
         Options:\n{{options}}\n\nqsrmicro help COMMAND (or COMMAND --help): the command's options.\n"
    ))
}

/// Parses the process's arguments (exits with clap's message on an error or `--help`).
pub fn parse() -> Cli {
    let m = command().get_matches();
    Cli::from_arg_matches(&m).unwrap_or_else(|e| e.exit())
}

/// Set by Ctrl-C (see [`install_ctrlc`]): benchmarks, recordings and studies stop between
/// episodes and print what they have.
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
