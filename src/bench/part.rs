//! A benchmark split over shards: shard I of N plays its block of the episodes for every
//! agent and writes a part (the episodes' results in order, the agents' counters, wall
//! time and decision times); [`merge`] makes the unsharded run's report from the parts.
//!
//! Every figure of the report that counts or scores episodes is recomputed from the
//! per-episode results in episode order, so it is the unsharded report's bit for bit.
//! Timing figures cannot be: the rates are the episodes and frames over the parts' summed
//! wall time, the decision time's maximum is the parts' maximum, and its median and 99th
//! percentile are the parts' percentiles weighted by their frames (an estimate).

use super::{AgentResult, BenchOptions, BenchReport, report, run_range, summarize};
use crate::agents::AgentError;
use crate::agents::by_name;
use crate::agents::timed::DecisionTimes;
use crate::shard::{PartHeader, Shard, ShardError, config_hash, files_hash, order_parts};
use crate::sim::{EpisodeResult, Scenario, Scoring, episode_seed};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a benchmark's result depends on: the parts of one run agree on all of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchConfig {
    pub map: String,
    /// [`config_hash`] of the scenario file's contents.
    pub scenario: String,
    pub agents: Vec<String>,
    /// [`crate::shard::bytes_hash`] of every file the agents play from (`learned:` models, `rl:`
    /// policies), by path: parts played from other bytes at the same path are foreign.
    pub files: BTreeMap<String, String>,
    pub episodes: u32,
    pub seed: u64,
}

impl BenchConfig {
    /// The configuration of benchmarking `specs` on `s` as `opts` says.
    pub fn new(s: &Scenario, specs: &[String], opts: &BenchOptions) -> Self {
        let file = serde_json::to_value(s.file()).unwrap_or_default();
        BenchConfig {
            map: s.name().to_string(),
            scenario: config_hash(&file),
            agents: specs.to_vec(),
            files: files_hash(specs.iter().flat_map(|s| crate::agents::spec_files(s))),
            episodes: opts.episodes,
            seed: opts.seed,
        }
    }
}

/// One agent's share of a part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentPart {
    /// The agent's table name.
    pub agent: String,
    /// Wall time of the part's episodes, seconds.
    pub seconds: f64,
    pub decisions: DecisionTimes,
    pub counters: BTreeMap<String, u64>,
    /// The results of the part's episodes, in episode order.
    pub episodes: Vec<EpisodeResult>,
}

/// A benchmark part file: one JSON document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchPart {
    pub part: PartHeader,
    pub scoring: Scoring,
    pub agents: Vec<AgentPart>,
}

/// The `command` of a benchmark's part header.
pub const COMMAND: &str = "bench";

/// Plays shard `shard`'s block of the episodes for every agent of `specs`; `None` when
/// `stop` interrupted it (a part is written whole or not at all).
pub fn run_part(
    s: &Scenario,
    specs: &[String],
    opts: &BenchOptions,
    shard: Shard,
    stop: &AtomicBool,
) -> Result<Option<BenchPart>, AgentError> {
    let made = specs
        .iter()
        .map(|spec| by_name(spec))
        .collect::<Result<Vec<_>, _>>()?;
    let config = serde_json::to_value(BenchConfig::new(s, specs, opts)).unwrap_or_default();
    let part = PartHeader::new(COMMAND, config, shard, opts.episodes);
    let mut agents = Vec::new();
    for (spec, keep) in specs.iter().zip(made) {
        let make = || by_name(spec).ok();
        let items = part.items[0]..part.items[1];
        let (r, episodes, (seconds, decisions)) =
            run_range(s, keep.name(), &make, opts, items, stop)?;
        drop(keep);
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        agents.push(AgentPart {
            agent: r.agent,
            seconds,
            decisions,
            counters: r.counters,
            episodes,
        });
    }
    Ok(Some(BenchPart {
        part,
        scoring: s.scoring(),
        agents,
    }))
}

