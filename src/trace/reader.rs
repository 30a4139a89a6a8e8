//! Reading traces, one whole episode at a time.
//!
//! A file whose last line is torn (a crash while writing, a truncated gzip member) keeps
//! every whole episode before the tear and reports what it dropped. A malformed line
//! anywhere else is an error naming the file and the line number.

use super::TraceError;
use super::format::{
    EpisodeTrace, FrameRecord, TRACE_FORMAT, TRACE_VERSION, TraceHeader, TraceLine,
};
use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{BufRead, BufReader, ErrorKind};
use std::path::{Path, PathBuf};

/// What a reader left out at the end of a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dropped {
    /// Line number (1-based) where the dropped part starts.
    pub from_line: u64,
    /// Frames of the unfinished episode that were left out.
    pub frames: usize,
    /// Why: a torn last line, or an episode without its end record.
    pub reason: String,
}

impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "dropped an unfinished episode from line {} ({} frames): {}",
            self.from_line, self.frames, self.reason
        )
    }
}

/// A whole trace in memory.
#[derive(Clone, Debug)]
pub struct Trace {
    pub header: TraceHeader,
    pub episodes: Vec<EpisodeTrace>,
    pub dropped: Option<Dropped>,
}

/// Reads a whole trace file (`.gz` decompressed).
pub fn read_trace(path: &Path) -> Result<Trace, TraceError> {
    let mut r = TraceReader::open(path)?;
    let mut episodes = Vec::new();
    while let Some(ep) = r.next_episode()? {
        episodes.push(ep);
    }
    Ok(Trace {
        header: r.header().clone(),
        episodes,
        dropped: r.dropped().cloned(),
    })
}

/// Streams the episodes of a trace file.
pub struct TraceReader {
    path: PathBuf,
    input: Box<dyn BufRead>,
    header: TraceHeader,
    line_no: u64,
    buf: Vec<u8>,
    dropped: Option<Dropped>,
    done: bool,
}

// One value at a time on the stack; boxing the line would allocate for every frame.
#[allow(clippy::large_enum_variant)]
enum Next {
    Line(TraceLine),
    /// End of the input (with the reason when it was torn).
    End(Option<String>),
}

impl TraceReader {
    /// Opens a trace and reads its header.
    pub fn open(path: &Path) -> Result<Self, TraceError> {
        let file = File::open(path).map_err(|e| TraceError::io(path, e))?;
        let input: Box<dyn BufRead> = if path.extension().is_some_and(|e| e == "gz") {
            Box::new(BufReader::new(MultiGzDecoder::new(file)))
        } else {
            Box::new(BufReader::new(file))
        };
        Self::from_reader(path, input)
    }

    /// Reads a trace from any buffered input; `path` names it in errors.
    pub fn from_reader(path: &Path, input: Box<dyn BufRead>) -> Result<Self, TraceError> {
        let mut r = TraceReader {
            path: path.to_path_buf(),
            input,
            header: TraceHeader::new(Default::default(), "", 0, 0, super::TraceSource::Emulator),
            line_no: 0,
            buf: Vec::new(),
            dropped: None,
            done: false,
        };
        match r.next_line()? {
            Next::Line(TraceLine::Header(h)) => {
                if h.format != TRACE_FORMAT {
                    return Err(r.format_error(format!(
                        "field `format` is `{}`, expected `{TRACE_FORMAT}`",
                        h.format
                    )));
                }
                if h.version != TRACE_VERSION {
                    return Err(r.format_error(format!(
                        "trace version {} is not supported (this build reads version {TRACE_VERSION})",
                        h.version
                    )));
                }
                r.header = h;
            }
            Next::Line(_) => {
                return Err(r.format_error("the first line must be the header".into()));
            }
            Next::End(_) => {
                return Err(r.format_error("empty file: no header line".into()));
            }
        }
        Ok(r)
    }

    pub fn header(&self) -> &TraceHeader {
        &self.header
    }

    /// What was left out at the end, once the reader has reached it.
    pub fn dropped(&self) -> Option<&Dropped> {
        self.dropped.as_ref()
    }

    /// The next whole episode, or `None` at the end of the file.
    pub fn next_episode(&mut self) -> Result<Option<EpisodeTrace>, TraceError> {
        if self.done {
            return Ok(None);
        }
        let (episode, seed, start_line) = match self.next_line()? {
            Next::Line(TraceLine::EpisodeStart { episode, seed }) => (episode, seed, self.line_no),
            Next::Line(_) => {
                return Err(self.format_error("expected an `episode_start` line".into()));
            }
            Next::End(torn) => {
                self.done = true;
                if let Some(reason) = torn {
                    self.dropped = Some(Dropped {
                        from_line: self.line_no,
                        frames: 0,
                        reason,
                    });
                }
                return Ok(None);
            }
        };
        let mut frames: Vec<FrameRecord> = Vec::new();
        loop {
            match self.next_line()? {
                Next::Line(TraceLine::Frame(f)) => {
                    if f.episode != episode {
                        return Err(self.format_error(format!(
                            "frame of episode {} inside episode {episode}",
                            f.episode
                        )));
                    }
                    frames.push(f);
                }
                Next::Line(TraceLine::EpisodeEnd(end)) => {
                    if end.episode != episode {
                        return Err(self.format_error(format!(
                            "end of episode {} inside episode {episode}",
                            end.episode
                        )));
                    }
                    return Ok(Some(EpisodeTrace {
                        episode,
                        seed,
                        frames,
                        end,
                    }));
                }
                Next::Line(_) => {
                    return Err(self.format_error(format!(
                        "episode {episode} (from line {start_line}) has no `episode_end` before this line"
                    )));
                }
                Next::End(torn) => {
                    self.done = true;
                    self.dropped = Some(Dropped {
                        from_line: start_line,
                        frames: frames.len(),
                        reason: torn.unwrap_or_else(|| {
                            format!("episode {episode} has no `episode_end` line")
                        }),
                    });
                    return Ok(None);
                }
            }
        }
    }

