//! The `qsrmicro` command line: parses arguments and calls the library.

use clap::{Parser, Subcommand};

/// Learn StarCraft: Brood War micro-management by observation with qualitative spatial relations.
#[derive(Parser)]
#[command(name = "qsrmicro", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List the unit types qsrmicro knows, with their BWAPI figures.
    Units,
    /// Fit C4.5 (as Weka's J48) on a train ARFF and score it on a test ARFF.
    C45(C45Args),
}

/// Options of `qsrmicro c45` (J48's names in brackets).
#[derive(clap::Args)]
struct C45Args {
    /// Training data, ARFF or ARFF.gz (class = last attribute).
    #[arg(long)]
    train: std::path::PathBuf,
    /// Test data with the same attributes.
    #[arg(long)]
    test: std::path::PathBuf,
    /// Confidence factor for pruning (-C), read as a 32-bit float like J48.
    #[arg(long, default_value = "0.25")]
    cf: String,
    /// Minimum number of rows in at least two branches of a split (-M).
    #[arg(long, default_value_t = 2)]
    min_obj: usize,
    /// No pruning (-U); the tree is still collapsed.
    #[arg(long)]
    unpruned: bool,
    /// Prune without subtree raising (-S).
    #[arg(long)]
    no_raise: bool,
    /// Write one predicted class label per test row into this file.
    #[arg(long)]
    predictions: Option<std::path::PathBuf>,
    /// Print the tree in J48's text form (to stderr with --json).
    #[arg(long)]
    tree: bool,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match cli.command {
        Cmd::Units => {
            for t in qsrmicro::game::UnitType::ALL {
                let d = t.data();
                println!(
                    "{:<30} hp {:>3} sh {:>3} speed {:>5.2} px/frame range {:>3} px",
                    d.name,
                    d.hp,
                    d.shields,
                    d.top_speed(),
                    d.weapon.map_or(0, |w| w.max_range)
                );
            }
        }
        Cmd::C45(a) => {
            use qsrmicro::learn::c45::{C45Options, run::run};
            let options = C45Options {
                confidence: C45Options::parse_confidence(&a.cf)?,
                min_obj: a.min_obj,
                pruned: !a.unpruned,
                subtree_raising: !a.no_raise,
                collapse: true,
            };
            let report = run(&a.train, &a.test, &options)?;
            if let Some(p) = &a.predictions {
                let text: String = report
                    .predictions
                    .iter()
                    .map(|l| format!("{l}\n"))
                    .collect();
                std::fs::write(p, text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            }
            if a.tree {
                if a.json {
                    eprint!("{}", report.tree)
                } else {
                    print!("{}", report.tree)
                }
            }
            if a.json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!(
                    "leaves {} size {} test accuracy {:.4} R_K {:.4} fit {:.3} s",
                    report.leaves,
                    report.size,
                    report.test_accuracy,
                    report.r_k,
                    report.fit_seconds
                );
            }
        }
    }
    Ok(())
}
