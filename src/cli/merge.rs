//! `qsrmicro merge`: the parts of a sharded job into the output of the unsharded one
//! (docs/cluster.md): a benchmark's report, a recording's trace file, a multi-seed
//! training's summary.

use crate::bench::part::{self as bench_part, BenchPart};
use crate::bench::{format_csv, format_report};
use crate::learn::lbo::files::read_maybe_gz;
use crate::learn::lbo::files::write_atomic;
use crate::rl::seeds::{self, SeedsPart, format_summary};
use crate::run::record;
use crate::shard::{PartHeader, Shard, order_parts};
use crate::trace::{TraceReader, concat_parts};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// Options of `qsrmicro merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The part files, every shard's once, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Print the benchmark's report as one JSON object (as `bench --json`).
    #[arg(long)]
    pub json: bool,
    /// Also write a benchmark's table as CSV to this file (as `bench --csv`).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The trace file a recording's parts merge into (as a fresh `record --out`; an
    /// existing file is replaced).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Writes a shard's `part` (whose header is `header`) to `path` through a temporary file
/// and a rename, and says which of the job's `items` (episodes, seeds) it holds.
pub(super) fn write_part(
    path: &Path,
    part: &impl serde::Serialize,
    header: &PartHeader,
    items: &str,
) -> anyhow::Result<String> {
    let bytes = serde_json::to_vec(part)?;
    write_atomic(path, &[bytes.as_slice(), b"\n"].concat())
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let [a, b] = header.items;
    Ok(format!(
        "shard {}/{}: {items} {a}..{b} of {}; wrote {}\n",
        header.shard,
        header.shards,
        header.total,
        path.display()
    ))
}

/// The error of a shard that `stop` interrupted: it wrote no part (`then`: what a rerun
/// does).
pub(super) fn interrupted(shard: Shard, then: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "interrupted: no part written; rerun shard {}/{}{then}",
        shard.index,
        shard.count
    )
}

/// Every part file of `parts` read as a `what` part (gunzipped by name).
fn read_parts<T: serde::de::DeserializeOwned>(
    parts: &[PathBuf],
    what: &str,
) -> anyhow::Result<Vec<(PathBuf, T)>> {
    parts
        .iter()
        .map(|p| {
            let bytes = read_maybe_gz(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            let part: T = serde_json::from_slice(&bytes)
                .map_err(|e| anyhow::anyhow!("{}: not a {what} part: {e}", p.display()))?;
            Ok((p.clone(), part))
        })
        .collect()
}

/// The first line of `path` (gunzipped when its name ends in `.gz`) as JSON.
fn first_line(path: &Path) -> anyhow::Result<serde_json::Value> {
    let file = std::fs::File::open(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let input: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(flate2::read::MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    let mut line = String::new();
    BufReader::new(input)
        .read_line(&mut line)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    serde_json::from_str(&line)
        .map_err(|e| anyhow::anyhow!("{}:1: not a part file: {e}", path.display()))
}

/// The kind of job a part file is from: `bench`, `record`, …
fn command_of(path: &Path) -> anyhow::Result<String> {
    // A benchmark's part is one JSON object; a trace part's first line is the trace
    // header. Both hold the part header as `part`.
    let v = first_line(path)?;
    let h: PartHeader = serde_json::from_value(v["part"].clone()).map_err(|e| {
        anyhow::anyhow!(
            "{}:1: not a part file (no part header: {e}); parts are written by --shard",
            path.display()
        )
    })?;
    Ok(h.command)
}

impl MergeArgs {
    /// Checks the parts are one whole job and writes or prints its output.
    pub fn run(&self) -> anyhow::Result<String> {
        let commands = self
            .parts
            .iter()
            .map(|p| command_of(p))
            .collect::<anyhow::Result<Vec<_>>>()?;
        match commands[0].as_str() {
            bench_part::COMMAND => self.bench(),
            record::COMMAND => self.record(),
            seeds::COMMAND => self.rl(),
            other => anyhow::bail!(
                "{}: parts of `{other}` cannot be merged by this build",
                self.parts[0].display()
            ),
        }
    }

    fn record(&self) -> anyhow::Result<String> {
        let Some(out) = &self.out else {
            anyhow::bail!("a recording's parts merge into a trace file: give --out TRACE");
        };
        if self.json || self.csv.is_some() {
            anyhow::bail!("--json and --csv are for a benchmark's parts");
        }
        let mut heads = Vec::new();
        let mut first = None;
        for p in &self.parts {
            let h = TraceReader::open(p)?.header().clone();
            let part = h.part.clone().ok_or_else(|| {
                anyhow::anyhow!("{}: a whole trace, not a part of one", p.display())
            })?;
            heads.push((p.clone(), *part));
            first.get_or_insert(h);
        }
        let order = order_parts(heads)?;
        let parts: Vec<(PathBuf, [u32; 2])> =
            order.iter().map(|(p, h)| (p.clone(), h.items)).collect();
        let header = first.ok_or_else(|| anyhow::anyhow!("no part files given"))?;
        let m = concat_parts(out, &header, &parts)?;
        Ok(format!(
            "recorded {} episodes ({} frames, mean score {:.2}); {} holds {} episodes\n",
            m.episodes,
            m.frames,
            m.mean_score,
            out.display(),
            m.episodes
        ))
    }

    fn rl(&self) -> anyhow::Result<String> {
        if self.out.is_some() || self.json || self.csv.is_some() {
            anyhow::bail!("--out, --json and --csv are not for a training's parts");
        }
        let parts: Vec<(PathBuf, SeedsPart)> = read_parts(&self.parts, "training")?;
        let config = parts[0].1.part.config.clone();
        let runs = seeds::merge(parts)?;
        let num = |k: &str| config[k].as_u64().unwrap_or_default();
        Ok(format_summary(
            &runs,
            num("eval_episodes") as u32,
            num("eval_seed"),
        ))
    }

    fn bench(&self) -> anyhow::Result<String> {
        if self.out.is_some() {
            anyhow::bail!("--out is for a recording's parts; a benchmark's report is printed");
        }
        let parts: Vec<(PathBuf, BenchPart)> = read_parts(&self.parts, "benchmark")?;
        let report = bench_part::merge(parts)?;
        if let Some(path) = &self.csv {
            std::fs::write(path, format_csv(&report))
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        Ok(if self.json {
            format!("{}\n", serde_json::to_string(&report)?)
        } else {
            format_report(&report)
        })
    }
}
