//! `qsrmicro record`: plays seeded episodes of a map in the emulator with the observed
//! agent as player 0, wrapped in a [`Recorder`], and writes each finished episode (its
//! frames and its end) to a trace, flushed, before the next one starts — so Ctrl-C or a
//! crash loses at most the episode in progress.
//!
//! Episode i of a trace file is seeded with `sim::episode_seed(seed, i)`, the seeds
//! `qsrmicro bench` uses: a fresh trace of N episodes holds exactly the N episodes a bench
//! with the same seed plays. Recording into an existing trace of the same map and agent
//! appends N more episodes, numbered (and seeded) on from the last whole one.
//!
//! With [`RecordOptions::noise`] (DART, [`super::perturb`]) the commands played are
//! perturbed and the trace keeps the agent's own: its header says `"labels": "commands"`
//! (the agent the labeller), so training reads the labels from the recorded commands, not
//! from the next frame's orders, which are the perturbed ones.
//!
//! Sharded ([`record_part`]), shard I of N records its block of a fresh trace's episodes
//! into a part, itself a trace; `trace::concat_parts` joins the parts into the file one
//! process writes.

use super::perturb::{Noise, Perturber};
use super::{Recorder, run_nth_episode};
use crate::agents::by_name;
use crate::shard::{PartHeader, Shard, config_hash, files_hash};
use crate::sim::{Scenario, episode_seed};
use crate::trace::{EpisodeEnd, TraceHeader, TraceSource, TraceWriter};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// What to record.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    /// Map (scenario) file.
    pub map: PathBuf,
    /// Spec of the observed agent (player 0).
    pub agent: String,
    /// Episodes to add.
    pub episodes: u32,
    /// Run seed.
    pub seed: u64,
    /// Trace file (`.gz` for gzip).
    pub out: PathBuf,
    /// DART: perturb the played commands (the trace keeps the agent's); `None` plays them
    /// as given.
    pub noise: Option<Noise>,
    pub progress: bool,
}

/// What a recording run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordSummary {
    /// Episodes written by this run.
    pub written: u32,
    /// Whole episodes in the file now.
    pub total: u32,
    /// Frames written by this run.
    pub frames: u64,
    /// Mean of the scenario's score of the observed player over this run's episodes.
    pub mean_score: f64,
    /// With noise: (commands with a target point played, of them perturbed).
    pub perturbed: (u64, u64),
}

/// Records `opts.episodes` episodes; stops early (after a whole episode) when `stop` is set.
pub fn record(opts: &RecordOptions, stop: &AtomicBool) -> anyhow::Result<RecordSummary> {
    check(opts)?;
    let s = Scenario::load(&opts.map)?;
    let header = header(&s, opts);
    let mut w = if opts.out.exists() {
        TraceWriter::append(&opts.out, &header)?
    } else {
        TraceWriter::create(&opts.out, &header)?
    };
    play(&s, opts, &mut w, opts.episodes, stop)
}

/// The `command` of a recording's part header.
pub const COMMAND: &str = "record";

/// What a recording's output depends on: the parts of one sharded recording agree on it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordConfig {
    pub map: String,
    /// [`config_hash`] of the scenario file's contents.
    pub scenario: String,
    pub agent: String,
    /// [`crate::shard::bytes_hash`] of every file the agent plays from (a `learned:`
    /// model), by path.
    pub files: std::collections::BTreeMap<String, String>,
    pub episodes: u32,
    pub seed: u64,
    /// Whether the parts (and so the merged trace) are gzip.
    pub gzip: bool,
    /// The perturbation of the played commands ([`Noise::describe`]), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<String>,
}

/// An error naming the option when the noise is out of range.
fn check(opts: &RecordOptions) -> anyhow::Result<()> {
    if let Some(n) = &opts.noise {
        n.check().map_err(anyhow::Error::msg)?;
    }
    Ok(())
}

/// Records shard `shard`'s block of the `opts.episodes` episodes of a fresh trace into
/// the part `opts.out` (replaced whole: written to `OUT.tmp` and renamed when every
/// episode of the block is in). `None` when `stop` interrupted it: no part is written.
pub fn record_part(
    opts: &RecordOptions,
    shard: Shard,
    stop: &AtomicBool,
) -> anyhow::Result<Option<RecordSummary>> {
    check(opts)?;
    let s = Scenario::load(&opts.map)?;
    let config = RecordConfig {
        map: s.name().to_string(),
        scenario: config_hash(&serde_json::to_value(s.file())?),
        agent: opts.agent.clone(),
        files: files_hash(crate::agents::spec_files(&opts.agent)),
        episodes: opts.episodes,
        seed: opts.seed,
        gzip: opts.out.extension().is_some_and(|e| e == "gz"),
        noise: opts.noise.map(|n| n.describe()),
    };
    let gzip = config.gzip;
    let part = PartHeader::new(COMMAND, serde_json::to_value(config)?, shard, opts.episodes);
    let [start, end] = part.items;
    let mut header = header(&s, opts);
    header.part = Some(Box::new(part));
    let mut tmp = opts.out.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    if let Some(dir) = opts.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    }
    let mut w = TraceWriter::create_from(&tmp, &header, start, gzip)?;
    let sum = play(&s, opts, &mut w, end - start, stop)?;
    if sum.written < end - start {
        return Ok(None);
    }
    w.sync()?;
    drop(w);
    std::fs::rename(&tmp, &opts.out).map_err(|e| anyhow::anyhow!("{}: {e}", opts.out.display()))?;
    Ok(Some(sum))
}

