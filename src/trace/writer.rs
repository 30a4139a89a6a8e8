//! Writing traces: whole episodes at a time, flushed, so a crash or Ctrl-C loses at most
//! the episode in progress.

use super::TraceError;
use super::format::{EpisodeEnd, FrameRecord, TraceHeader, TraceLine};
use flate2::Compression;
use flate2::write::GzEncoder;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Appends episodes to a trace file. A path ending in `.gz` is gzip-compressed, one gzip
/// member per episode, so a truncated file still holds every whole episode before the cut.
pub struct TraceWriter {
    path: PathBuf,
    file: BufWriter<File>,
    gzip: bool,
    /// The episode in progress, as encoded lines (written only when it ends).
    pending: Vec<u8>,
    episode: Option<u32>,
    episodes_written: u32,
}

fn is_gzip(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "gz")
}

impl TraceWriter {
    /// Creates (or truncates) `path` and writes the header line.
    pub fn create(path: &Path, header: &TraceHeader) -> Result<Self, TraceError> {
        TraceWriter::create_from(path, header, 0, is_gzip(path))
    }

    /// Creates (or truncates) `path`, gzip or not as `gzip` says (a temporary file takes
    /// its final name's), writes the header line, and numbers episodes from `first`: a
    /// shard's part of a recording holds the episodes from its block's start.
    pub fn create_from(
        path: &Path,
        header: &TraceHeader,
        first: u32,
        gzip: bool,
    ) -> Result<Self, TraceError> {
        let file = File::create(path).map_err(|e| TraceError::io(path, e))?;
        let mut w = TraceWriter {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            gzip,
            pending: Vec::new(),
            episode: None,
            episodes_written: first,
        };
        w.encode(&TraceLine::Header(header.clone()))?;
        w.flush_pending()?;
        Ok(w)
    }

    /// Syncs the file to disk: before a part's temporary file is renamed into place.
    pub fn sync(&mut self) -> Result<(), TraceError> {
        self.file
            .flush()
            .map_err(|e| TraceError::io(&self.path, e))?;
        self.file
            .get_ref()
            .sync_all()
            .map_err(|e| TraceError::io(&self.path, e))
    }

    /// Opens an existing trace to append episodes after those it holds. Its header must
    /// name the same map, agent and player as `header`; new episodes are numbered on from
    /// the last whole one.
    pub fn append(path: &Path, header: &TraceHeader) -> Result<Self, TraceError> {
        let existing = super::reader::read_trace(path)?;
        let h = &existing.header;
        if h.map != header.map || h.agent != header.agent || h.player != header.player {
            return Err(TraceError::Mismatch {
                path: path.to_path_buf(),
                message: format!(
                    "it holds map `{}`, agent `{}`, player {}; this run is map `{}`, agent `{}`, player {}",
                    h.map, h.agent, h.player, header.map, header.agent, header.player
                ),
            });
        }
        if h.labels != header.labels || h.perturbation != header.perturbation {
            let words = |t: &TraceHeader| match (&t.labels, &t.perturbation) {
                (None, None) => "its played commands".to_string(),
                (l, p) => format!(
                    "labels `{}`{}",
                    l.as_deref().unwrap_or("orders"),
                    p.as_ref()
                        .map_or(String::new(), |p| format!(", played {p}"))
                ),
            };
            return Err(TraceError::Mismatch {
                path: path.to_path_buf(),
                message: format!("it holds {}; this run records {}", words(h), words(header)),
            });
        }
        if existing.dropped.is_some() {
            // Rewrite the whole episodes so the torn tail does not sit between old and new.
            let mut w = TraceWriter::create(path, h)?;
            for ep in &existing.episodes {
                w.write_episode(ep.seed, &ep.frames, &ep.end)?;
            }
            return Ok(w);
        }
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| TraceError::io(path, e))?;
        Ok(TraceWriter {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            gzip: is_gzip(path),
            pending: Vec::new(),
            episode: None,
            episodes_written: existing.episodes.last().map_or(0, |e| e.episode + 1),
        })
    }

    /// Index the next episode will get.
    pub fn next_episode(&self) -> u32 {
        self.episodes_written
    }

    /// Starts an episode; returns its index.
    pub fn start_episode(&mut self, seed: u64) -> Result<u32, TraceError> {
        let episode = self.episodes_written;
        self.pending.clear();
        self.episode = Some(episode);
        self.encode(&TraceLine::EpisodeStart { episode, seed })?;
        Ok(episode)
    }

    /// Adds one frame to the episode in progress (kept in memory until the episode ends).
    pub fn frame(&mut self, record: &FrameRecord) -> Result<(), TraceError> {
        self.encode_ref(record)
    }

    /// Ends the episode in progress: writes it whole and flushes the file.
    pub fn end_episode(&mut self, end: &EpisodeEnd) -> Result<(), TraceError> {
        self.encode(&TraceLine::EpisodeEnd(end.clone()))?;
        self.flush_pending()?;
        self.episode = None;
        self.episodes_written += 1;
        Ok(())
    }

    /// Writes one whole episode (start, frames, end) and flushes.
    pub fn write_episode(
        &mut self,
        seed: u64,
        frames: &[FrameRecord],
        end: &EpisodeEnd,
    ) -> Result<u32, TraceError> {
        let episode = self.start_episode(seed)?;
        for f in frames {
            let mut f = f.clone();
            f.episode = episode;
            self.frame(&f)?;
        }
        let mut end = end.clone();
        end.episode = episode;
        end.seed = seed;
        self.end_episode(&end)?;
        Ok(episode)
    }

    /// Drops the episode in progress without writing it.
    pub fn abandon_episode(&mut self) {
        self.pending.clear();
        self.episode = None;
    }

    fn encode(&mut self, line: &TraceLine) -> Result<(), TraceError> {
        serde_json::to_writer(&mut self.pending, line).map_err(|e| TraceError::Encode {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        self.pending.push(b'\n');
        Ok(())
    }

    fn encode_ref(&mut self, record: &FrameRecord) -> Result<(), TraceError> {
        // Same bytes as `encode(&TraceLine::Frame(record.clone()))` without the clone.
        #[derive(serde::Serialize)]
        struct Tagged<'a> {
            #[serde(rename = "type")]
            kind: &'static str,
            #[serde(flatten)]
            record: &'a FrameRecord,
        }
        let t = Tagged {
            kind: "frame",
            record,
        };
        serde_json::to_writer(&mut self.pending, &t).map_err(|e| TraceError::Encode {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        self.pending.push(b'\n');
        Ok(())
    }

    fn flush_pending(&mut self) -> Result<(), TraceError> {
        let path = self.path.clone();
        if self.gzip {
            let mut gz = GzEncoder::new(&mut self.file, Compression::fast());
            gz.write_all(&self.pending)
                .and_then(|_| gz.finish().map(|_| ()))
                .map_err(|e| TraceError::io(&path, e))?;
        } else {
            self.file
                .write_all(&self.pending)
                .map_err(|e| TraceError::io(&path, e))?;
        }
        self.file.flush().map_err(|e| TraceError::io(&path, e))?;
        self.pending.clear();
        Ok(())
    }
}
