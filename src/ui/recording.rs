//! Recording the episodes people play: one learning trace per player and map in the
//! `--record` directory (`NAME_MAP.trace.gz`), in `qsrmicro record`'s format (source
//! `human`, agent `human:NAME`; the person's commands are each frame's commands). Each
//! episode is written whole and flushed when it ends, so stopping the server loses no
//! finished episode; one left early (page closed, restart, another map) is kept and
//! marked `disconnected`. Episode i of a file is seeded `episode_seed(seed, i)`, as
//! `record` and `bench` seed theirs, and a file that exists is appended to.
//!
//! Episodes played with DART noise ([`Noise`]: the person's point commands turned before
//! they are played) go to a file of their own, `NAME_MAP.dart-pP-tDEG.trace.gz`, whose
//! header is `record --noise`'s: `"labels": "commands"`, the person the labeller, the
//! perturbation's words; its frames keep the commands the person gave.

use super::messages::EpisodeScore;
use crate::run::perturb::Noise;
use crate::sim::{Scenario, episode_seed};
use crate::trace::{EpisodeEnd, FrameRecord, TraceHeader, TraceSource, TraceWriter};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Where and as whom episodes are recorded, and what they scored.
pub struct Recording {
    dir: Option<PathBuf>,
    player: String,
    seed: u64,
    /// The open trace of each map and noise, by [`key`].
    writers: HashMap<String, TraceWriter>,
    /// Without a directory: the next episode index of each map and noise, by [`key`].
    counters: HashMap<String, u32>,
    scores: Vec<EpisodeScore>,
}

impl Recording {
    /// Records into `dir` (none: play without recording) as `player`, run seed `seed`.
    pub fn new(dir: Option<PathBuf>, player: &str, seed: u64) -> anyhow::Result<Self> {
        if let Some(d) = &dir {
            std::fs::create_dir_all(d).map_err(|e| {
                anyhow::anyhow!("{}: cannot create the directory: {e}", d.display())
            })?;
        }
        Ok(Recording {
            dir,
            player: player.to_string(),
            seed,
            writers: HashMap::new(),
            counters: HashMap::new(),
            scores: Vec::new(),
        })
    }

    /// The agent name the traces carry.
    pub fn agent(&self) -> String {
        format!("human:{}", self.player)
    }

    pub fn player(&self) -> &str {
        &self.player
    }

    /// The trace file of map `map` played with `noise`, if recording.
    pub fn path_of(&self, map: &str, noise: Option<&Noise>) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| match noise {
            None => crate::trace::player_trace_path(d, &self.player, map),
            Some(n) => crate::trace::tagged_player_trace_path(d, &self.player, map, &n.file_tag()),
        })
    }

    /// Starts the next episode on `s` played with `noise` (opening or creating its
    /// trace): its index and seed.
    pub fn begin(&mut self, s: &Scenario, noise: Option<&Noise>) -> anyhow::Result<(u32, u64)> {
        let run_seed = self.seed;
        let seed_of = move |i: u32| episode_seed(run_seed, i as u64);
        Ok(match self.writer(s, noise)? {
            Some(w) => {
                let index = w.next_episode();
                let seed = seed_of(index);
                w.start_episode(seed)?;
                (index, seed)
            }
            None => {
                let index = *self.counters.entry(key(s, noise)).or_insert(0);
                (index, seed_of(index))
            }
        })
    }

    /// Adds one frame to the episode in progress on `s` played with `noise`.
    pub fn frame(
        &mut self,
        s: &Scenario,
        noise: Option<&Noise>,
        record: &FrameRecord,
    ) -> anyhow::Result<()> {
        if let Some(w) = self.writers.get_mut(&key(s, noise)) {
            w.frame(record)?;
        }
        Ok(())
    }

    /// Ends the episode in progress on `s` played with `noise`: writes it whole (flushed)
    /// and adds its score (`result` as the page shows it) to the list.
    pub fn finish(
        &mut self,
        s: &Scenario,
        noise: Option<&Noise>,
        end: &EpisodeEnd,
        result: &str,
    ) -> anyhow::Result<()> {
        match self.writers.get_mut(&key(s, noise)) {
            Some(w) => w.end_episode(end)?,
            None => *self.counters.entry(key(s, noise)).or_insert(0) += 1,
        }
        self.scores.push(EpisodeScore {
            episode: end.episode,
            map: s.name().to_string(),
            result: result.to_string(),
            kills: end.score.first().map_or(0, |sc| sc.kills),
            losses: end.score.first().map_or(0, |sc| sc.losses),
            frames: end.frames,
            score_value: end.score_value,
        });
        Ok(())
    }

    /// The scores of the episodes played so far.
    pub fn scores(&self) -> &[EpisodeScore] {
        &self.scores
    }

    fn writer(
        &mut self,
        s: &Scenario,
        noise: Option<&Noise>,
    ) -> anyhow::Result<Option<&mut TraceWriter>> {
        let Some(path) = self.path_of(s.name(), noise) else {
            return Ok(None);
        };
        let k = key(s, noise);
        if !self.writers.contains_key(&k) {
            let mut header = TraceHeader::new(
                crate::game::MapInfo::clone(s.map()),
                &self.agent(),
                0,
                self.seed,
                TraceSource::Human,
            );
            if let Some(n) = noise {
                // `record --noise`'s header: training reads the labels from the commands.
                n.mark_header(&mut header, &self.agent());
            }
            let w = open(&path, &header)?;
            self.writers.insert(k.clone(), w);
        }
        Ok(self.writers.get_mut(&k))
    }
}

/// The trace of `s` played with `noise` among the open ones: the map's name, and the
/// perturbation's words when there is one.
fn key(s: &Scenario, noise: Option<&Noise>) -> String {
    match noise {
        None => s.name().to_string(),
        Some(n) => format!("{}\n{}", s.name(), n.describe()),
    }
}

fn open(path: &Path, header: &TraceHeader) -> anyhow::Result<TraceWriter> {
    Ok(if path.exists() {
        TraceWriter::append(path, header)?
    } else {
        TraceWriter::create(path, header)?
    })
}
