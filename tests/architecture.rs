//! The layout's promise, checked: dependencies between the stages point one way. `game` is
//! the shared vocabulary at the bottom; the emulator knows nothing of QSRs or learning;
//! the calculi know nothing of the emulator or the learner; agents see only observations;
//! traces are a file format. The test reads the sources and fails on any forbidden arrow
//! (a `crate::MODULE` path in code, comments aside), naming the file and line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The top-level modules of `src/`.
const MODULES: &[&str] = &[
    "game", "sim", "qsr", "protocol", "shard", "learn", "act", "agents", "trace", "run", "dagger",
    "rl", "bench", "study", "net", "ui", "cli",
];

/// For each module, the modules it must not use.
fn forbidden() -> BTreeMap<&'static str, Vec<&'static str>> {
    let all_but = |allowed: &[&str], me: &str| -> Vec<&'static str> {
        MODULES
            .iter()
            .copied()
            .filter(|m| *m != me && !allowed.contains(m))
            .collect()
    };
    BTreeMap::from([
        ("game", all_but(&[], "game")),
        ("sim", all_but(&["game"], "sim")),
        ("qsr", all_but(&["game"], "qsr")),
        ("protocol", all_but(&["game"], "protocol")),
        // A part file's header and the bookkeeping of shards: a format, below every stage
        // that shards its work.
        ("shard", all_but(&[], "shard")),
        (
            "learn",
            all_but(&["game", "qsr", "shard", "trace"], "learn"),
        ),
        ("act", all_but(&["game", "qsr"], "act")),
        (
            "agents",
            all_but(&["game", "qsr", "learn", "act"], "agents"),
        ),
        ("trace", all_but(&["game", "sim", "shard"], "trace")),
        (
            "run",
            all_but(&["game", "sim", "shard", "agents", "trace"], "run"),
        ),
        (
            "dagger",
            all_but(
                &[
                    "game", "sim", "shard", "qsr", "learn", "agents", "trace", "run", "bench",
                ],
                "dagger",
            ),
        ),
        // Reinforcement learning trains through the runner and evaluates through the
        // benchmark; the policy it learns is played by `agents::rl`.
        (
            "rl",
            all_but(
                &[
                    "game", "sim", "shard", "qsr", "learn", "act", "agents", "run", "bench",
                ],
                "rl",
            ),
        ),
        (
            "bench",
            all_but(
                &[
                    "game", "sim", "shard", "qsr", "learn", "act", "agents", "trace", "run",
                ],
                "bench",
            ),
        ),
        // The study drives everything below it; it is not a server.
        ("study", vec!["net", "ui", "cli"]),
        (
            "net",
            all_but(
                &["game", "sim", "protocol", "agents", "trace", "run"],
                "net",
            ),
        ),
        // The browser UI plays through the runner and speaks the protocol; it may reuse
        // the server's conversions, but nothing below it knows of it.
        (
            "ui",
            all_but(
                &["game", "sim", "protocol", "agents", "trace", "run", "net"],
                "ui",
            ),
        ),
        // The command line turns arguments into any stage's options.
        ("cli", vec![]),
    ])
}

/// The line with its `//` comment removed (doc comments included: an intra-doc link is
/// not a dependency). A `//` inside a string literal is rare in this code base and only
/// hides the rest of its line.
fn code_of(line: &str) -> &str {
    match line.find("//") {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The top-level modules a line of code names through `crate::`, including the braced
/// form `crate::{a::X, b}`.
fn crate_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `qsrmicro_crate::`
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
    }
    out
}

/// Every forbidden arrow in `source` (a file of module `module`), as "file:line: module
/// uses other".
fn violations(
    module: &str,
    file: &str,
    source: &str,
    rules: &BTreeMap<&str, Vec<&str>>,
) -> Vec<String> {
    let banned = &rules[module];
    let mut out = Vec::new();
    for (n, line) in source.lines().enumerate() {
        for used in crate_paths(code_of(line)) {
            if banned.contains(&used.as_str()) {
                out.push(format!(
                    "{file}:{}: `{module}` uses `{used}`: {}",
                    n + 1,
                    line.trim()
                ));
            }
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn dependencies_point_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let rules = forbidden();
    let mut found = Vec::new();
    let mut checked = 0;
    for module in MODULES {
        let mut files = Vec::new();
        let dir = src.join(module);
        assert!(dir.is_dir(), "src/{module}/ is missing: update MODULES");
        rust_files(&dir, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let name = f.strip_prefix(&src).unwrap().display().to_string();
            found.extend(violations(module, &format!("src/{name}"), &text, &rules));
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} files read");
    assert!(
        found.is_empty(),
        "forbidden dependencies:\n{}",
        found.join("\n")
    );
}

#[test]
fn every_top_level_module_has_rules() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    let mut want: Vec<&str> = MODULES.to_vec();
    want.sort();
    let mut got = declared.clone();
    got.sort();
    assert_eq!(
        got, want,
        "src/lib.rs's modules and this test's MODULES differ"
    );
}

/// The checker itself: it sees plain, braced and nested paths, ignores comments and
/// allowed arrows.
#[test]
fn the_checker_sees_a_forbidden_use() {
    let rules = forbidden();
    let src = "use crate::game::Command;\n\
               use crate::{game::Rect, learn::lbo};\n\
               // crate::agents in a comment\n\
               let a = crate::agents::by_name(\"x\"); /// crate::net\n";
    let v = violations("sim", "src/sim/x.rs", src, &rules);
    assert_eq!(v.len(), 2, "{v:#?}");
    assert!(
        v[0].starts_with("src/sim/x.rs:2: `sim` uses `learn`"),
        "{}",
        v[0]
    );
    assert!(
        v[1].starts_with("src/sim/x.rs:4: `sim` uses `agents`"),
        "{}",
        v[1]
    );
    assert!(violations("agents", "a.rs", "use crate::learn::lbo;", &rules).is_empty());
}
