//! The header of a part file and the check that a set of parts is one whole job.

use super::{Shard, ShardError};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The `format` field of every part header.
pub const PART_FORMAT: &str = "qsrmicro-part";
/// The part header version this build writes and reads.
pub const PART_VERSION: u32 = 1;

/// What every part file says about itself: the job it belongs to (its command, its
/// configuration and that configuration's hash, the qsrmicro version) and which shard
/// of it, over which items, it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartHeader {
    pub format: String,
    pub version: u32,
    /// Version of the qsrmicro that wrote the part.
    pub qsrmicro: String,
    /// The sharded command (`bench`, `record`, `rl`).
    pub command: String,
    /// The job's configuration: every option that changes its output.
    pub config: serde_json::Value,
    /// [`config_hash`] of `config`, 16 hex digits.
    pub config_hash: String,
    /// This part's shard, 1..=`shards`.
    pub shard: u32,
    pub shards: u32,
    /// The ids of the work items this part holds, `[start, end)`.
    pub items: [u32; 2],
    /// Work items of the whole job.
    pub total: u32,
}

/// FNV-1a (64 bits) of the configuration's JSON text: the same options give the same
/// hash on every machine and build.
pub fn config_hash(config: &serde_json::Value) -> String {
    bytes_hash(config.to_string().as_bytes())
}

/// FNV-1a (64 bits) of `bytes`, 16 hex digits: what a configuration says about a file it
/// names (a model, a policy), so that parts made from other bytes at the same path are
/// refused.
pub fn bytes_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The [`bytes_hash`] of each file of `paths` by its path; a file that cannot be read
/// hashes to the error's words (the job itself then fails on it, naming it).
pub fn files_hash(
    paths: impl IntoIterator<Item = std::path::PathBuf>,
) -> std::collections::BTreeMap<String, String> {
    paths
        .into_iter()
        .map(|p| {
            let h =
                std::fs::read(&p).map_or_else(|e| format!("unreadable: {e}"), |b| bytes_hash(&b));
            (p.display().to_string(), h)
        })
        .collect()
}

impl PartHeader {
    /// The header of shard `shard`'s part of a `command` job over `total` items.
    pub fn new(command: &str, config: serde_json::Value, shard: Shard, total: u32) -> Self {
        let r = shard.items(total);
        PartHeader {
            format: PART_FORMAT.into(),
            version: PART_VERSION,
            qsrmicro: env!("CARGO_PKG_VERSION").into(),
            command: command.into(),
            config_hash: config_hash(&config),
            config,
            shard: shard.index,
            shards: shard.count,
            items: [r.start, r.end],
            total,
        }
    }

    /// Checks the header's own fields: format, version, hash and item block.
    pub fn check(&self, path: &std::path::Path) -> Result<(), ShardError> {
        let bad = |message: String| ShardError::NotAPart {
            path: path.to_path_buf(),
            message,
        };
        if self.format != PART_FORMAT {
            return Err(bad(format!(
                "field `format` is `{}`, expected `{PART_FORMAT}`",
                self.format
            )));
        }
        if self.version != PART_VERSION {
            return Err(bad(format!(
                "part version {} is not supported (this build reads version {PART_VERSION})",
                self.version
            )));
        }
        if config_hash(&self.config) != self.config_hash {
            return Err(bad(format!(
                "field `config_hash` is {}, but the configuration hashes to {}",
                self.config_hash,
                config_hash(&self.config)
            )));
        }
        let shard = Shard::new(self.shard, self.shards).map_err(bad)?;
        let r = shard.items(self.total);
        if self.items != [r.start, r.end] {
            return Err(bad(format!(
                "field `items` is {:?}; shard {} of {} over {} items holds [{}, {}]",
                self.items, self.shard, self.shards, self.total, r.start, r.end
            )));
        }
        Ok(())
    }
}

/// The first key whose value differs between two configurations, as words.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> String {
    if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
        let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
        keys.sort();
        keys.dedup();
        for k in keys {
            let (x, y) = (a.get(k), b.get(k));
            if x != y {
                let show = |v: Option<&serde_json::Value>| {
                    v.map_or("absent".to_string(), |v| v.to_string())
                };
                return format!("`{k}` is {} there, {} here", show(x), show(y));
            }
        }
    }
    "the configurations differ".into()
}