/// The decision times of several parts: frames summed, the maximum of the maxima, the
/// median and 99th percentile weighted by frames.
fn merge_times(ts: &[DecisionTimes]) -> DecisionTimes {
    let frames: u64 = ts.iter().map(|t| t.frames).sum();
    let w = |f: fn(&DecisionTimes) -> f64| {
        if frames == 0 {
            0.0
        } else {
            ts.iter().map(|t| f(t) * t.frames as f64).sum::<f64>() / frames as f64
        }
    };
    DecisionTimes {
        frames,
        p50_us: w(|t| t.p50_us),
        p99_us: w(|t| t.p99_us),
        max_us: ts.iter().map(|t| t.max_us).fold(0.0, f64::max),
    }
}

/// The report of the unsharded benchmark from every shard's part (named by its path in
/// errors): each part once, all of one run, each holding its block's episodes.
pub fn merge(parts: Vec<(PathBuf, BenchPart)>) -> Result<BenchReport, ShardError> {
    let heads = parts
        .iter()
        .map(|(p, b)| (p.clone(), b.part.clone()))
        .collect();
    let order = order_parts(heads)?;
    let mut by_shard: BTreeMap<u32, (PathBuf, BenchPart)> =
        parts.into_iter().map(|p| (p.1.part.shard, p)).collect();
    let parts: Vec<(PathBuf, BenchPart)> = order
        .iter()
        .filter_map(|(_, h)| by_shard.remove(&h.shard))
        .collect();
    let (first_path, first) = &parts[0];
    let config: BenchConfig =
        serde_json::from_value(first.part.config.clone()).map_err(|e| ShardError::NotAPart {
            path: first_path.clone(),
            message: format!("not a benchmark's configuration: {e}"),
        })?;
    for (path, p) in &parts {
        let bad = |message: String| ShardError::Foreign {
            path: path.clone(),
            message,
        };
        if p.agents.len() != config.agents.len() {
            return Err(bad(format!(
                "holds {} agents, the run has {}",
                p.agents.len(),
                config.agents.len()
            )));
        }
        for (a, first_a) in p.agents.iter().zip(&first.agents) {
            if a.agent != first_a.agent {
                return Err(bad(format!("agent `{}`, not `{}`", a.agent, first_a.agent)));
            }
            let [start, end] = p.part.items;
            if a.episodes.len() != (end - start) as usize {
                return Err(bad(format!(
                    "agent `{}` has {} episodes; episodes {start}..{end} are {}",
                    a.agent,
                    a.episodes.len(),
                    end - start
                )));
            }
            for (k, e) in (start..end).zip(&a.episodes) {
                if e.seed != episode_seed(config.seed, k as u64) {
                    return Err(bad(format!(
                        "agent `{}`'s episode {k} has seed {}, not the run's {}",
                        a.agent,
                        e.seed,
                        episode_seed(config.seed, k as u64)
                    )));
                }
            }
        }
    }
    let mut results: Vec<AgentResult> = Vec::new();
    for j in 0..config.agents.len() {
        let shares: Vec<&AgentPart> = parts.iter().map(|p| &p.1.agents[j]).collect();
        let episodes: Vec<EpisodeResult> = shares
            .iter()
            .flat_map(|a| a.episodes.iter().cloned())
            .collect();
        let secs = shares.iter().map(|a| a.seconds).sum();
        let times: Vec<DecisionTimes> = shares.iter().map(|a| a.decisions).collect();
        let mut r = summarize(
            shares[0].agent.clone(),
            &episodes,
            secs,
            merge_times(&times),
        );
        for a in &shares {
            for (k, v) in &a.counters {
                *r.counters.entry(k.clone()).or_insert(0) += v;
            }
        }
        results.push(r);
    }
    let opts = BenchOptions {
        episodes: config.episodes,
        seed: config.seed,
        progress: false,
        parallel: false,
        clock: crate::agents::timed::DecisionClock::Wall,
    };
    Ok(report(&config.map, first.scoring, &opts, results, false))
}

