//! Play and measure: `units`, `play`, `bench`, `maps check`. Each command's `run` returns
//! the text to print on stdout.

use super::args::{SeedArg, progress};
use crate::agents::by_name;
use crate::agents::timed::DecisionClock;
use crate::bench::part::run_part;
use crate::bench::{BenchOptions, format_csv, format_episode, format_report, run_bench};
use crate::run::run_episode;
use crate::shard::ShardSpec;
use crate::sim::Scenario;
use std::path::PathBuf;

/// `qsrmicro units`: the unit types with their BWAPI figures.
pub fn units() -> String {
    crate::game::UnitType::ALL
        .iter()
        .map(|t| {
            let d = t.data();
            format!(
                "{:<30} hp {:>3} sh {:>3} speed {:>5.2} px/frame range {:>3} px\n",
                d.name,
                d.hp,
                d.shields,
                d.top_speed(),
                d.weapon.map_or(0, |w| w.max_range)
            )
        })
        .collect()
}

/// Options of `qsrmicro play`.
#[derive(clap::Args)]
pub struct PlayArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// Agent of player 0 (builtin, expert, random, learned:PATH, …).
    #[arg(long, default_value = "builtin")]
    pub agent: String,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl PlayArgs {
    /// One episode of the map with the agent as player 0.
    pub fn run(&self) -> anyhow::Result<String> {
        let s = Scenario::load(&self.map)?;
        let mut a = by_name(&self.agent)?;
        let mut b = by_name(s.opponent())?;
        let name = a.name();
        let r = run_episode(&s, [a.as_mut(), b.as_mut()], self.seed.seed);
        Ok(if self.json {
            let mut v = serde_json::to_value(&r)?;
            v["map"] = s.name().into();
            v["agent"] = name.into();
            format!("{v}\n")
        } else {
            format!("{}\n", format_episode(s.name(), &name, &r))
        })
    }
}

/// Options of `qsrmicro bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// Comma-separated agents of player 0 (builtin, expert, random, learned:PATH).
    #[arg(
        long = "agents",
        alias = "agent",
        value_delimiter = ',',
        default_value = "builtin"
    )]
    pub agents: Vec<String>,
    /// Episodes per agent (the same seeded episodes for every agent).
    #[arg(long, default_value_t = 100)]
    pub episodes: u32,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run episodes on one core only (the results are the same).
    #[arg(long)]
    pub sequential: bool,
    /// What times the decisions: `wall` (elapsed time, which counts whatever else the
    /// host runs meanwhile) or `thread` (the deciding thread's CPU time, what the bot's
    /// own code costs; a system call per reading, about 1 µs a decision, so cheap agents
    /// read high).
    #[arg(long, default_value = "wall")]
    pub clock: DecisionClock,
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Play only shard I of N of the episodes (I from 1; `env` or `env/N` reads I from
    /// SLURM_ARRAY_TASK_ID, or JOB_COMPLETION_INDEX + 1) and write its part to
    /// --part-out; `qsrmicro merge` makes the whole run's report from the parts.
    #[arg(long, requires = "part_out", conflicts_with_all = ["json", "csv"], help_heading = "Sharding (docs/cluster.md)")]
    pub shard: Option<ShardSpec>,
    /// The part file of --shard (`{I}` and `{N}` are replaced by the shard's index and
    /// count); written through a temporary file and a rename.
    #[arg(long, requires = "shard", help_heading = "Sharding (docs/cluster.md)")]
    pub part_out: Option<PathBuf>,
}

impl BenchArgs {
    /// The benchmark's options.
    pub fn options(&self) -> BenchOptions {
        BenchOptions {
            episodes: self.episodes,
            seed: self.seed.seed,
            progress: progress(),
            parallel: !self.sequential,
            clock: self.clock,
        }
    }

    /// Every agent on the same seeded episodes of the map; Ctrl-C prints what is done.
    pub fn run(&self) -> anyhow::Result<String> {
        super::install_ctrlc();
        let s = Scenario::load(&self.map)?;
        if let (Some(spec), Some(out)) = (&self.shard, &self.part_out) {
            let shard = spec.resolve()?;
            let path = shard.path(out);
            let Some(part) = run_part(&s, &self.agents, &self.options(), shard, &super::STOP)?
            else {
                return Err(super::merge::interrupted(shard, ""));
            };
            return super::merge::write_part(&path, &part, &part.part, "episodes");
        }
        let report = run_bench(&s, &self.agents, &self.options(), &super::STOP)?;
        if let Some(path) = &self.csv {
            std::fs::write(path, format_csv(&report))
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        Ok(if self.json {
            format!("{}\n", serde_json::to_string(&report)?)
        } else if self.clock == DecisionClock::Thread {
            format!(
                "{}decision times: CPU time of the deciding thread (--clock thread)\n",
                format_report(&report)
            )
        } else {
            format_report(&report)
        })
    }
}

/// Options of `qsrmicro maps`.
#[derive(clap::Args)]
pub struct MapsArgs {
    #[command(subcommand)]
    pub command: MapsCmd,
}

/// The `maps` subcommands.
#[derive(clap::Subcommand)]
pub enum MapsCmd {
    /// Validate map files and print a summary of each.
    Check {
        /// Map files (maps/*.json).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

impl MapsArgs {
    /// `maps check`: validates each file; a summary per file, or the first error.
    pub fn run(&self) -> anyhow::Result<String> {
        let MapsCmd::Check { files } = &self.command;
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
}
