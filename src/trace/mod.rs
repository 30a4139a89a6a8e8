//! Learning traces: what an observed player saw each frame and what it did, as JSON
//! lines (optionally gzip), written and flushed one whole episode at a time.
//!
//! The thesis's learning trace is LT = (t, state, action); here the state is the raw
//! [`Observation`](crate::game::Observation) and the action the raw commands, so any
//! QSR representation can be computed from a trace later, by the learner's search.
//!
//! This module is the file format only: playing the episodes that fill a trace is the
//! runner's (`run::record`, and DAgger's rollouts in `dagger`).

mod format;
mod naming;
mod parts;
mod reader;
mod writer;

pub use format::{
    EpisodeEnd, EpisodeTrace, FrameRecord, LABELS_COMMANDS, TRACE_FORMAT, TRACE_VERSION,
    TraceHeader, TraceLine, TraceSource,
};
pub use naming::{file_safe, player_trace_path, tagged_player_trace_path};
pub use parts::{Merged, concat_parts};
pub use reader::{Dropped, Trace, TraceReader, read_trace};
pub use writer::TraceWriter;

use std::path::{Path, PathBuf};

/// Errors reading or writing a trace; each names the file, and the line where it applies.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}: not a trace line: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: u64,
        message: String,
    },
    #[error("{}:{line}: {message}", path.display())]
    Format {
        path: PathBuf,
        line: u64,
        message: String,
    },
    #[error("{}: cannot append: {message}", path.display())]
    Mismatch { path: PathBuf, message: String },
    #[error("{}: cannot encode a trace line: {message}", path.display())]
    Encode { path: PathBuf, message: String },
}

impl TraceError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        TraceError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
