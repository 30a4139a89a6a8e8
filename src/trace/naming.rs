//! Trace file names: `DIR/<player>_<map>.trace.gz`, the name the browser client and the
//! replay relay give one player's trace of one map, from names made safe for a file name;
//! `DIR/<player>_<map>.<tag>.trace.gz` for the same play recorded another way (the
//! browser client's DART noise: `alice_kiting.dart-p0.2-t90.trace.gz`), which cannot share
//! a file with the plain play.

use std::path::{Path, PathBuf};

/// `s` as part of a file name: ASCII letters, digits and `-` kept, anything else `_`
/// (`_` for an empty name, so no part of a file name is empty).
pub fn file_safe(s: &str) -> String {
    safe_keeping(s, &['-'])
}

/// `s` with ASCII letters, digits and the characters of `keep` kept, anything else `_`;
/// `_` when empty.
fn safe_keeping(s: &str, keep: &[char]) -> String {
    let c: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || keep.contains(&c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if c.is_empty() { "_".into() } else { c }
}

/// The trace of player `player` on map `map` in `dir`.
pub fn player_trace_path(dir: &Path, player: &str, map: &str) -> PathBuf {
    dir.join(format!("{}_{}.trace.gz", file_safe(player), file_safe(map)))
}

/// The trace of player `player` on map `map` in `dir` recorded as `tag` says
/// (`dart-p0.2-t90`); the tag keeps ASCII letters, digits, `-` and `.`, anything else `_`.
pub fn tagged_player_trace_path(dir: &Path, player: &str, map: &str, tag: &str) -> PathBuf {
    dir.join(format!(
        "{}_{}.{}.trace.gz",
        file_safe(player),
        file_safe(map),
        safe_keeping(tag, &['-', '.'])
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_safe_file_names() {
        assert_eq!(file_safe("Flash (KT)"), "Flash__KT_");
        assert_eq!(file_safe("über-bot"), "_ber-bot");
        assert_eq!(file_safe(""), "_");
        assert_eq!(
            player_trace_path(Path::new("t"), "alice", "fall of the empire"),
            Path::new("t/alice_fall_of_the_empire.trace.gz")
        );
        assert_eq!(
            tagged_player_trace_path(Path::new("t"), "alice", "kiting", "dart-p0.2-t90"),
            Path::new("t/alice_kiting.dart-p0.2-t90.trace.gz")
        );
        assert_eq!(
            tagged_player_trace_path(Path::new("t"), "alice", "kiting", "../x y"),
            Path::new("t/alice_kiting..._x_y.trace.gz"),
            "a tag cannot leave the directory: `/` becomes `_`"
        );
    }
}
