//! Sharding a long job over a cluster's array of processes (a Slurm array, a Kubernetes
//! Indexed Job, `ray job submit`): which work items shard I of N does, the header every
//! part file carries, and the check that a set of parts is one whole job.
//!
//! A work item (an episode, a seed) is seeded from the run seed and its own id alone,
//! never from I or N, so the merged parts are the unsharded job's output whatever the
//! split. Shards take contiguous blocks of item ids, so a part's episodes are in order
//! and the merge concatenates them.
//!
//! A job whose steps need every shard's results of the step before the next (a
//! representation search, DAgger) exchanges them through a shared directory while its
//! shards run concurrently ([`Exchange`]).
//!
//! This module is the format and the bookkeeping only: the commands that play the items
//! and merge what they produced are the stages' (`bench`, `run::record`, `rl`) and the
//! command line's.

mod exchange;
mod part;
mod spec;

pub use exchange::{DEFAULT_TIMEOUT_SECONDS, Exchange, StepPart, write_atomic};
pub use part::{
    PART_FORMAT, PART_VERSION, PartHeader, bytes_hash, config_hash, files_hash, order_parts,
};
pub use spec::{Shard, ShardSpec};

use std::path::PathBuf;

/// Errors of shard specs and part sets; each names the spec, variable or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    #[error("--shard `{spec}`: {message}")]
    Spec { spec: String, message: String },
    #[error("--shard env: {0}")]
    Env(String),
    #[error("{}: not a part file: {message}", path.display())]
    NotAPart { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Foreign { path: PathBuf, message: String },
    #[error("{0}")]
    Incomplete(String),
    /// Stopped (Ctrl-C) at a step: what the shard did and what a rerun does.
    #[error("{0}")]
    Stopped(String),
}
