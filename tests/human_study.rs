//! `qsrmicro human-study` end to end on a tiny configuration: two synthetic subjects and
//! one person's trace (a browser-client trace: source `human`, `<player>_<map>.trace.gz`)
//! on kiting. The page and its CSV files hold a row per subject and model, the person is
//! labelled real, and the same seed writes the same page.

#[path = "common/cli.rs"]
mod cli;

use flate2::Compression;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qsrmicro_human_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A trace as the browser client writes it for player `player`: recorded here, then its
/// header made a person's (source `human`, agent `human:PLAYER`).
fn person_trace(dir: &Path, player: &str, episodes: u32) {
    let rec = dir.join("recorded.trace.gz");
    cli::succeed(bin().args([
        "record",
        "--map",
        "maps/kiting.json",
        "--agent",
        "human:novice",
        "--episodes",
        &episodes.to_string(),
        "--seed",
        "77",
        "--out",
        rec.to_str().unwrap(),
    ]));
    let mut text = String::new();
    MultiGzDecoder::new(std::fs::File::open(&rec).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    let (head, rest) = text.split_once('\n').unwrap();
    let mut h: serde_json::Value = serde_json::from_str(head).unwrap();
    h["source"] = "human".into();
    h["agent"] = format!("human:{player}").into();
    let people = dir.join("people");
    std::fs::create_dir_all(&people).unwrap();
    let out = std::fs::File::create(people.join(format!("{player}_kiting.trace.gz"))).unwrap();
    let mut gz = GzEncoder::new(out, Compression::fast());
    writeln!(gz, "{h}").unwrap();
    gz.write_all(rest.as_bytes()).unwrap();
    gz.finish().unwrap();
    std::fs::remove_file(rec).unwrap();
}

fn study(dir: &Path) -> (String, String, String) {
    let out = dir.join("out");
    cli::succeed(bin().args([
        "human-study",
        "--map",
        "maps/kiting.json",
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "5",
        "--subjects",
        "human:novice,human:skilled",
        "--episodes",
        "4",
        "--practice",
        "2",
        "--bench-episodes",
        "3",
        "--search-iterations",
        "1",
        "--human-traces",
        dir.join("people").to_str().unwrap(),
    ]));
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    assert!(out.join("plots/human-study-kiting.svg").exists());
    (
        read("human-study.md"),
        read("human-study-curves.csv"),
        read("human-study-scores.csv"),
    )
}

#[test]
fn the_study_tables_each_subject_and_model_and_labels_the_person_real() {
    let dir = scratch("study");
    person_trace(&dir, "alice", 3);
    let (page, curves, scores) = study(&dir);

    // Learning curves: one row per episode per subject, the person's marked real.
    let rows: Vec<&str> = curves.lines().skip(1).collect();
    let count = |subject: &str, kind: &str| {
        rows.iter()
            .filter(|r| r.starts_with(&format!("kiting,{subject},{kind},")))
            .count()
    };
    assert_eq!(count("novice", "synthetic"), 4, "{curves}");
    assert_eq!(count("skilled", "synthetic"), 4, "{curves}");
    assert_eq!(count("alice (person)", "real"), 3, "{curves}");
    assert_eq!(rows.len(), 11, "{curves}");

    // Every subject, the expert, builtin and the five models have a score row.
    let labels: Vec<&str> = scores
        .lines()
        .skip(1)
        .map(|r| r.split(',').nth(1).unwrap())
        .collect();
    for want in [
        "novice",
        "skilled",
        "alice (person)",
        "expert",
        "builtin",
        "learned from novice",
        "learned from skilled",
        "learned from alice (person)",
        "learned from all",
        "learned from all without the first 2",
    ] {
        assert!(labels.contains(&want), "no `{want}` row: {scores}");
    }
    assert_eq!(labels.len(), 10, "{scores}");
    // Models were benchmarked on the 3 held-out episodes.
    for r in scores.lines().filter(|r| r.contains("learned from")) {
        assert_eq!(r.split(',').nth(3), Some("3"), "{r}");
    }

    // The page: the person is real, the demonstrators synthetic, next to the thesis.
    assert!(page.contains("| alice (person)"), "{page}");
    let alice = page
        .lines()
        .find(|l| l.starts_with("| alice (person)"))
        .unwrap();
    assert!(alice.contains("| real |"), "{alice}");
    for s in ["novice", "skilled"] {
        let line = page
            .lines()
            .find(|l| l.starts_with(&format!("| {s}")))
            .unwrap();
        assert!(line.contains("| synthetic |"), "{line}");
    }
    for row in [
        "| best person |",
        "| learned from the best |",
        "| people on average |",
        "| learned from all |",
        "| learned from all without the first 2 |",
        "| expert |",
    ] {
        assert!(page.contains(row), "no `{row}` row: {page}");
    }
    assert!(
        page.contains("22 ± 1.1") && page.contains("14 ± 4.5"),
        "{page}"
    );
    assert!(page.contains("plots/human-study-kiting.svg"), "{page}");
    // The models label actions in the enemy frame unless told otherwise.
    let model: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/kiting-from-all.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(model["actions"]["spec"]["frame"], "enemy");
    assert!(page.contains("action labels in the enemy frame"), "{page}");

    // The same seed: the same page and files.
    let again = study(&dir);
    assert_eq!(again, (page, curves, scores));
    let _ = std::fs::remove_dir_all(&dir);
}