/// The trace header of recording `opts` on `s`: with noise, the labels are the recorded
/// commands, the agent's.
fn header(s: &Scenario, opts: &RecordOptions) -> TraceHeader {
    let mut h = TraceHeader::new(
        (**s.map()).clone(),
        &opts.agent,
        0,
        opts.seed,
        TraceSource::Emulator,
    );
    if let Some(n) = &opts.noise {
        n.mark_header(&mut h, &opts.agent);
    }
    h
}

/// Plays `episodes` episodes into `w`, numbered and seeded on from its next episode.
fn play(
    s: &Scenario,
    opts: &RecordOptions,
    w: &mut TraceWriter,
    episodes: u32,
    stop: &AtomicBool,
) -> anyhow::Result<RecordSummary> {
    let mut agent = by_name(&opts.agent)?;
    let mut opponent = by_name(s.opponent())?;
    let bar = if opts.progress {
        ProgressBar::with_draw_target(Some(episodes as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "record {prefix} [{elapsed_precise}] {bar:30} {pos}/{len} ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(format!("{} {}", s.name(), opts.agent));
    let mut sum = RecordSummary {
        written: 0,
        total: w.next_episode(),
        frames: 0,
        mean_score: 0.0,
        perturbed: (0, 0),
    };
    let mut score_sum = 0.0;
    for _ in 0..episodes {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let index = w.next_episode();
        let seed = episode_seed(opts.seed, index as u64);
        let mut rec = Recorder::new(agent.as_mut());
        rec.set_episode(index);
        rec.set_noise(opts.noise.map(|n| Perturber::new(n, seed)));
        let r = run_nth_episode(s, [&mut rec, opponent.as_mut()], opts.seed, index);
        if let Some(p) = rec.noise() {
            sum.perturbed.0 += p.points;
            sum.perturbed.1 += p.turned;
        }
        let frames = rec.take_frames();
        let end = EpisodeEnd::finished(index, &r);
        w.write_episode(seed, &frames, &end)?;
        sum.written += 1;
        sum.frames += frames.len() as u64;
        score_sum += r.score_value;
        bar.inc(1);
        bar.set_message(format!("mean score {:.2}", score_sum / sum.written as f64));
    }
    bar.finish_and_clear();
    sum.total = w.next_episode();
    sum.mean_score = if sum.written > 0 {
        score_sum / sum.written as f64
    } else {
        0.0
    };
    Ok(sum)
}

/// Records `opts.episodes` episodes of a fresh trace as shard `x.shard` of a job whose
/// shards run at the same time (`step` names it in `x.dir`): this shard records its
/// block into a part there (a rerun keeps a finished one), waits for the others' and
/// joins them all into `opts.out`, the file one process records. Every shard of the job
/// ends with the same trace and summary.
pub fn record_exchanged(
    opts: &RecordOptions,
    x: &crate::shard::Exchange,
    step: &str,
    stop: &AtomicBool,
) -> anyhow::Result<RecordSummary> {
    let s = Scenario::load(&opts.map)?;
    let mut config = serde_json::json!({
        "map": s.name(),
        "scenario": config_hash(&serde_json::to_value(s.file())?),
        "agent": opts.agent,
        "files": files_hash(crate::agents::spec_files(&opts.agent)),
        "episodes": opts.episodes,
        "seed": opts.seed,
    });
    if let Some(n) = &opts.noise {
        config["noise"] = n.describe().into();
    }
    let ext = "trace.gz";
    let ids: Vec<u32> = x.step(COMMAND, &config, step, opts.episodes, |block| {
        let part = RecordOptions {
            out: x.part_path(step, x.shard.index, ext),
            ..opts.clone()
        };
        match record_part(&part, x.shard, stop)? {
            Some(_) => Ok(block.collect()),
            None => anyhow::bail!(
                "interrupted: no part written; rerun shard {}/{}",
                x.shard.index,
                x.shard.count
            ),
        }
    })?;
    let mut heads = Vec::new();
    for k in 1..=x.shard.count {
        let p = x.part_path(step, k, ext);
        let h = crate::trace::TraceReader::open(&p)?.header().clone();
        let part = h
            .part
            .ok_or_else(|| anyhow::anyhow!("{}: a whole trace, not a part of one", p.display()))?;
        heads.push((p, *part));
    }
    let parts: Vec<(PathBuf, [u32; 2])> = crate::shard::order_parts(heads)?
        .into_iter()
        .map(|(p, h)| (p, h.items))
        .collect();
    if let Some(dir) = opts.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    }
    let m = crate::trace::concat_parts(&opts.out, &header(&s, opts), &parts)?;
    debug_assert_eq!(ids.len() as u32, m.episodes);
    Ok(RecordSummary {
        written: m.episodes,
        total: m.episodes,
        frames: m.frames,
        mean_score: m.mean_score,
        perturbed: (0, 0),
    })
}
