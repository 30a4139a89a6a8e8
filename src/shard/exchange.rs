//! Steps whose next step needs every shard's results (a search's outer step, a DAgger
//! iteration's rollouts): the shards of such a job run concurrently, each writes its part
//! of a step to a directory they share and reads the others' parts of it before going on.
//!
//! Every shard runs the same job; at a step, shard I computes only its block of the
//! step's items (by item id, seeded from the item alone), publishes it as
//! `DIR/STEP.shard-I-of-N.json` (a temporary file renamed into place, so a reader sees a
//! whole part or none) and waits for the other shards' parts of that step. Then every
//! shard holds all the step's results in item order and takes the same next step as one
//! process would. A rerun shard (a Kubernetes pod rerun with the same index) finds its
//! own parts of the steps it finished and reuses them instead of computing them again.

use super::{PartHeader, Shard, ShardError};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A stop flag never set: the waits of jobs that are not stopped between steps.
static NEVER: AtomicBool = AtomicBool::new(false);

/// How long a shard waits for the other shards' parts of a step unless told otherwise
/// (seconds): a cluster engine may start the array's tasks minutes apart.
pub const DEFAULT_TIMEOUT_SECONDS: u64 = 3600;

/// Where and as which shard a job exchanges its steps' parts.
#[derive(Clone, Debug, PartialEq)]
pub struct Exchange {
    /// The directory every shard reads and writes (shared between the nodes).
    pub dir: PathBuf,
    pub shard: Shard,
    /// How long to wait for another shard's part of a step.
    pub timeout: Duration,
}

/// A step's part: the header (the job's configuration, this shard's items), the step's
/// name, and the shard's results of its items in item order.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepPart<T> {
    pub part: PartHeader,
    pub step: String,
    pub results: Vec<T>,
}

impl Exchange {
    /// Shard `k`'s part of step `step` with extension `ext` (`json`, `trace.gz`).
    pub fn part_path(&self, step: &str, k: u32, ext: &str) -> PathBuf {
        self.dir
            .join(format!("{step}.shard-{k}-of-{}.{ext}", self.shard.count))
    }

    /// Waits until every shard's part of `step` exists and returns their paths in shard
    /// order; after [`Exchange::timeout`] the error names the shards still missing.
    pub fn wait(&self, step: &str, ext: &str) -> Result<Vec<PathBuf>, ShardError> {
        self.wait_or_stop(step, ext, &NEVER)
    }

    /// [`Exchange::wait`] that ends when `stop` is set (Ctrl-C) with
    /// [`ShardError::Stopped`]: this shard's part of the step is written, and a rerun
    /// reuses it.
    pub fn wait_or_stop(
        &self,
        step: &str,
        ext: &str,
        stop: &AtomicBool,
    ) -> Result<Vec<PathBuf>, ShardError> {
        let paths: Vec<PathBuf> = (1..=self.shard.count)
            .map(|k| self.part_path(step, k, ext))
            .collect();
        let start = Instant::now();
        let mut pause = Duration::from_millis(20);
        loop {
            let missing: Vec<usize> = (0..paths.len()).filter(|&k| !paths[k].exists()).collect();
            if missing.is_empty() {
                return Ok(paths);
            }
            if stop.load(Ordering::Relaxed) {
                return Err(ShardError::Stopped(format!(
                    "step {step}: interrupted while waiting for shard {} of {}; this shard's part is written in {}, and a rerun of shard {}/{} reuses it",
                    missing[0] + 1,
                    self.shard.count,
                    self.dir.display(),
                    self.shard.index,
                    self.shard.count
                )));
            }
            if start.elapsed() >= self.timeout {
                let names: Vec<String> = missing
                    .iter()
                    .map(|&k| format!("shard {} ({})", k + 1, paths[k].display()))
                    .collect();
                return Err(ShardError::Incomplete(format!(
                    "step {step}: waited {} s for {} of {}; the shards of this job exchange every step and must run at the same time (docs/cluster.md)",
                    self.timeout.as_secs(),
                    names.join(", "),
                    self.shard.count
                )));
            }
            std::thread::sleep(pause.min(self.timeout.saturating_sub(start.elapsed())));
            pause = (pause * 2).min(Duration::from_secs(1));
        }
    }

    /// Every shard's results of `step` (`total` items), in item order: this shard's
    /// block from its part when a part of the same configuration is already there (a
    /// rerun), else from `compute` (given the block's item ids), published; then the
    /// other shards' parts, waited for and checked against `config`.
    pub fn step<T, E>(
        &self,
        command: &str,
        config: &serde_json::Value,
        step: &str,
        total: u32,
        compute: impl FnOnce(Range<u32>) -> Result<Vec<T>, E>,
    ) -> Result<Vec<T>, E>
    where
        T: Serialize + DeserializeOwned,
        E: From<ShardError>,
    {
        self.step_or_stop(command, config, step, total, &NEVER, compute)
    }

