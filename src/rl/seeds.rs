//! Several training seeds in one job: one learner per seed, each with its own policy,
//! curve and checkpoints, and their final greedy scores side by side with the spread.
//! The seeds are the job's work items, so `--shard I/N` trains a block of them and
//! `qsrmicro merge` makes the same summary from the parts.

use super::{RlOptions, RlSummary, train};
use crate::run::report::mean_sd;
use crate::shard::{PartHeader, Shard, ShardError, order_parts};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The `command` of a multi-seed training's part header.
pub const COMMAND: &str = "rl";

/// The placeholder in `--out` that each seed's policy path replaces with its seed.
pub const SEED_PLACEHOLDER: &str = "{seed}";

/// One seed's run, as the summary and the parts hold it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRun {
    pub seed: u64,
    /// The policy file written.
    pub out: PathBuf,
    pub episodes: u32,
    pub seconds: f64,
    /// The expert's and the model's mean score on the evaluation episodes.
    pub expert: f64,
    pub model: f64,
    /// The greedy policy's mean score on the evaluation episodes at the end.
    pub final_eval: Option<f64>,
}

/// A part of a multi-seed training: its block of seeds' runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedsPart {
    pub part: PartHeader,
    pub runs: Vec<SeedRun>,
}

/// Seed `seed`'s policy path: `out` with [`SEED_PLACEHOLDER`] replaced.
pub fn seed_out(out: &Path, seed: u64) -> PathBuf {
    PathBuf::from(
        out.to_string_lossy()
            .replace(SEED_PLACEHOLDER, &seed.to_string()),
    )
}

/// What a multi-seed job's result depends on, for its parts' header: the options that
/// decide what is learned (seed aside), the episode count and the seeds.
fn config(o: &RlOptions, seeds: &[u64]) -> serde_json::Value {
    let mut v = serde_json::to_value(o).unwrap_or_default();
    if let Some(m) = v.as_object_mut() {
        m.remove("seed");
        m.remove("checkpoint_every");
        m.insert("seeds".into(), serde_json::json!(seeds));
    }
    v
}

/// Trains `o` once per seed of `seeds[items]` (seeds in parallel; each run is the same
/// as `qsrmicro rl --seed S` alone), each writing to `o.out` with `{seed}` replaced.
/// `progress` gets each seed's curve after every episode. Runs that `stop` interrupted
/// are reported as such and can be resumed from their checkpoints.
pub fn train_seeds(
    o: &RlOptions,
    seeds: &[u64],
    items: std::ops::Range<usize>,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64, &[super::CurveRow]) + Sync),
) -> anyhow::Result<Vec<(SeedRun, bool)>> {
    if seeds.len() > 1 && !o.out.to_string_lossy().contains(SEED_PLACEHOLDER) {
        anyhow::bail!(
            "--out {}: several seeds need `{SEED_PLACEHOLDER}` in the policy path, one file each",
            o.out.display()
        );
    }
    seeds[items]
        .par_iter()
        .map(|&seed| {
            let mut one = o.clone();
            one.seed = seed;
            one.out = seed_out(&o.out, seed);
            let s: RlSummary = train(&one, stop, &mut |rows| progress(seed, rows))?;
            Ok((
                SeedRun {
                    seed,
                    out: one.out,
                    episodes: s.episodes,
                    seconds: s.seconds,
                    expert: s.levels.expert,
                    model: s.levels.model,
                    final_eval: s.final_eval,
                },
                s.interrupted,
            ))
        })
        .collect()
}

