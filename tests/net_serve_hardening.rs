//! `qsrmicro serve` (and `qsrmicro ui`) at the edges: a `start` message over `--max-line`,
//! a port already taken, a bot that reports an `error` mid-episode and goes on, and the
//! score a disconnected episode keeps in the trace.

#[path = "common/raw.rs"]
mod raw;
#[path = "common/server.rs"]
mod server;
use raw::Raw;

use server::Server;
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_qsrmicro");

fn map(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("maps/{name}.json"))
}

#[test]
fn a_start_message_over_max_line_is_a_clear_server_error() {
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--max-line",
        "1000",
    ]);
    let mut c = Raw::connect(&server.addr);
    c.send(r#"{"type":"hello","protocol":2,"name":"small"}"#);
    // The server cannot send `start`: the bot hears nothing and the server stops, saying why.
    assert!(c.recv().is_none_or(|m| m["type"] != "start"));
    let err = server.fail();
    assert!(
        err.contains("over the maximum line length of 1000 bytes") && err.contains("--max-line"),
        "{err}"
    );
}

#[test]
fn a_port_already_taken_is_named() {
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    for args in [
        vec![
            "serve",
            "--map",
            map("kiting").to_str().unwrap(),
            "--port",
            &port,
        ],
        vec!["ui", "--port", &port],
    ] {
        let out = Command::new(BIN).args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} ran on a taken port");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("cannot listen on 127.0.0.1:{port}")),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_bot_reporting_an_error_mid_episode_plays_on_and_a_dropped_episode_keeps_its_score() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("serve_hardening");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("t.jsonl");
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--json",
        "--record",
        trace.to_str().unwrap(),
    ]);
    let mut c = Raw::connect(&server.addr);
    c.send(r#"{"type":"hello","protocol":2,"name":"chatty"}"#);
    assert_eq!(c.recv().unwrap()["type"], "start");
    let mut last = 0;
    while last < 40 {
        let m = c.recv().unwrap();
        assert_eq!(
            m["type"], "frame",
            "the server answered the bot's error: {m}"
        );
        last = m["frame"].as_u64().unwrap();
        if last == 10 {
            c.send(r#"{"type":"error","message":"the bot's own trouble"}"#);
        }
        c.send(&format!(
            r#"{{"type":"commands","frame":{last},"commands":[]}}"#
        ));
    }
    drop(c);
    let served = server.finish();
    assert_eq!(served["bad_lines"], 0, "a bot's `error` is not a bad line");
    assert_eq!(served["disconnected_episodes"], 1);
    assert_eq!(
        served["results"][0]["episodes"], 0,
        "a dropped episode is not a result"
    );
    let t = qsrmicro::trace::read_trace(&trace).unwrap();
    let end = &t.episodes[0].end;
    assert!(end.disconnected);
    assert_eq!(end.winner, None);
    // The map scores kills: the dropped episode keeps the kills it had.
    assert_eq!(end.score_value, end.score[0].kills as f64);
    assert!(end.frames >= 40 && end.frames <= 42, "{}", end.frames);
}