    /// [`Exchange::step`] whose wait for the other shards ends when `stop` is set, with
    /// [`ShardError::Stopped`] (see [`Exchange::wait_or_stop`]).
    pub fn step_or_stop<T, E>(
        &self,
        command: &str,
        config: &serde_json::Value,
        step: &str,
        total: u32,
        stop: &AtomicBool,
        compute: impl FnOnce(Range<u32>) -> Result<Vec<T>, E>,
    ) -> Result<Vec<T>, E>
    where
        T: Serialize + DeserializeOwned,
        E: From<ShardError>,
    {
        let header = PartHeader::new(command, config.clone(), self.shard, total);
        let own = self.part_path(step, self.shard.index, "json");
        let reused = std::fs::read(&own)
            .ok()
            .and_then(|b| serde_json::from_slice::<StepPart<T>>(&b).ok())
            .filter(|p| p.part == header && p.step == step);
        if reused.is_none() {
            let [a, b] = header.items;
            let results = compute(a..b)?;
            if results.len() != (b - a) as usize {
                return Err(ShardError::Incomplete(format!(
                    "step {step}: {} results for items {a}..{b}",
                    results.len()
                ))
                .into());
            }
            let part = StepPart {
                part: header.clone(),
                step: step.to_string(),
                results,
            };
            let bytes = serde_json::to_vec(&part).map_err(|e| ShardError::NotAPart {
                path: own.clone(),
                message: e.to_string(),
            })?;
            write_atomic(&own, &bytes)?;
        }
        let mut all = Vec::with_capacity(total as usize);
        for (k, path) in self
            .wait_or_stop(step, "json", stop)?
            .into_iter()
            .enumerate()
        {
            let bad = |message: String| ShardError::NotAPart {
                path: path.clone(),
                message,
            };
            let bytes = std::fs::read(&path).map_err(|e| bad(e.to_string()))?;
            let p: StepPart<T> = serde_json::from_slice(&bytes)
                .map_err(|e| bad(format!("not a part of step {step}: {e}")))?;
            p.part.check(&path)?;
            let want = PartHeader::new(
                command,
                config.clone(),
                Shard::new(k as u32 + 1, self.shard.count).map_err(bad)?,
                total,
            );
            if p.part.config_hash != want.config_hash || p.step != step {
                return Err(ShardError::Foreign {
                    path: path.clone(),
                    message: format!(
                        "a part of another job (configuration hash {}, step {}; this shard's: {}, step {step}): give every job its own --shard-dir",
                        p.part.config_hash, p.step, want.config_hash
                    ),
                }
                .into());
            }
            if p.part != want || p.results.len() != (want.items[1] - want.items[0]) as usize {
                return Err(bad(format!(
                    "holds {} results for items {:?}; shard {} of {} holds items {:?}",
                    p.results.len(),
                    p.part.items,
                    k + 1,
                    self.shard.count,
                    want.items
                ))
                .into());
            }
            all.extend(p.results);
        }
        Ok(all)
    }
}

/// Writes `bytes` to `path` through `path.tmp`, synced and renamed into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ShardError> {
    let io = |e: std::io::Error| ShardError::NotAPart {
        path: path.to_path_buf(),
        message: format!("cannot write: {e}"),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exchange(dir: &Path, i: u32, n: u32) -> Exchange {
        Exchange {
            dir: dir.to_path_buf(),
            shard: Shard::new(i, n).unwrap(),
            timeout: Duration::from_secs(5),
        }
    }

    /// A fresh directory of the system's temporary one.
    fn fresh(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("qsrmicro-exchange-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn concurrent_shards_see_every_result_in_order_and_a_rerun_reuses_its_part() {
        let dir = fresh("rerun");
        let config = serde_json::json!({"seed": 3});
        let handles: Vec<_> = (1..=3)
            .map(|i| {
                let x = exchange(&dir, i, 3);
                let config = config.clone();
                std::thread::spawn(move || {
                    x.step("test", &config, "s0", 7, |r| {
                        Ok::<_, ShardError>(r.map(|k| k * 10).collect())
                    })
                    .unwrap()
                })
            })
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), [0, 10, 20, 30, 40, 50, 60]);
        }
        // A rerun of shard 2 reuses its part: compute is not called.
        let got: Vec<u32> = exchange(&dir, 2, 3)
            .step(
                "test",
                &config,
                "s0",
                7,
                |_| -> Result<Vec<u32>, ShardError> { panic!("recomputed") },
            )
            .unwrap();
        assert_eq!(got, [0, 10, 20, 30, 40, 50, 60]);
        // Another configuration's shard recomputes its own part but finds the others
        // foreign.
        let e = exchange(&dir, 1, 3)
            .step("test", &serde_json::json!({"seed": 4}), "s0", 7, |r| {
                Ok::<_, ShardError>(r.collect::<Vec<u32>>())
            })
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("shard-2-of-3.json: a part of another job"),
            "{e}"
        );
    }

    #[test]
    fn a_stopped_shard_ends_its_wait_with_its_part_written() {
        let dir = fresh("stopped");
        let x = exchange(&dir, 2, 3);
        let stop = AtomicBool::new(true);
        let e = x
            .step_or_stop("test", &serde_json::json!({}), "s0", 3, &stop, |r| {
                Ok::<_, ShardError>(r.collect::<Vec<u32>>())
            })
            .unwrap_err();
        assert!(matches!(e, ShardError::Stopped(_)), "{e}");
        assert!(
            e.to_string().contains("rerun of shard 2/3 reuses it"),
            "{e}"
        );
        assert!(x.part_path("s0", 2, "json").is_file());
    }

    #[test]
    fn a_missing_shard_is_named_after_the_timeout() {
        let dir = fresh("missing");
        let mut x = exchange(&dir, 1, 3);
        x.timeout = Duration::from_millis(50);
        let e = x
            .step("test", &serde_json::json!({}), "s0", 3, |r| {
                Ok::<_, ShardError>(r.collect::<Vec<u32>>())
            })
            .unwrap_err()
            .to_string();
        assert!(e.contains("shard 2 (") && e.contains("shard 3 ("), "{e}");
        assert!(e.contains("must run at the same time"), "{e}");
    }
}