/// `spec` with each file it plays from named by what it holds, not where: a behaviour
/// model by [`crate::learn::lbo::BehaviourModel::played_hash`] (its provenance names
/// paths), any other file by its bytes' hash. The concurrent shards of a study keep their
/// models under their own directories, so this is what their parts agree on.
pub fn played_spec(spec: &str) -> String {
    let mut out = spec.to_string();
    for path in crate::agents::spec_files(spec) {
        let held = match crate::agents::learned::load_model(&path) {
            Ok(m) => format!("model#{}", m.played_hash()),
            Err(_) => files_hash([path.clone()])
                .into_values()
                .next()
                .map_or_else(String::new, |h| format!("file#{h}")),
        };
        out = out.replace(&path.display().to_string(), &held);
    }
    out
}

/// Benchmarks `specs` on `s` as shard `x.shard` of a job whose shards run at the same
/// time (`step` names it in `x.dir`): this shard plays its block of the episodes for every
/// agent into a part there (a rerun keeps a finished one), waits for the others' and
/// merges them all. Every shard ends with the report one process makes ([`merge`]: the
/// timing figures are the parts' merged), its agents named by this shard's specs, and
/// each agent's episodes in order. Interrupted, it writes no part and returns an empty
/// report marked interrupted.
pub fn run_exchanged(
    s: &Scenario,
    specs: &[String],
    opts: &BenchOptions,
    x: &crate::shard::Exchange,
    step: &str,
    stop: &AtomicBool,
) -> anyhow::Result<(BenchReport, Vec<Vec<EpisodeResult>>)> {
    let played: Vec<String> = specs.iter().map(|p| played_spec(p)).collect();
    let config = BenchConfig {
        agents: played.clone(),
        files: BTreeMap::new(),
        ..BenchConfig::new(s, specs, opts)
    };
    let header = PartHeader::new(
        COMMAND,
        serde_json::to_value(&config)?,
        x.shard,
        opts.episodes,
    );
    let own = x.part_path(step, x.shard.index, "json");
    let read = |p: &std::path::Path| -> anyhow::Result<BenchPart> {
        let bytes = std::fs::read(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
        serde_json::from_slice(&bytes)
            .map_err(|e| anyhow::anyhow!("{}: not a benchmark's part: {e}", p.display()))
    };
    let reused = read(&own).ok().filter(|p| p.part == header);
    let names: Vec<String> = match reused {
        Some(_) => specs
            .iter()
            .map(|p| by_name(p).map(|a| a.name()))
            .collect::<Result<_, _>>()?,
        None => {
            let Some(mut part) = run_part(s, specs, opts, x.shard, stop)? else {
                return Ok((
                    report(s.name(), s.scoring(), opts, Vec::new(), true),
                    Vec::new(),
                ));
            };
            part.part = header;
            let names = part.agents.iter().map(|a| a.agent.clone()).collect();
            for (a, p) in part.agents.iter_mut().zip(&played) {
                a.agent = p.clone();
            }
            crate::shard::write_atomic(&own, &serde_json::to_vec(&part)?)?;
            names
        }
    };
    let paths = match x.wait_or_stop(step, "json", stop) {
        Err(ShardError::Stopped(e)) => {
            eprintln!("{e}");
            return Ok((
                report(s.name(), s.scoring(), opts, Vec::new(), true),
                Vec::new(),
            ));
        }
        other => other?,
    };
    let parts = paths
        .into_iter()
        .map(|p| Ok((p.clone(), read(&p)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let episodes: Vec<Vec<EpisodeResult>> = (0..specs.len())
        .map(|j| {
            parts
                .iter()
                .flat_map(|(_, p)| p.agents.get(j).map_or(&[][..], |a| &a.episodes[..]))
                .cloned()
                .collect()
        })
        .collect();
    let mut r = merge(parts)?;
    for (a, name) in r.results.iter_mut().zip(names) {
        a.agent = name;
    }
    Ok((r, episodes))
}
