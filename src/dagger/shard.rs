//! DAgger as the shards of one job: every shard runs the same iterations; an iteration's
//! rollouts are split by episode id, each shard recording its block into a part trace in
//! the shared directory, and every shard joins all the parts into the iteration's trace
//! (the file one process records, `trace::concat_parts`) before the refit, so every shard
//! refits the same model. The representation searches (iteration 0's, a research run's)
//! are sharded per outer step ([`crate::learn::lbo::search::SearchShards`]), and each
//! iterate's common selection episodes as a benchmark
//! ([`crate::bench::part::run_exchanged`]).

use super::record::{
    DaggerRecordOptions, DaggerRecorded, record_into, recorded, scenario_and_header,
};
use crate::shard::{Exchange, PartHeader, ShardError, config_hash, order_parts};
use crate::trace::{TraceReader, TraceWriter, concat_parts};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// An episode's score and (labeller's, all) unit-decisions: a rollout step's result.
type Played = (f64, (u64, u64));

/// The `command` of a DAgger rollout's part header.
pub const COMMAND: &str = "dagger-record";

/// Records `opts`' episodes as shard `x.shard` of step `step` (shard I records its block
/// into `DIR/STEP.shard-I-of-N.trace.gz`, a rerun keeps a finished part) and joins every
/// shard's part into `opts.out`; what one process recording them all returns. `played`
/// says what the actor plays (its model's contents, not its path, which differs between
/// the shards' machines). Stopped (`stop`: Ctrl-C) before every shard's part is there,
/// it returns the episodes it recorded, fewer than `opts.episodes`, as an interrupted
/// one-process recording does, and writes no trace; a finished part stays for a rerun.
pub fn record_dagger_sharded(
    opts: &DaggerRecordOptions,
    x: &Exchange,
    step: &str,
    played: serde_json::Value,
    stop: &AtomicBool,
) -> anyhow::Result<DaggerRecorded> {
    let (s, header, keep) = scenario_and_header(opts)?;
    let config = serde_json::json!({
        "map": s.name(),
        "scenario": config_hash(&serde_json::to_value(s.file())?),
        "actor": played,
        "labeller": opts.labeller,
        "episodes": opts.episodes,
        "seed": opts.seed,
        "beta": opts.mixing.beta,
        "beta_per": format!("{:?}", opts.mixing.per),
    });
    let ext = "trace.gz";
    // The step's results are each episode's score and decisions; the episodes themselves
    // go to the part trace, renamed into place before the step's part is written.
    // Interrupted while recording its block: the episodes it finished (no part written).
    let mut partial: Option<Vec<Played>> = None;
    let played: anyhow::Result<Vec<Played>> =
        x.step_or_stop(COMMAND, &config, step, opts.episodes, stop, |block| {
            let own = x.part_path(step, x.shard.index, ext);
            let mut h = header.clone();
            h.part = Some(Box::new(PartHeader::new(
                COMMAND,
                config.clone(),
                x.shard,
                opts.episodes,
            )));
            let mut tmp = own.as_os_str().to_owned();
            tmp.push(".tmp");
            let tmp = PathBuf::from(tmp);
            std::fs::create_dir_all(&x.dir)
                .map_err(|e| anyhow::anyhow!("{}: {e}", x.dir.display()))?;
            let mut w = TraceWriter::create_from(&tmp, &h, block.start, true)?;
            let got = record_into(opts, &s, &mut w, block.len() as u32, stop)?;
            if got.len() < block.len() {
                drop(w);
                let _ = std::fs::remove_file(&tmp);
                partial = Some(got);
                return Err(ShardError::Stopped(format!(
                    "step {step}: interrupted after {} of this shard's {} episodes; no part written, a rerun of shard {}/{} records them",
                    partial.as_ref().map_or(0, |p| p.len()),
                    block.len(),
                    x.shard.index,
                    x.shard.count
                ))
                .into());
            }
            w.sync()?;
            drop(w);
            std::fs::rename(&tmp, &own).map_err(|e| anyhow::anyhow!("{}: {e}", own.display()))?;
            Ok(got)
        });
    // Stopped (Ctrl-C): as one process's recording, a short one, which DAgger does not
    // train on; the parts finished stay for a rerun.
    let played = match played {
        Err(e) if matches!(e.downcast_ref(), Some(ShardError::Stopped(_))) => {
            eprintln!("{e}");
            return Ok(recorded(&partial.unwrap_or_default()));
        }
        other => other?,
    };
    drop(keep);
    let mut heads = Vec::new();
    for k in 1..=x.shard.count {
        let p = x.part_path(step, k, ext);
        let part = TraceReader::open(&p)?
            .header()
            .part
            .clone()
            .ok_or_else(|| anyhow::anyhow!("{}: a whole trace, not a part of one", p.display()))?;
        if part.config_hash != config_hash(&config) {
            return Err(ShardError::Foreign {
                path: p,
                message: format!(
                    "a part of another job (configuration hash {}, this shard's {}): give every job its own --shard-dir",
                    part.config_hash,
                    config_hash(&config)
                ),
            }
            .into());
        }
        heads.push((p, *part));
    }
    let parts: Vec<(PathBuf, [u32; 2])> = order_parts(heads)?
        .into_iter()
        .map(|(p, h)| (p, h.items))
        .collect();
    if let Some(dir) = opts.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    }
    concat_parts(&opts.out, &header, &parts)?;
    Ok(recorded(&played))
}
