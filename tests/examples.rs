//! The examples a user copies, kept true: `examples/my_agent.rs` (compiled here as a
//! module, its benchmark run on a few episodes) and `examples/python_bot/bot.py` (played
//! against `qsrmicro serve` over loopback).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/server.rs"]
mod server;
use server::Server;

#[path = "../examples/my_agent.rs"]
#[allow(dead_code)]
mod my_agent;

fn root(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn the_rust_example_agent_is_benchmarked_next_to_the_shipped_ones() {
    let map = root("maps/dragoons_vs_hydralisks.json");
    let report = my_agent::run(map.to_str().unwrap(), 20).expect("benchmark");
    let names: Vec<&str> = report.results.iter().map(|r| r.agent.as_str()).collect();
    assert_eq!(names, ["builtin", "expert", "hit-and-run"]);
    for r in &report.results {
        assert_eq!(r.episodes, 20, "{}", r.agent);
        assert!(r.frames_mean > 0.0, "{}", r.agent);
    }
    // The expert wins every fight; plain hit and run wins some (40 % over the 100
    // episodes of the example's default).
    assert_eq!(report.results[1].win_rate, 1.0, "{:?}", report.results[1]);
    assert!(
        report.results[2].win_rate >= 0.15,
        "{:?}",
        report.results[2]
    );
    let table = qsrmicro::bench::format_report(&report);
    assert!(table.contains("hit-and-run"), "{table}");
}

#[test]
fn the_python_example_bot_plays_its_episodes_against_serve() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("skipped: no python3 on this machine");
        return;
    }
    let map = root("maps/kiting.json");
    let server = Server::start(&[
        "--episodes",
        "3",
        "--seed",
        "1",
        "--json",
        "--map",
        map.to_str().unwrap(),
    ]);
    let bot = Command::new("python3")
        .arg(root("examples/python_bot/bot.py"))
        .args([server.addr.as_str(), "3"])
        .output()
        .expect("run the python bot");
    let served = server.finish();
    assert!(
        bot.status.success(),
        "{}",
        String::from_utf8_lossy(&bot.stderr)
    );

    // The bot's own lines: one per episode, each a finished episode.
    let lines: Vec<Value> = String::from_utf8(bot.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    for l in &lines {
        assert!(l["frames"].as_u64().unwrap() > 0, "{l}");
        assert_eq!(l["losses"], 1, "{l}"); // kiting ends when the Vulture dies
    }
    // The server's report: the same three episodes, no protocol trouble, some kills.
    let r = &served["results"][0];
    assert_eq!(r["agent"], "python-nearest");
    assert_eq!(r["episodes"], 3);
    assert!(r["score_mean"].as_f64().unwrap() >= 1.0, "{served}");
    for field in ["late_frames", "disconnected_episodes", "bad_lines"] {
        assert_eq!(served[field], 0, "{field}: {served}");
    }
    let kills: u64 = lines.iter().map(|l| l["kills"].as_u64().unwrap()).sum();
    assert_eq!(kills as f64, r["score_mean"].as_f64().unwrap() * 3.0);
}
