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
    /// Play one episode of a map in the emulator and print its result.
    Play {
        /// Map file (maps/*.json).
        #[arg(long)]
        map: std::path::PathBuf,
        /// Agent of player 0 (builtin, expert, random, …).
        #[arg(long, default_value = "builtin")]
        agent: String,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print the result as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Benchmark agents on the same seeded episodes of a map.
    Bench {
        #[arg(long)]
        map: std::path::PathBuf,
        /// Comma-separated agents of player 0.
        #[arg(long, value_delimiter = ',', default_value = "builtin")]
        agent: Vec<String>,
        #[arg(long, default_value_t = 100)]
        episodes: u32,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Run episodes on one core only.
        #[arg(long)]
        sequential: bool,
    },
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
    /// Map files.
    Maps {
        #[command(subcommand)]
        command: MapsCmd,
    },
}

#[derive(Subcommand)]
enum MapsCmd {
    /// Validate map files and print a summary of each.
    Check {
        #[arg(required = true)]
        files: Vec<std::path::PathBuf>,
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
        Cmd::Play {
            map,
            agent,
            seed,
            json,
        } => print!("{}", qsrmicro::bench::cli::play(&map, &agent, seed, json)?),
        Cmd::Bench {
            map,
            agent,
            episodes,
            seed,
            json,
            sequential,
        } => print!(
            "{}",
            qsrmicro::bench::cli::bench(&map, &agent, episodes, seed, json, !sequential)?
        ),
        Cmd::Maps {
            command: MapsCmd::Check { files },
        } => print!("{}", qsrmicro::bench::cli::check_maps(&files)?),
        Cmd::Qsrlib { input, qsr, args } => {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            qsrmicro::qsr::qsrlib::run(&input, &qsr, args.as_deref(), &mut out)?;
            std::io::Write::flush(&mut out)?;
        }
    }
    Ok(())
}
