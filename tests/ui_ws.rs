//! `qsrmicro ui`'s `/ws` with a plain WebSocket client: a bot plays an episode through it
//! in lock-step and gets what `bench` and `record` get on the same seed (the recorded
//! trace is `record`'s, frame for frame); a bad message is answered with an `error` and
//! the game goes on; a foreign page's WebSocket is refused; a second client is told the
//! game has a player.

#[path = "common/cli.rs"]
mod cli;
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

/// `bench --json` of one episode of `agent` on `map` (relative to the checkout) on `seed`.
fn bench_one(map: &str, agent: &str, seed: &str) -> serde_json::Value {
    let out = cli::succeed(
        Command::new(BIN)
            .current_dir(root())
            .args(["bench", "--map", map, "--agents", agent])
            .args(["--episodes", "1", "--seed", seed, "--json"]),
    );
    cli::json(&out)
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

/// The expert as a bot at the socket: started on the `start` message, it answers each
/// frame with the `commands` message to send.
struct SocketExpert {
    agent: Box<dyn qsrmicro::game::Agent>,
    map: Arc<qsrmicro::game::MapInfo>,
    player: qsrmicro::game::PlayerId,
    cmds: Vec<qsrmicro::game::Command>,
}

impl SocketExpert {
    fn start(start: &qsrmicro::protocol::Start) -> Self {
        let map = Arc::new(start.map.clone());
        let mut agent = by_name("expert").unwrap();
        agent.start_episode(&EpisodeInfo {
            map: &map,
            player: start.self_player,
            seed: start.seed.expect("the emulator sends the agent's seed"),
            index: 0,
        });
        SocketExpert {
            agent,
            map,
            player: start.self_player,
            cmds: Vec::new(),
        }
    }

    fn answer(&mut self, f: qsrmicro::protocol::FrameUpdate) -> WsMessage {
        let frame = f.frame;
        let obs = observation_of(f, self.player, &self.map);
        self.cmds.clear();
        self.agent.act(&obs, &mut self.cmds);
        text(&Message::Commands(Commands {
            frame,
            commands: self.cmds.clone(),
        }))
    }
}

/// `qsrmicro ui` recording into `dir` as `player`, with `extra` options.
fn recording_ui(dir: &Path, player: &str, extra: &[&str]) -> Server {
    let mut args = vec!["--record", dir.to_str().unwrap(), "--player", player];
    args.extend_from_slice(extra);
    Server::start_command("ui", &args)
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
    let srv = recording_ui(&dir, "bot", &["--seed", seed]);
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
    let mut bot = SocketExpert::start(&start);

    // A second client is told the game has a player, and closed.
    let (mut other, _) = tokio_tungstenite::connect_async(request(&url, None))
        .await
        .unwrap();
    let Some(Message::Error(e)) = decode(other.next().await.unwrap().unwrap()) else {
        panic!("the second client was not told")
    };
    assert!(e.message.contains("already has a player"), "{}", e.message);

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
                if f.frame == 10 {
                    // Not JSON: answered with an `error`, and the game goes on.
                    ws.send(WsMessage::Text("{nope".into())).await.unwrap();
                }
                ws.send(bot.answer(f)).await.unwrap();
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
    let bench = bench_one(&format!("maps/{map}.json"), "expert", seed);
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
    cli::succeed(
        Command::new(BIN)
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
            ]),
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
    let srv = recording_ui(&dir, "p", &["--frame-limit", "30"]);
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

/// The kiting model's vocabulary as class values (`move_s3_r1_g0`), and its granularity.
fn vocabulary(model: &Path) -> (std::collections::BTreeSet<String>, serde_json::Value) {
    let m = qsrmicro::learn::lbo::BehaviourModel::load(model).unwrap();
    let spec = &m.actions.spec;
    let names = m
        .actions
        .labels
        .iter()
        .map(|a| spec.short_name(a))
        .collect();
    (names, serde_json::to_value(spec).unwrap())
}

#[tokio::test(flavor = "current_thread")]
async fn spectating_a_learned_agent_shows_its_decisions_and_plays_as_bench() {
    let model = root().join("models/kiting.json.gz");
    let agent = format!("learned:{}", model.display());
    let seed = "3";
    let srv = Server::start_command("ui", &["--spectate", &agent, "--seed", seed]);
    // Lock-step: the server steps as soon as the agent has acted (it waits for no one).
    let url = format!("ws://{}/ws?lockstep=1&ui=1&map=kiting", srv.addr);
    let (mut ws, _) = tokio_tungstenite::connect_async(request(&url, None))
        .await
        .unwrap();
    ws.send(text(&Message::Hello(Hello::new("watcher"))))
        .await
        .unwrap();
    let (vocab, spec) = vocabulary(&model);
    let sectors = spec["sectors"].as_u64().unwrap();
    let rings_of = |kind: &str| -> Vec<u64> {
        let (w, n) = match kind {
            "attack" => ("attack_ring_width", "attack_rings"),
            _ => ("move_ring_width", "move_rings"),
        };
        let (w, n) = (spec[w].as_u64().unwrap(), spec[n].as_u64().unwrap());
        (1..n).map(|k| k * w).collect()
    };
    let frame_name = spec["frame"].as_str().unwrap_or("map").to_string();

    let mut last_frame: Option<serde_json::Value> = None;
    // Decisions that gave a command, checked against the unit's order a frame later.
    let mut pending: Vec<serde_json::Value> = Vec::new();
    let (mut decided, mut moved, mut attacked, mut steered, mut sampled) = (0, 0, 0, 0, 0);
    let mut mode = String::new();
    let (mut ordered, mut refused) = (false, Vec::new());
    let end = loop {
        let WsMessage::Text(t) = ws.next().await.expect("the server closed").unwrap() else {
            continue;
        };
        let v: serde_json::Value = serde_json::from_str(&t).unwrap();
        match v["type"].as_str().unwrap() {
            "state" => mode = v["mode"].as_str().unwrap().to_string(),
            "frame" => {
                // What the last frame's commands did to the units' orders.
                for d in pending.drain(..) {
                    let Some(u) = v["units"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .find(|u| u["id"] == d["unit"])
                    else {
                        continue; // died on that step
                    };
                    match d["outcome"].as_str().unwrap() {
                        "moved" => {
                            assert_eq!(u["order_position"], d["picked"], "{d} then {u}")
                        }
                        "attacked" => {
                            assert_eq!(u["order_target"], d["target"], "{d} then {u}")
                        }
                        _ => {}
                    }
                }
                if !ordered {
                    // A spectator's order is refused: the agent plays player 0 alone (the
                    // episode below is bench's, so the order was not applied).
                    let me = v["units"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .find(|u| u["player"] == 0);
                    let order = qsrmicro::game::Command::Move {
                        unit: serde_json::from_value(me.unwrap()["id"].clone()).unwrap(),
                        x: 16,
                        y: 16,
                    };
                    let frame = v["frame"].as_u64().unwrap() as u32;
                    let c = Message::Commands(Commands {
                        frame,
                        commands: vec![order],
                    });
                    ws.send(text(&c)).await.unwrap();
                    ordered = true;
                }
                last_frame = Some(v);
            }
            "error" => refused.push(v["message"].as_str().unwrap().to_string()),
            "decisions" => {
                let f = last_frame.as_ref().expect("decisions follow their frame");
                assert_eq!(v["frame"], f["frame"], "decisions of the frame just sent");
                let units = f["units"].as_array().unwrap();
                for d in v["decisions"].as_array().unwrap() {
                    decided += 1;
                    let me = units
                        .iter()
                        .find(|u| u["id"] == d["unit"])
                        .unwrap_or_else(|| panic!("{d}: no such unit"));
                    assert_eq!(me["player"], 0, "the player's unit: {d}");
                    assert_eq!((&me["x"], &me["y"]), (&d["x"], &d["y"]), "{d}");
                    assert_eq!(d["frame"], f["frame"]);
                    let action = d["action"].as_str().unwrap();
                    assert!(vocab.contains(action), "{action} is not the model's");
                    assert_eq!(d["sectors"].as_u64(), Some(sectors));
                    assert_eq!(d["reference"], frame_name.as_str());
                    let kind = d["kind"].as_str().unwrap();
                    assert!(action.starts_with(match kind {
                        "move" => "move_",
                        "attack_move" => "amove_",
                        "attack" => "attack_",
                        _ => "idle",
                    }));
                    let rings: Vec<u64> = serde_json::from_value(d["rings"].clone()).unwrap();
                    if kind != "idle" {
                        assert_eq!(rings, rings_of(kind), "{d}");
                    }
                    let c = d["confidence"].as_f64().unwrap();
                    assert!((0.0..=1.0).contains(&c), "{d}");
                    let candidates = d["candidates"].as_array().unwrap();
                    if !candidates.is_empty() {
                        sampled += 1;
                        assert!(matches!(kind, "move" | "attack_move"), "{d}");
                        assert!(candidates.iter().any(|c| c["nearest"] == true), "{d}");
                    }
                    match d["outcome"].as_str().unwrap() {
                        "moved" => {
                            moved += 1;
                            let p = &d["picked"];
                            let pick = candidates
                                .iter()
                                .find(|c| c["x"] == p["x"] && c["y"] == p["y"])
                                .unwrap_or_else(|| panic!("the pick is no candidate: {d}"));
                            assert_eq!(pick["nearest"], true, "{d}");
                            pending.push(d.clone());
                        }
                        o @ ("attacked" | "steered") => {
                            if o == "attacked" {
                                attacked += 1;
                            } else {
                                steered += 1;
                            }
                            assert_eq!(kind, "attack");
                            let t = units
                                .iter()
                                .find(|u| u["id"] == d["target"])
                                .unwrap_or_else(|| panic!("the target is not in the frame: {d}"));
                            assert_eq!(t["player"], 1, "an enemy: {d}");
                            pending.push(d.clone());
                        }
                        "kept" | "guarded" | "stopped" | "unrealised" => {
                            assert!(d["picked"].is_null(), "{d}")
                        }
                        other => panic!("unknown outcome {other}"),
                    }
                }
            }
            "end" => break v,
            _ => {}
        }
    };
    assert_eq!(mode, "spectate");
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert!(refused[0].contains("spectated"), "{refused:?}");
    eprintln!(
        "spectated: {decided} decisions, {sampled} sampled, {moved} moves, {attacked} attacks, {steered} steered; end {end}"
    );
    assert!(
        moved > 10 && attacked > 10,
        "moves and attacks: {moved}, {attacked}"
    );

    // Explaining changed nothing: `bench` plays the same episode (episode 0, the same
    // seed), and counts the same decisions.
    let bench = bench_one("maps/kiting.json", &agent, seed);
    let r = &bench["results"][0];
    assert_eq!(
        r["frames_mean"].as_f64().unwrap(),
        end["frames"].as_f64().unwrap()
    );
    assert_eq!(
        r["score_mean"].as_f64(),
        end["score"]["kills"].as_f64(),
        "{r}"
    );
    let counted = &r["counters"];
    assert_eq!(counted["decisions"], decided, "{counted}");
    assert_eq!(counted["moves"], moved, "{counted}");
    assert_eq!(
        counted["attacks"].as_u64().unwrap() + counted["nudged"].as_u64().unwrap(),
        attacked,
        "{counted}"
    );
    assert_eq!(counted["steered"], steered, "{counted}");
}

/// The next text message of `ws` as JSON.
async fn next_json<S>(ws: &mut S) -> serde_json::Value
where
    S: futures_util::Stream<Item = Result<WsMessage, WsError>> + Unpin,
{
    loop {
        if let WsMessage::Text(t) = ws.next().await.expect("the server closed").unwrap() {
            return serde_json::from_str(&t).unwrap();
        }
    }
}

#[tokio::test(flavor = "current_thread")]
async fn dart_noise_set_from_the_page_plays_perturbed_moves_and_records_the_given_ones() {
    let dir = out_dir("ui_ws_noise");
    let seed = "5";
    let map = "dragoons_vs_hydralisks";
    let srv = recording_ui(&dir, "bot", &["--seed", seed]);
    let url = format!("ws://{}/ws?lockstep=1&ui=1&map={map}", srv.addr);
    let (mut ws, _) = tokio_tungstenite::connect_async(request(&url, None))
        .await
        .unwrap();
    ws.send(text(&Message::Hello(Hello::new("expert"))))
        .await
        .unwrap();
    let state = loop {
        let v = next_json(&mut ws).await;
        if v["type"] == "state" {
            break v;
        }
    };
    assert!(
        state["noise"].is_null() && state["noise_next"].is_null(),
        "{state}"
    );

    // Out-of-range or missing fields: an `error` naming the field, and nothing changes.
    let bad = [
        (
            r#"{"type":"noise","on":true,"p":1.5,"turn":90}"#,
            "field `p`: 1.5 is not a probability in 0..=1",
        ),
        (
            r#"{"type":"noise","on":true,"p":0.5,"turn":200}"#,
            "field `turn`: 200° is not in 0..=180",
        ),
        (
            r#"{"type":"noise","on":true,"turn":90}"#,
            "field `p`: missing",
        ),
    ];
    for (m, _) in &bad {
        ws.send(WsMessage::Text((*m).into())).await.unwrap();
    }
    ws.send(WsMessage::Text(
        r#"{"type":"noise","on":true,"p":0.5,"turn":90}"#.into(),
    ))
    .await
    .unwrap();
    let mut errors = Vec::new();
    let pending = loop {
        let v = next_json(&mut ws).await;
        match v["type"].as_str().unwrap() {
            "error" => errors.push(v["message"].as_str().unwrap().to_string()),
            "state" => break v,
            _ => {}
        }
    };
    assert_eq!(errors.len(), bad.len(), "{errors:?}");
    for (e, (_, want)) in errors.iter().zip(&bad) {
        assert!(e.contains("`noise` message") && e.contains(want), "{e}");
    }
    // The episode in progress keeps its commands as given; the next one is noisy.
    assert!(pending["noise"].is_null(), "{pending}");
    assert_eq!(
        pending["noise_next"],
        serde_json::json!({"p": 0.5, "turn": 90.0})
    );

    ws.send(WsMessage::Text(r#"{"type":"restart"}"#.into()))
        .await
        .unwrap();
    let start = loop {
        let v = next_json(&mut ws).await;
        if v["type"] == "start" {
            let Ok(Message::Start(s)) = decode_line(1, v.to_string().as_bytes()) else {
                panic!("{v}")
            };
            break s;
        }
    };
    let state = next_json(&mut ws).await;
    assert_eq!(
        state["noise"],
        serde_json::json!({"p": 0.5, "turn": 90.0}),
        "{state}"
    );
    let noisy = dir.join(format!("bot_{map}.dart-p0.5-t90.trace.gz"));
    assert_eq!(
        state["recording"].as_str(),
        Some(noisy.to_str().unwrap()),
        "{state}"
    );

    // The expert plays the noisy episode through the socket.
    let mut bot = SocketExpert::start(&start);
    loop {
        let v = next_json(&mut ws).await;
        match v["type"].as_str().unwrap() {
            "frame" => {
                let Ok(Message::Frame(f)) = decode_line(1, v.to_string().as_bytes()) else {
                    panic!("{v}")
                };
                ws.send(bot.answer(f)).await.unwrap();
            }
            "end" => break,
            "error" => panic!("{v}"),
            _ => {}
        }
    }
    drop(ws);
    let until = Instant::now() + Duration::from_secs(10);
    while !noisy.exists() && Instant::now() < until {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let ui = qsrmicro::trace::read_trace(&noisy).unwrap();

    // `record --noise`'s header, so `train` reads the labels from the commands.
    let h = &ui.header;
    assert_eq!(h.labels.as_deref(), Some(qsrmicro::trace::LABELS_COMMANDS));
    assert_eq!(h.labeller.as_deref(), Some("human:bot"));
    assert_eq!(h.perturbation.as_deref(), Some("dart p=0.5 turn=90"));
    assert_eq!(h.agent, "human:bot");
    assert_eq!(h.source, qsrmicro::trace::TraceSource::Human);
    assert_eq!(ui.episodes.len(), 1);
    let ep = &ui.episodes[0];
    assert_eq!(ep.seed, qsrmicro::sim::episode_seed(5, 0));
    assert!(!ep.end.disconnected);

    // The same seeded episode recorded by `record --noise`: frame for frame the same
    // observations and intended commands, so the same perturbations were played.
    let reference = dir.join("record.trace.gz");
    cli::succeed(
        Command::new(BIN)
            .current_dir(root())
            .args(["record", "--map", &format!("maps/{map}.json")])
            .args(["--agent", "expert", "--episodes", "1", "--seed", seed])
            .args(["--noise", "0.5", "--noise-turn", "90", "--out"])
            .arg(&reference),
    );
    let rec = qsrmicro::trace::read_trace(&reference).unwrap();
    assert_eq!(rec.header.perturbation, h.perturbation);
    assert_eq!(rec.header.labels, h.labels);
    assert_eq!(rec.episodes[0].seed, ep.seed);
    assert_eq!(rec.episodes[0].end, ep.end);
    assert_eq!(rec.episodes[0].frames.len(), ep.frames.len());
    for (a, b) in ep.frames.iter().zip(&rec.episodes[0].frames) {
        assert_eq!(a, b, "frame {}", a.obs.frame);
    }

    // Where a point was turned, the unit's order on the next frame goes to the turned
    // point, not to the one the trace keeps as the label.
    let noise = qsrmicro::run::perturb::Noise {
        p: 0.5,
        max_turn_deg: 90.0,
    };
    let mut p = qsrmicro::run::perturb::Perturber::new(noise, ep.seed);
    let mut turned = 0;
    for w in ep.frames.windows(2) {
        let (now, next) = (&w[0], &w[1]);
        // A trace's frames leave the map to its header.
        let mut obs = now.obs.clone();
        obs.map = Arc::new(h.map_info.clone());
        let mut played = now.commands.clone();
        p.apply(&obs, &mut played);
        for (given, went) in now.commands.iter().zip(&played) {
            if given == went {
                continue;
            }
            // Only the unit's last command of the frame is its order.
            let last = played.iter().rev().find(|c| c.unit() == went.unit());
            let Some(u) = next.obs.own_unit(went.unit()) else {
                continue;
            };
            if last != Some(went) || u.order_position.is_none() {
                continue;
            }
            assert_eq!(
                u.order_position,
                went.point(),
                "frame {}: {given:?} played as {went:?}",
                now.obs.frame
            );
            assert_ne!(u.order_position, given.point());
            turned += 1;
        }
    }
    assert!(
        turned > 0,
        "no perturbed move seen in {} frames",
        ep.frames.len()
    );
    assert!(p.points >= turned, "{} point commands seen", p.points);
}
