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
    }
    Ok(())
}