    fn next_line(&mut self) -> Result<Next, TraceError> {
        self.buf.clear();
        let read = match self.input.read_until(b'\n', &mut self.buf) {
            Ok(n) => n,
            // A gzip member cut short: whatever it held is incomplete.
            Err(e) if is_truncation(&e) => {
                self.line_no += 1;
                return Ok(Next::End(Some(format!("compressed data ends early ({e})"))));
            }
            Err(e) => return Err(TraceError::io(&self.path, e)),
        };
        if read == 0 {
            return Ok(Next::End(None));
        }
        self.line_no += 1;
        let complete = self.buf.last() == Some(&b'\n');
        if let Some(f) = parse_frame(&mut self.buf) {
            return Ok(Next::Line(TraceLine::Frame(f)));
        }
        match serde_json::from_slice::<TraceLine>(&self.buf) {
            Ok(line) => Ok(Next::Line(line)),
            Err(e) => {
                if !complete || self.at_eof()? {
                    Ok(Next::End(Some(format!("the last line is torn ({e})"))))
                } else {
                    Err(TraceError::Parse {
                        path: self.path.clone(),
                        line: self.line_no,
                        message: e.to_string(),
                    })
                }
            }
        }
    }

    fn at_eof(&mut self) -> Result<bool, TraceError> {
        match self.input.fill_buf() {
            Ok(b) => Ok(b.is_empty()),
            Err(e) if is_truncation(&e) => Ok(true),
            Err(e) => Err(TraceError::io(&self.path, e)),
        }
    }

    fn format_error(&self, message: String) -> TraceError {
        TraceError::Format {
            path: self.path.clone(),
            line: self.line_no,
            message,
        }
    }
}

/// How the writer starts every frame line (the tag first, as serde writes it).
const FRAME_PREFIX: &[u8] = br#"{"type":"frame","#;

/// A frame line parsed as its [`FrameRecord`] directly: `TraceLine`'s internally tagged
/// form first buffers the whole line into serde's generic `Content` tree, which took most
/// of the reading time. The line's prefix `{"type":"frame",` becomes `{` (the buffer is
/// overwritten in place) and the rest is the record's own fields: the same values. `None`
/// when the line does not start so or does not parse (the buffer then back as it was, for
/// the tagged parse to read and report).
fn parse_frame(buf: &mut [u8]) -> Option<FrameRecord> {
    if !buf.starts_with(FRAME_PREFIX) {
        return None;
    }
    let at = FRAME_PREFIX.len() - 1;
    buf[at] = b'{';
    let f = serde_json::from_slice::<FrameRecord>(&buf[at..]).ok();
    buf[at] = b',';
    f
}

fn is_truncation(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::UnexpectedEof | ErrorKind::InvalidInput | ErrorKind::InvalidData
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame line read through the direct path is the tagged parse's record, and a line
    /// the direct path cannot read is left as it was for the tagged parse.
    #[test]
    fn frame_lines_parse_as_the_tagged_form() {
        let line = br#"{"type":"frame","episode":3,"obs":{"frame":7,"player":0,"own":[{"id":1,"type":"Terran_Vulture","player":0,"x":512,"y":500,"vx":0.1,"vy":-2.5,"angle":1.25,"hp":80,"shields":0,"cooldown":3,"attacking":false,"order":"idle","order_target":null,"order_position":null,"visible":true}],"enemies":[],"score":{"kills":1,"losses":0}},"commands":[{"type":"move","unit":1,"x":516,"y":516}]}
"#;
        let mut buf = line.to_vec();
        let direct = parse_frame(&mut buf).expect("a frame line");
        assert_eq!(buf, line.to_vec());
        let Ok(TraceLine::Frame(tagged)) = serde_json::from_slice::<TraceLine>(line) else {
            panic!("the tagged parse reads a frame");
        };
        assert_eq!(direct, tagged);
        let bad = br#"{"type":"frame","episode":3,"bogus":1}"#;
        let mut buf = bad.to_vec();
        assert!(parse_frame(&mut buf).is_none());
        assert_eq!(buf, bad.to_vec());
        let start = br#"{"type":"episode_start","episode":0,"seed":1}"#;
        assert!(parse_frame(&mut start.to_vec()).is_none());
    }
}
