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
    /// QSRlib-compatible mode: read a QSRlib CSV trace, print one JSON line per relation.
    Qsrlib {
        /// QSRlib CSV trace (header row; objects as name, x, y[, w, l] column groups).
        #[arg(long)]
        input: std::path::PathBuf,
        /// rcc5, rcc8, cardir, argd, mos, qtcbs, qtccs or qtcbcs.
        #[arg(long)]
        qsr: String,
        /// QSRlib's `dynamic_args` object, as JSON.
        #[arg(long)]
        args: Option<String>,
    },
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
        Cmd::Qsrlib { input, qsr, args } => {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            qsrmicro::qsr::qsrlib::run(&input, &qsr, args.as_deref(), &mut out)?;
            std::io::Write::flush(&mut out)?;
        }
    }
    Ok(())
}
