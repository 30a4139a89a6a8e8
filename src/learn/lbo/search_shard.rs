//! The representation search as the shards of one job: every shard runs the same search
//! (the same seed draws the same candidates everywhere), scores only its block of each
//! outer step's candidates (by candidate id) and gathers the other shards' scores of
//! that step through a shared directory ([`crate::shard::Exchange`]) before choosing the
//! step's best. Scoring depends on the candidate and the folds alone, so every shard
//! ends with the search one process makes, bit for bit (the time fields aside).

use super::observed::Observed;
use super::search::{Candidate, Evaluated, SearchConfig, SearchError};
use crate::shard::{Exchange, ShardError};
use std::ops::Range;

/// The `command` of a search step's part header.
pub const COMMAND: &str = "search";

/// One shard of a sharded search.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchShards {
    pub exchange: Exchange,
    /// The job's name in the parts' file names (`train`, `dagger-0`): the searches of one
    /// directory must be named apart.
    pub job: String,
}

impl SearchShards {
    /// The scores of every candidate of the outer step that starts at candidate `base`:
    /// this shard's block from `evaluate` (given positions in `batch`), the others' from
    /// their parts, in candidate order.
    pub(super) fn step(
        &self,
        cfg: &SearchConfig,
        data: &Observed,
        rows: usize,
        batch: &[Candidate],
        base: usize,
        evaluate: impl FnOnce(Range<usize>) -> Result<Vec<Evaluated>, SearchError>,
    ) -> Result<Vec<Evaluated>, SearchError> {
        // What the scores depend on besides the candidates (checked one by one below).
        let config = serde_json::json!({
            "job": self.job,
            "learner": cfg.learner,
            "kind": cfg.kind,
            "iterations": cfg.iterations,
            "folds": cfg.folds,
            "seed": cfg.seed,
            "max_rows": cfg.max_rows,
            "penalty": cfg.penalty,
            "inner": cfg.inner,
            "shields": cfg.shields,
            "decision_rows": cfg.decision_rows,
            "attack_decisions": cfg.attack_decisions,
            "start_calculi": cfg.start_calculi,
            "samples": data.samples.len(),
            "episodes": data.episodes,
            "rows": rows,
        });
        let step = format!("{}-step-{base:06}", self.job);
        let done = self.exchange.step(
            COMMAND,
            &config,
            &step,
            batch.len() as u32,
            |r: Range<u32>| evaluate(r.start as usize..r.end as usize),
        )?;
        for (i, (e, c)) in done.iter().zip(batch).enumerate() {
            if e.iteration != base + i || e.candidate != *c {
                return Err(ShardError::Incomplete(format!(
                    "step {step}: candidate {} of the parts is not this shard's (the shards' searches differ: same traces and options on every shard?)",
                    base + i
                ))
                .into());
            }
        }
        Ok(done)
    }
}
