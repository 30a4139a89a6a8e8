//! `qsrmicro ui`'s `/ws` with a plain WebSocket client: a bot plays an episode through it
//! in lock-step and gets what `bench` and `record` get on the same seed (the recorded
//! trace is `record`'s, frame for frame); a bad message is answered with an `error` and
//! the game goes on; a foreign page's WebSocket is refused; a second client is told the
//! game has a player.

#[path = "common/server.rs"]
mod server;

use futures_util::{SinkExt, StreamExt};
use qsrmicro::agents::by_name;
use qsrmicro::game::EpisodeInfo;
use qsrmicro::net::convert::observation_of;
use qsrmicro::protocol::{Commands, Hello, Message, decode_line, encode_line};
use server::Server;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;
use tokio_tungstenite::tungstenite::{Error as WsError, Message as WsMessage};

const BIN: &str = env!("CARGO_BIN_EXE_qsrmicro");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(m: &Message) -> WsMessage {
    let mut l = encode_line(m);
    l.pop();
    WsMessage::Text(String::from_utf8(l).unwrap().into())
}

fn decode(m: WsMessage) -> Option<Message> {
    match m {
        WsMessage::Text(t) => Some(decode_line(1, t.as_bytes()).expect("a protocol message")),
        _ => None,
    }
}

fn request(
    url: &str,
    origin: Option<&str>,
) -> tokio_tungstenite::tungstenite::handshake::client::Request {
    let mut r = url.into_client_request().unwrap();
    if let Some(o) = origin {
        r.headers_mut()
            .insert("Origin", HeaderValue::from_str(o).unwrap());
    }
    r
}

