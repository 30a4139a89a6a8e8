//! `qsrmicro serve` (and `qsrmicro ui`) at the edges: a `start` message over `--max-line`,
//! a port already taken, a bot that reports an `error` mid-episode and goes on, and the
//! score a disconnected episode keeps in the trace.

#[path = "common/raw.rs"]
mod raw;
#[path = "common/server.rs"]
mod server;
use raw::Raw;

use qsrmicro::agents::by_name;
use qsrmicro::game::EpisodeInfo;
use qsrmicro::net::convert::observation_of;
use qsrmicro::protocol::{Commands, Message, decode_line};
use server::Server;
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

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
    let start = c.recv().unwrap();
    assert_eq!(start["type"], "start");
    // The expert plays the Vulture, so that the episode dropped has kills to keep.
    let Ok(Message::Start(start)) = decode_line(1, start.to_string().as_bytes()) else {
        panic!("not a start message")
    };
    let map_info = Arc::new(start.map.clone());
    let mut expert = by_name("expert").unwrap();
    expert.start_episode(&EpisodeInfo {
        map: &map_info,
        player: start.self_player,
        seed: start.seed.unwrap(),
        index: 0,
    });
    let (mut last, mut kills) = (0, 0);
    // Two frames past the first kill (so the drop is not on the frame of a kill).
    let mut after_kill = 0;
    while after_kill < 2 {
        let m = c.recv().unwrap();
        assert_eq!(
            m["type"], "frame",
            "the server answered the bot's error: {m}"
        );
        last = m["frame"].as_u64().unwrap();
        assert!(last < 5000, "the expert killed nothing in 5000 frames");
        kills = m["score"]["kills"].as_u64().unwrap();
        if kills > 0 {
            after_kill += 1;
        }
        if last == 10 {
            c.send(r#"{"type":"error","message":"the bot's own trouble"}"#);
        }
        let Ok(Message::Frame(f)) = decode_line(2, m.to_string().as_bytes()) else {
            panic!("not a frame message: {m}")
        };
        let mut commands = Vec::new();
        expert.act(
            &observation_of(f, start.self_player, &map_info),
            &mut commands,
        );
        c.send_message(Message::Commands(Commands {
            frame: last as u32,
            commands,
        }));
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
    // The map scores kills: the dropped episode keeps the kills it had when the bot left
    // (the frame it answered last may have been stepped before the server saw the drop).
    assert!(kills >= 1);
    assert_eq!(end.score_value, end.score[0].kills as f64);
    assert!(
        end.score[0].kills as u64 >= kills && end.score[0].kills as u64 <= kills + 1,
        "kills {} in the trace, {kills} seen",
        end.score[0].kills
    );
    assert!(
        end.frames as u64 >= last && end.frames as u64 <= last + 2,
        "{} frames, the last seen {last}",
        end.frames
    );
}
