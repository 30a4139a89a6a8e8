//! Benchmark runners: every agent on the same seeded episodes of a scenario, one table.

pub mod part;
pub mod svg;

pub use crate::run::report::{
    AgentResult, BenchReport, format_csv, format_episode, format_realisation, format_report,
    headline, mean_sd, score_cell, set_fractions, summarize, wilson95,
};

use crate::agents::timed::{DecisionClock, DecisionTimes, Timed};
use crate::agents::{Agent, AgentError, by_name};
use crate::run::run_nth_episode;
use crate::sim::{EpisodeResult, Scenario};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How to run a benchmark.
#[derive(Clone, Copy, Debug)]
pub struct BenchOptions {
    pub episodes: u32,
    /// Run seed; episode i is seeded with `episode_seed(seed, i)`.
    pub seed: u64,
    /// Show a progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
    /// Run episodes on all cores (results are the same as sequentially).
    pub parallel: bool,
    /// The clock that times decisions.
    pub clock: DecisionClock,
}

/// Plays `opts.episodes` episodes of `s` with agent `spec` as player 0 and the scenario's
/// opponent as player 1. `stop` interrupts between episodes (partial results).
pub fn run_agent(
    s: &Scenario,
    spec: &str,
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<(AgentResult, Vec<EpisodeResult>), AgentError> {
    // Fail early on bad specs, not inside the worker threads.
    let keep = by_name(spec)?;
    run_made_agent(s, spec, keep, opts, stop)
}

/// [`run_agent`] with the agent of `spec` already made (`keep`). It is kept until the
/// end: it holds its model loaded for the fresh agent of every episode, so the model
/// file is read once (`learned::load_model` keeps only models some agent holds).
fn run_made_agent(
    s: &Scenario,
    spec: &str,
    keep: Box<dyn Agent>,
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<(AgentResult, Vec<EpisodeResult>), AgentError> {
    let made = run_named(s, keep.name(), &|| by_name(spec).ok(), opts, stop);
    drop(keep);
    made.map(|(r, eps, _)| (r, eps))
}

/// Plays `opts.episodes` episodes of `s` with a fresh agent from `make` as player 0 (one
/// per episode) and the scenario's opponent as player 1: how an agent of your own joins a
/// benchmark (`examples/my_agent.rs`). `make` returning `None` skips the episode.
pub fn run_with(
    s: &Scenario,
    make: &(dyn Fn() -> Option<Box<dyn Agent>> + Sync),
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<(AgentResult, Vec<EpisodeResult>), AgentError> {
    let name = make().map(|a| a.name()).ok_or_else(|| AgentError {
        spec: "(made agent)".into(),
        known: String::new(),
        reason: Some("the agent factory made no agent".into()),
    })?;
    run_named(s, name, make, opts, stop).map(|(r, eps, _)| (r, eps))
}

/// An agent's run: its summary, its episodes' results in order, and the wall time
/// (seconds) and decision times the summary was made of.
type Ran = (AgentResult, Vec<EpisodeResult>, (f64, DecisionTimes));

/// [`run_with`] for an agent whose table name is `name`.
fn run_named(
    s: &Scenario,
    name: String,
    make: &(dyn Fn() -> Option<Box<dyn Agent>> + Sync),
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<Ran, AgentError> {
    run_range(s, name, make, opts, 0..opts.episodes, stop)
}

/// [`run_named`] over episodes `items` of the run only (a shard's block).
fn run_range(
    s: &Scenario,
    name: String,
    make: &(dyn Fn() -> Option<Box<dyn Agent>> + Sync),
    opts: &BenchOptions,
    items: std::ops::Range<u32>,
    stop: &AtomicBool,
) -> Result<Ran, AgentError> {
    by_name(s.opponent())?;
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::with_draw_target(
            Some(items.len() as u64),
            indicatif::ProgressDrawTarget::stderr(),
        );
        b.set_message(format!("{} on {}", name, s.name()));
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} {elapsed}")
        {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    // An episode's result, its decision times (ns) and the agent's counters.
    type Played = (EpisodeResult, Vec<u32>, Vec<(&'static str, u64)>);
    let play = |i: u32| -> Option<Played> {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let mut a = Timed::with_clock(make()?, opts.clock);
        let mut b = by_name(s.opponent()).ok()?;
        let r = run_nth_episode(s, [&mut a, b.as_mut()], opts.seed, i);
        bar.inc(1);
        let counters = crate::agents::Agent::counters(&a);
        Some((r, a.take_times(), counters))
    };
    let start = Instant::now();
    let played: Vec<Played> = if opts.parallel {
        items
            .clone()
            .into_par_iter()
            .map(play)
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    } else {
        items
            .clone()
            .map(play)
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    };
    let secs = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let mut times: Vec<u32> = played.iter().flat_map(|p| p.1.iter().copied()).collect();
    let dt = DecisionTimes::from_ns(&mut times);
    let mut counters = std::collections::BTreeMap::new();
    for (k, v) in played.iter().flat_map(|p| p.2.iter()) {
        *counters.entry(k.to_string()).or_insert(0) += v;
    }
    let results: Vec<EpisodeResult> = played.into_iter().map(|p| p.0).collect();
    let mut summary = summarize(name, &results, secs, dt);
    summary.counters = counters;
    Ok((summary, results, (secs, dt)))
}

/// Benchmarks each agent spec on the same seeded episodes of `s`.
pub fn run_bench(
    s: &Scenario,
    specs: &[String],
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<BenchReport, AgentError> {
    run_bench_episodes(s, specs, opts, stop).map(|(r, _)| r)
}

/// [`run_bench`], also returning every agent's episode results (in episode order), for
/// per-episode plots.
pub fn run_bench_episodes(
    s: &Scenario,
    specs: &[String],
    opts: &BenchOptions,
    stop: &AtomicBool,
) -> Result<(BenchReport, Vec<Vec<EpisodeResult>>), AgentError> {
    // Fail early on any bad spec, before hours of benchmarking. Each agent made here
    // plays its own run (its model is read once) and is dropped after it.
    let made = specs
        .iter()
        .map(|spec| by_name(spec))
        .collect::<Result<Vec<_>, _>>()?;
    let mut results = Vec::new();
    let mut episodes = Vec::new();
    for (spec, keep) in specs.iter().zip(made) {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let (r, eps) = run_made_agent(s, spec, keep, opts, stop)?;
        results.push(r);
        episodes.push(eps);
    }
    let interrupted = stop.load(Ordering::Relaxed);
    Ok((
        report(s.name(), s.scoring(), opts, results, interrupted),
        episodes,
    ))
}

/// The report of agents' `results` on the run `opts` of a map: each learned agent's
/// fraction of the expert, and the run's simulated frames per second of wall time.
fn report(
    map: &str,
    scoring: crate::sim::Scoring,
    opts: &BenchOptions,
    mut results: Vec<AgentResult>,
    interrupted: bool,
) -> BenchReport {
    let (mut frames, mut secs) = (0.0, 0.0);
    for r in &results {
        frames += r.frames_mean * r.episodes as f64;
        if r.sim_frames_per_second > 0.0 {
            secs += r.frames_mean * r.episodes as f64 / r.sim_frames_per_second;
        }
    }
    set_fractions(scoring, &mut results);
    BenchReport {
        map: map.to_string(),
        episodes: opts.episodes,
        seed: opts.seed,
        scoring,
        sim_frames_per_second: if secs > 0.0 { frames / secs } else { 0.0 },
        results,
        interrupted,
    }
}