#[tokio::test(flavor = "current_thread")]
async fn a_bot_plays_through_ws_as_bench_and_record_play() {
    let dir = out_dir("ui_ws");
    let seed = "5";
    let map = "dragoons_vs_hydralisks";
    let srv = Server::start_command(
        "ui",
        &[
            "--seed",
            seed,
            "--record",
            dir.to_str().unwrap(),
            "--player",
            "bot",
        ],
    );
    let url = format!("ws://{}/ws?lockstep=1&map={map}", srv.addr);

    // A page served from elsewhere may not drive the game.
    match tokio_tungstenite::connect_async(request(&url, Some("http://evil.example"))).await {
        Err(WsError::Http(r)) => assert_eq!(r.status(), 403),
        other => panic!("a foreign origin was not refused: {:?}", other.map(|_| ())),
    }

    // This server's own origin plays.
    let origin = format!("http://{}", srv.addr);
    let (mut ws, _) = tokio_tungstenite::connect_async(request(&url, Some(&origin)))
        .await
        .expect("connect");
    ws.send(text(&Message::Hello(Hello::new("expert"))))
        .await
        .unwrap();
    let Some(Message::Start(start)) = decode(ws.next().await.unwrap().unwrap()) else {
        panic!("no start")
    };
    assert!(start.lockstep);
    let map_info = Arc::new(start.map.clone());
    let mut agent = by_name("expert").unwrap();
    agent.start_episode(&EpisodeInfo {
        map: &map_info,
        player: start.self_player,
        seed: start.seed.expect("the emulator sends the agent's seed"),
        index: 0,
    });

    // A second client is told the game has a player, and closed.
    let (mut other, _) = tokio_tungstenite::connect_async(request(&url, None))
        .await
        .unwrap();
    let Some(Message::Error(e)) = decode(other.next().await.unwrap().unwrap()) else {
        panic!("the second client was not told")
    };
    assert!(e.message.contains("already has a player"), "{}", e.message);

    let mut cmds = Vec::new();
    let mut round_trips: Vec<f64> = Vec::new();
    let mut answered_at: Option<Instant> = None;
    let mut errors = Vec::new();
    let end = loop {
        let m = ws
            .next()
            .await
            .expect("the server closed mid-episode")
            .unwrap();
        match decode(m) {
            Some(Message::Frame(f)) => {
                if let Some(t) = answered_at.take() {
                    round_trips.push(t.elapsed().as_secs_f64() * 1e6);
                }
                let frame = f.frame;
                if frame == 10 {
                    // Not JSON: answered with an `error`, and the game goes on.
                    ws.send(WsMessage::Text("{nope".into())).await.unwrap();
                }
                let obs = observation_of(f, start.self_player, &map_info);
                cmds.clear();
                agent.act(&obs, &mut cmds);
                ws.send(text(&Message::Commands(Commands {
                    frame,
                    commands: cmds.clone(),
                })))
                .await
                .unwrap();
                answered_at = Some(Instant::now());
            }
            Some(Message::Error(e)) => errors.push(e.message),
            Some(Message::End(end)) => break end,
            Some(other) => panic!("unexpected {other:?}"),
            None => {}
        }
    };
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("malformed JSON"), "{}", errors[0]);

    // The same seeded episode in-process.
    let out = Command::new(BIN)
        .current_dir(root())
        .args([
            "bench",
            "--map",
            &format!("maps/{map}.json"),
            "--agents",
            "expert",
        ])
        .args(["--episodes", "1", "--seed", seed, "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bench: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &bench["results"][0];
    assert_eq!(r["frames_mean"].as_f64().unwrap(), end.frames as f64);
    let won = end.result == qsrmicro::protocol::GameResult::Win;
    assert_eq!(r["win_rate"].as_f64().unwrap(), if won { 1.0 } else { 0.0 });

    // The trace the UI recorded is `record`'s, frame for frame.
    drop(ws);
    let recorded = dir.join(format!("bot_{map}.trace.gz"));
    let until = Instant::now() + Duration::from_secs(10);
    while !recorded.exists() && Instant::now() < until {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let ui = qsrmicro::trace::read_trace(&recorded).unwrap();
    let reference = dir.join("record.trace.gz");
    let out = Command::new(BIN)
        .current_dir(root())
        .args([
            "record",
            "--map",
            &format!("maps/{map}.json"),
            "--agent",
            "expert",
        ])
        .args([
            "--episodes",
            "1",
            "--seed",
            seed,
            "--out",
            reference.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec = qsrmicro::trace::read_trace(&reference).unwrap();
    assert_eq!(ui.header.agent, "human:bot");
    assert_eq!(ui.header.source, qsrmicro::trace::TraceSource::Human);
    assert_eq!(ui.header.map_info, rec.header.map_info);
    assert_eq!(ui.episodes.len(), 1);
    assert_eq!(ui.episodes[0].seed, rec.episodes[0].seed);
    assert_eq!(ui.episodes[0].end, rec.episodes[0].end);
    assert_eq!(ui.episodes[0].frames.len(), rec.episodes[0].frames.len());
    for (a, b) in ui.episodes[0].frames.iter().zip(&rec.episodes[0].frames) {
        assert_eq!(a, b, "frame {}", a.obs.frame);
    }

    // A client that leaves mid-episode: the episode is kept, marked disconnected.
    let mut again = None;
    for _ in 0..100 {
        // The seat frees when the server has seen the first connection close.
        let (mut ws, _) = tokio_tungstenite::connect_async(request(&url, None))
            .await
            .unwrap();
        ws.send(text(&Message::Hello(Hello::new("expert"))))
            .await
            .unwrap();
        match decode(ws.next().await.unwrap().unwrap()) {
            Some(Message::Start(_)) => {
                again = Some(ws);
                break;
            }
            _ => tokio::time::sleep(Duration::from_millis(20)).await,
        }
    }
    let mut ws = again.expect("the seat was never freed");
    let mut answered = 0;
    while answered < 20 {
        if let Some(Message::Frame(f)) = decode(ws.next().await.unwrap().unwrap()) {
            ws.send(text(&Message::Commands(Commands {
                frame: f.frame,
                commands: vec![],
            })))
            .await
            .unwrap();
            answered += 1;
        }
    }
    ws.close(None).await.unwrap();
    drop(ws);
    let until = Instant::now() + Duration::from_secs(10);
    let left = loop {
        let t = qsrmicro::trace::read_trace(&recorded).unwrap();
        if t.episodes.len() == 2 {
            break t.episodes[1].clone();
        }
        assert!(Instant::now() < until, "the left episode was not written");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert!(left.end.disconnected);
    assert_eq!(left.end.episode, 1);
    assert_eq!(left.seed, qsrmicro::sim::episode_seed(5, 1));
    assert!(
        left.frames.len() >= 20 && left.frames.len() <= 21,
        "{}",
        left.frames.len()
    );

    round_trips.sort_by(|a, b| a.total_cmp(b));
    let n = round_trips.len();
    let mean = round_trips.iter().sum::<f64>() / n as f64;
    eprintln!(
        "ws round trip (commands sent → next frame, one emulator step included) over {n} frames: mean {mean:.0} µs, p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs",
        round_trips[n / 2],
        round_trips[n * 99 / 100],
        round_trips[n - 1]
    );
}

#[tokio::test(flavor = "current_thread")]
async fn ctrl_c_loses_no_finished_episode() {
    let dir = out_dir("ui_ws_ctrlc");
    let srv = Server::start_command(
        "ui",
        &[
            "--record",
            dir.to_str().unwrap(),
            "--player",
            "p",
            "--frame-limit",
            "30",
        ],
    );
    let url = format!("ws://{}/ws?lockstep=1&ui=1", srv.addr);
    let (mut ws, _) = tokio_tungstenite::connect_async(request(&url, None))
        .await
        .unwrap();
    ws.send(text(&Message::Hello(Hello::new("p"))))
        .await
        .unwrap();
    let mut ends = 0;
    let mut frames_in_third = 0;
    // Two whole episodes (`restart` after each `end`), then Ctrl-C during the third.
    while ends < 2 || frames_in_third < 5 {
        let WsMessage::Text(t) = ws.next().await.unwrap().unwrap() else {
            continue;
        };
        let v: serde_json::Value = serde_json::from_str(&t).unwrap();
        match v["type"].as_str().unwrap() {
            "frame" => {
                if ends == 2 {
                    frames_in_third += 1;
                }
                let f = v["frame"].as_u64().unwrap();
                ws.send(WsMessage::Text(
                    format!(r#"{{"type":"commands","frame":{f},"commands":[]}}"#).into(),
                ))
                .await
                .unwrap();
            }
            "end" => {
                ends += 1;
                ws.send(WsMessage::Text(r#"{"type":"restart"}"#.into()))
                    .await
                    .unwrap();
            }
            _ => {}
        }
    }
    srv.interrupt();
    let t = qsrmicro::trace::read_trace(&dir.join("p_kiting.trace.gz")).unwrap();
    assert_eq!(t.episodes.len(), 2, "the two finished episodes are on disk");
    assert!(
        t.episodes
            .iter()
            .all(|e| !e.end.disconnected && e.frames.len() == 30)
    );
    assert!(t.dropped.is_none());
}
