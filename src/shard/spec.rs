//! `--shard I/N` and `--shard env`: which shard this process is, and its work items.

use super::ShardError;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Shard `index` of `count`, counted from 1 (as nextest and Playwright count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// A shard, checked: 1 ≤ index ≤ count.
    pub fn new(index: u32, count: u32) -> Result<Self, String> {
        if count == 0 {
            return Err("the shard count N must be at least 1".into());
        }
        if index == 0 || index > count {
            return Err(format!("shard {index} of {count}: I counts from 1 to N"));
        }
        Ok(Shard { index, count })
    }

    /// The ids of the work items of this shard among `total`: a contiguous block, the
    /// blocks of shards 1..=N in order and differing in size by at most one.
    pub fn items(&self, total: u32) -> Range<u32> {
        let at = |i: u32| (i as u64 * total as u64 / self.count as u64) as u32;
        at(self.index - 1)..at(self.index)
    }

    /// `template` with `{I}` and `{N}` replaced by this shard's index and count: one
    /// command line writes every shard's part to its own file.
    pub fn path(&self, template: &Path) -> PathBuf {
        let s = template.to_string_lossy();
        PathBuf::from(
            s.replace("{I}", &self.index.to_string())
                .replace("{N}", &self.count.to_string()),
        )
    }
}

/// A `--shard` argument: `I/N`, or `env` / `env/N` to read I (and N) from the cluster
/// engine's variables (see [`ShardSpec::resolve_with`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardSpec {
    Fixed(Shard),
    Env { count: Option<u32> },
}

impl std::str::FromStr for ShardSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = |m: &str| format!("`{s}`: {m} (expected I/N, env or env/N, e.g. 2/4)");
        let (i, n) = match s.split_once('/') {
            Some((i, n)) => (i, Some(n)),
            None => (s, None),
        };
        let n = n
            .map(|n| n.parse::<u32>().map_err(|_| bad("N is not a number")))
            .transpose()?;
        if i == "env" {
            return Ok(ShardSpec::Env { count: n });
        }
        let i = i.parse::<u32>().map_err(|_| bad("I is not a number"))?;
        let n = n.ok_or_else(|| bad("no shard count"))?;
        Shard::new(i, n).map(ShardSpec::Fixed).map_err(|m| bad(&m))
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardSpec::Fixed(s) => write!(f, "{}/{}", s.index, s.count),
            ShardSpec::Env { count: Some(n) } => write!(f, "env/{n}"),
            ShardSpec::Env { count: None } => write!(f, "env"),
        }
    }
}

impl ShardSpec {
    /// The shard this process is, from the process's environment.
    pub fn resolve(&self) -> Result<Shard, ShardError> {
        self.resolve_with(|k| std::env::var(k).ok())
    }

    /// The shard, reading variables through `var`:
    ///
    /// * Slurm: `SLURM_ARRAY_TASK_ID` is I as the array script numbers it, which must be
    ///   from 1 (`--array=1-N`); N is `SLURM_ARRAY_TASK_COUNT` (or `env/N`).
    /// * Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` counts from 0, so I is it plus 1;
    ///   N (the Job's `completions`) must be given as `env/N`.
    pub fn resolve_with(&self, var: impl Fn(&str) -> Option<String>) -> Result<Shard, ShardError> {
        let count = match self {
            ShardSpec::Fixed(s) => return Ok(*s),
            ShardSpec::Env { count } => *count,
        };
        let num = |k: &str| -> Result<Option<u32>, ShardError> {
            var(k)
                .map(|v| {
                    v.trim()
                        .parse::<u32>()
                        .map_err(|_| ShardError::Env(format!("{k} is `{v}`, not a whole number")))
                })
                .transpose()
        };
        let (index, count, from) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            if id == 0 {
                return Err(ShardError::Env(
                    "SLURM_ARRAY_TASK_ID is 0: shards count from 1, submit the array as --array=1-N".into(),
                ));
            }
            let n = match (num("SLURM_ARRAY_TASK_COUNT")?, count) {
                (Some(a), Some(b)) if a != b => {
                    return Err(ShardError::Env(format!(
                        "SLURM_ARRAY_TASK_COUNT is {a} but --shard says env/{b}"
                    )));
                }
                (a, b) => a.or(b).ok_or_else(|| {
                    ShardError::Env(
                        "SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor env/N gives the count".into(),
                    )
                })?,
            };
            (id, n, "SLURM_ARRAY_TASK_ID")
        } else if let Some(k) = num("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or_else(|| {
                ShardError::Env(
                    "JOB_COMPLETION_INDEX gives no shard count: use --shard env/N with N the Job's completions".into(),
                )
            })?;
            (k + 1, n, "JOB_COMPLETION_INDEX + 1")
        } else {
            return Err(ShardError::Env(
                "neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set".into(),
            ));
        };
        Shard::new(index, count).map_err(|m| ShardError::Env(format!("{from}: {m}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_the_items_once_in_order() {
        for total in [0u32, 1, 5, 30, 31] {
            for n in 1..=7 {
                let mut next = 0;
                for i in 1..=n {
                    let r = Shard::new(i, n).unwrap().items(total);
                    assert_eq!(r.start, next, "total {total}, shard {i}/{n}");
                    assert!(r.len() as u32 <= total / n + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert_eq!(Shard::new(2, 3).unwrap().items(30), 10..20);
    }

    #[test]
    fn specs_parse_and_refuse() {
        assert_eq!(
            "2/3".parse::<ShardSpec>(),
            Ok(ShardSpec::Fixed(Shard { index: 2, count: 3 }))
        );
        assert_eq!(
            "env".parse::<ShardSpec>(),
            Ok(ShardSpec::Env { count: None })
        );
        assert_eq!(
            "env/4".parse::<ShardSpec>(),
            Ok(ShardSpec::Env { count: Some(4) })
        );
        for bad in ["0/3", "4/3", "3", "a/3", "1/x", "1/0"] {
            assert!(bad.parse::<ShardSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn env_reads_slurm_from_one_and_kubernetes_from_zero() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|p| p.0 == k).map(|p| p.1.to_string())
        };
        let any = ShardSpec::Env { count: None };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            any.resolve_with(slurm).unwrap(),
            Shard { index: 3, count: 4 }
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "0")]);
        let four = ShardSpec::Env { count: Some(4) };
        assert_eq!(
            four.resolve_with(k8s).unwrap(),
            Shard { index: 1, count: 4 }
        );
        let e = any.resolve_with(k8s).unwrap_err().to_string();
        assert!(e.contains("env/N"), "{e}");
        let zero = env(&[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        let e = any.resolve_with(zero).unwrap_err().to_string();
        assert!(e.contains("--array=1-N"), "{e}");
        let e = any.resolve_with(env(&[])).unwrap_err().to_string();
        assert!(e.contains("neither"), "{e}");
        let past = env(&[("JOB_COMPLETION_INDEX", "4")]);
        assert!(four.resolve_with(past).is_err());
    }

    #[test]
    fn part_paths_name_the_shard() {
        let s = Shard::new(2, 4).unwrap();
        assert_eq!(
            s.path(Path::new("parts/bench-{I}-of-{N}.json")),
            PathBuf::from("parts/bench-2-of-4.json")
        );
    }
}