/// Checks that `parts` are every shard of one job, each once (same command, version,
/// configuration and shard count), and returns them in shard order. The error names the
/// missing shards, the doubled one, or the foreign file and what differs.
pub fn order_parts(
    mut parts: Vec<(PathBuf, PartHeader)>,
) -> Result<Vec<(PathBuf, PartHeader)>, ShardError> {
    let Some((first_path, first)) = parts.first().cloned() else {
        return Err(ShardError::Incomplete("no part files given".into()));
    };
    for (path, h) in &parts {
        h.check(path)?;
        let foreign = |message: String| ShardError::Foreign {
            path: path.clone(),
            message: format!("{message} (compared with {})", first_path.display()),
        };
        if h.command != first.command {
            return Err(foreign(format!(
                "a part of a `{}` job, not of `{}`",
                h.command, first.command
            )));
        }
        if h.qsrmicro != first.qsrmicro {
            return Err(foreign(format!(
                "written by qsrmicro {}, not {}",
                h.qsrmicro, first.qsrmicro
            )));
        }
        if h.config_hash != first.config_hash {
            return Err(foreign(format!(
                "from another configuration (hash {}, not {}): {}",
                h.config_hash,
                first.config_hash,
                first_difference(&first.config, &h.config)
            )));
        }
        if h.shards != first.shards || h.total != first.total {
            return Err(foreign(format!(
                "one of {} shards over {} items, not of {} over {}",
                h.shards, h.total, first.shards, first.total
            )));
        }
    }
    parts.sort_by_key(|p| p.1.shard);
    for w in parts.windows(2) {
        if w[0].1.shard == w[1].1.shard {
            return Err(ShardError::Incomplete(format!(
                "shard {} of {} is given twice: {} and {}",
                w[0].1.shard,
                first.shards,
                w[0].0.display(),
                w[1].0.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=first.shards)
        .filter(|i| !parts.iter().any(|p| p.1.shard == *i))
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(ShardError::Incomplete(format!(
            "the `{}` job has {} shards; missing: shard{} {} (given: {})",
            first.command,
            first.shards,
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            parts
                .iter()
                .map(|p| p.0.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(i: u32, n: u32, seed: u64) -> (PathBuf, PartHeader) {
        let config = serde_json::json!({"map": "kiting", "seed": seed});
        (
            PathBuf::from(format!("p{i}.json")),
            PartHeader::new("bench", config, Shard::new(i, n).unwrap(), 30),
        )
    }

    #[test]
    fn a_whole_set_comes_back_in_shard_order() {
        let got = order_parts(vec![part(3, 3, 7), part(1, 3, 7), part(2, 3, 7)]).unwrap();
        let order: Vec<u32> = got.iter().map(|p| p.1.shard).collect();
        assert_eq!(order, [1, 2, 3]);
        assert_eq!(got[1].1.items, [10, 20]);
    }

    #[test]
    fn missing_doubled_and_foreign_parts_are_named() {
        let e = order_parts(vec![part(1, 3, 7), part(3, 3, 7)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing: shard 2"), "{e}");
        let e = order_parts(vec![part(1, 2, 7), part(1, 2, 7), part(2, 2, 7)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("shard 1 of 2 is given twice"), "{e}");
        let e = order_parts(vec![part(1, 2, 7), part(2, 2, 8)])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p2.json: from another configuration"), "{e}");
        assert!(e.contains("`seed` is 7 there, 8 here"), "{e}");
        let e = order_parts(vec![part(1, 2, 7), part(2, 3, 7)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("one of 3 shards"), "{e}");
        let mut bad = part(2, 2, 7);
        bad.1.config_hash = "0".into();
        let e = order_parts(vec![part(1, 2, 7), bad])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a part file"), "{e}");
    }

    #[test]
    fn the_hash_is_stable() {
        // FNV-1a of the text `null`: the hash must not depend on the build or machine.
        assert_ne!(
            config_hash(&serde_json::json!({"a": 1})),
            config_hash(&serde_json::json!({"a": 2}))
        );
        assert_eq!(config_hash(&serde_json::Value::Null), "5b9bc4ba528108e4");
    }
}
