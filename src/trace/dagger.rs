//! Recording for DAgger (Ross, Gordon & Bagnell 2011): the learner plays, and in every
//! frame the expert is also asked what it would do in that very state; the trace keeps the
//! learner's observations with the **expert's** commands as the frame's `commands`, and its
//! header says so (`"labels": "commands"`, `"labeller": "expert"`), so training reads the
//! labels from those commands ([`crate::learn::lbo::labels::CommandLabeller`]) instead of
//! the next frame's orders (which are the learner's).
//!
//! The labeller sees every frame of the episode (it keeps per-unit memory between frames:
//! the expert remembers pending shots, its last move points and headings); its commands
//! are never executed.

use super::format::FrameRecord;
use crate::agents::{Agent, EpisodeInfo};
use crate::game::{Command, Observation};

/// Wraps the acting agent and the labelling one: the actor's commands are played, the
/// labeller's are recorded.
pub struct DaggerRecorder<'a> {
    actor: &'a mut dyn Agent,
    labeller: &'a mut dyn Agent,
    episode: u32,
    frames: Vec<FrameRecord>,
    labels: Vec<Command>,
}

impl<'a> DaggerRecorder<'a> {
    pub fn new(actor: &'a mut dyn Agent, labeller: &'a mut dyn Agent) -> Self {
        DaggerRecorder {
            actor,
            labeller,
            episode: 0,
            frames: Vec::new(),
            labels: Vec::with_capacity(16),
        }
    }

    /// Sets the episode index written into the next frames.
    pub fn set_episode(&mut self, episode: u32) {
        self.episode = episode;
    }

    /// The frames recorded since the last call (observations with the labeller's commands).
    pub fn take_frames(&mut self) -> Vec<FrameRecord> {
        std::mem::take(&mut self.frames)
    }
}

impl Agent for DaggerRecorder<'_> {
    fn name(&self) -> String {
        self.actor.name()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.frames.clear();
        self.actor.start_episode(info);
        self.labeller.start_episode(info);
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.labels.clear();
        self.labeller.act(obs, &mut self.labels);
        self.actor.act(obs, out);
        self.frames.push(FrameRecord {
            episode: self.episode,
            obs: obs.clone(),
            commands: self.labels.clone(),
        });
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.actor.counters()
    }
}

/// What [`record_dagger`] records.
#[derive(Clone, Debug)]
pub struct DaggerRecordOptions {
    pub map: std::path::PathBuf,
    /// Spec of the acting agent (the learner, `learned:PATH`).
    pub actor: String,
    /// Spec of the labelling agent (`expert`).
    pub labeller: String,
    pub episodes: u32,
    /// Run seed: episode i is seeded with `sim::episode_seed(seed, i)`.
    pub seed: u64,
    pub out: std::path::PathBuf,
    pub progress: bool,
}

/// Records `opts.episodes` episodes of the actor playing with the labeller's commands as
/// the labels, a few episodes at a time in parallel, each written whole (in episode order)
/// and flushed; stops after whole episodes when `stop` is set. An existing trace of the
/// same map and actor is appended to. Returns the episodes written and the actor's mean
/// score over them.
pub fn record_dagger(
    opts: &DaggerRecordOptions,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<(u32, f64)> {
    use super::{EpisodeEnd, TraceHeader, TraceSource, TraceWriter};
    use crate::agents::by_name;
    use crate::sim::{Scenario, episode_seed, run_episode};
    use rayon::prelude::*;
    use std::sync::atomic::Ordering;
    let s = Scenario::load(&opts.map)?;
    // Fail early on bad specs.
    by_name(&opts.actor)?;
    by_name(&opts.labeller)?;
    by_name(s.opponent())?;
    let mut header = TraceHeader::new(
        (**s.map()).clone(),
        &opts.actor,
        0,
        opts.seed,
        TraceSource::Emulator,
    );
    header.labels = Some(crate::learn::lbo::labels::LABELS_COMMANDS.to_string());
    header.labeller = Some(opts.labeller.clone());
    let mut w = if opts.out.exists() {
        TraceWriter::append(&opts.out, &header)?
    } else {
        TraceWriter::create(&opts.out, &header)?
    };
    let bar = if opts.progress {
        indicatif::ProgressBar::with_draw_target(
            Some(opts.episodes as u64),
            indicatif::ProgressDrawTarget::stderr(),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(format!("dagger record {} on {}", opts.actor, s.name()));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} {elapsed}")
    {
        bar.set_style(style);
    }
    let first = w.next_episode();
    let chunk = (2 * rayon::current_num_threads()).max(1) as u32;
    let (mut written, mut score_sum) = (0u32, 0.0);
    let mut next = 0u32;
    while next < opts.episodes && !stop.load(Ordering::Relaxed) {
        let batch: Vec<u32> = (next..(next + chunk).min(opts.episodes)).collect();
        next += batch.len() as u32;
        let played: Vec<anyhow::Result<(u64, Vec<FrameRecord>, EpisodeEnd)>> = batch
            .par_iter()
            .map(|&k| {
                let index = first + k;
                let seed = episode_seed(opts.seed, index as u64);
                let mut actor = by_name(&opts.actor)?;
                let mut labeller = by_name(&opts.labeller)?;
                let mut opponent = by_name(s.opponent())?;
                let mut rec = DaggerRecorder::new(actor.as_mut(), labeller.as_mut());
                rec.set_episode(index);
                let r = run_episode(&s, [&mut rec, opponent.as_mut()], seed);
                let frames = rec.take_frames();
                bar.inc(1);
                Ok((seed, frames, EpisodeEnd::finished(index, &r)))
            })
            .collect();
        for p in played {
            let (seed, frames, end) = p?;
            w.write_episode(seed, &frames, &end)?;
            written += 1;
            score_sum += end.score_value;
        }
    }
    bar.finish_and_clear();
    Ok((
        written,
        if written > 0 {
            score_sum / written as f64
        } else {
            0.0
        },
    ))
}