/// Shard `shard`'s part of training `o` over `seeds`; `None` when `stop` interrupted a
/// run (a part is written whole or not at all).
pub fn train_part(
    o: &RlOptions,
    seeds: &[u64],
    shard: Shard,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64, &[super::CurveRow]) + Sync),
) -> anyhow::Result<Option<SeedsPart>> {
    let part = PartHeader::new(COMMAND, config(o, seeds), shard, seeds.len() as u32);
    let items = part.items[0] as usize..part.items[1] as usize;
    let runs = train_seeds(o, seeds, items, stop, progress)?;
    if runs.iter().any(|(_, interrupted)| *interrupted) {
        return Ok(None);
    }
    Ok(Some(SeedsPart {
        part,
        runs: runs.into_iter().map(|(r, _)| r).collect(),
    }))
}

/// The runs of every seed from every shard's part, in seed order; the error names a
/// missing, doubled or foreign part.
pub fn merge(parts: Vec<(PathBuf, SeedsPart)>) -> Result<Vec<SeedRun>, ShardError> {
    let heads = parts
        .iter()
        .map(|(p, s)| (p.clone(), s.part.clone()))
        .collect();
    let order = order_parts(heads)?;
    let mut runs = Vec::new();
    for (path, h) in order {
        let Some((_, part)) = parts.iter().find(|(_, s)| s.part.shard == h.shard) else {
            continue;
        };
        let [start, end] = h.items;
        if part.runs.len() != (end - start) as usize {
            return Err(ShardError::Foreign {
                path,
                message: format!(
                    "holds {} runs; seeds {start}..{end} of the job are {}",
                    part.runs.len(),
                    end - start
                ),
            });
        }
        runs.extend(part.runs.iter().cloned());
    }
    Ok(runs)
}

/// The summary table: each seed's final greedy score against the model and the expert,
/// then their mean ± standard deviation over the seeds.
pub fn format_summary(runs: &[SeedRun], eval_episodes: u32, eval_seed: u64) -> String {
    let mut out = format!(
        "seed     episodes   seconds   expert    model   greedy policy   (evaluation: {eval_episodes} episodes, seed {eval_seed})\n"
    );
    for r in runs {
        out.push_str(&format!(
            "{:<8} {:>8} {:>9.0} {:>8.2} {:>8.2} {:>15}   {}\n",
            r.seed,
            r.episodes,
            r.seconds,
            r.expert,
            r.model,
            r.final_eval.map_or("-".into(), |e| format!("{e:.2}")),
            r.out.display()
        ));
    }
    let finals: Vec<f64> = runs.iter().filter_map(|r| r.final_eval).collect();
    if !finals.is_empty() {
        let (m, sd) = mean_sd(&finals);
        let model = runs.first().map_or(0.0, |r| r.model);
        out.push_str(&format!(
            "greedy policy over {} seeds: {m:.2} ± {sd:.2} ({:.1} % of the model)\n",
            finals.len(),
            if model > 0.0 { 100.0 * m / model } else { 0.0 }
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_seed_gets_its_own_policy_path() {
        assert_eq!(
            seed_out(Path::new("models/kiting-rl-{seed}.json.gz"), 3),
            PathBuf::from("models/kiting-rl-3.json.gz")
        );
        let o = RlOptions {
            out: "one.json.gz".into(),
            ..RlOptions::default()
        };
        let err = train_seeds(&o, &[1, 2], 0..2, &AtomicBool::new(false), &|_, _| {})
            .unwrap_err()
            .to_string();
        assert!(err.contains("{seed}"), "{err}");
    }

    #[test]
    fn the_summary_gives_every_seed_and_the_spread() {
        let run = |seed, e| SeedRun {
            seed,
            out: format!("p-{seed}.json.gz").into(),
            episodes: 100,
            seconds: 10.0,
            expert: 50.0,
            model: 40.0,
            final_eval: Some(e),
        };
        let t = format_summary(&[run(1, 38.0), run(2, 42.0)], 20, 1001);
        assert!(
            t.contains("p-1.json.gz") && t.contains("p-2.json.gz"),
            "{t}"
        );
        assert!(
            t.contains("over 2 seeds: 40.00 ± 2.83 (100.0 % of the model)"),
            "{t}"
        );
    }
}
