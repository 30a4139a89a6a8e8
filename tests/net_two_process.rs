//! `qsrmicro serve` and `qsrmicro bot` as two processes of the built binary over
//! loopback: full episodes give the same results as `qsrmicro bench`, and bad peers
//! (garbage lines, no hello, a dropped connection, another protocol version) are handled
//! as `bridge/PROTOCOL.md` says. Everything connects to 127.0.0.1 only.

use serde_json::Value;
use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_qsrmicro");

#[path = "common/cli.rs"]
mod cli;
#[path = "common/raw.rs"]
mod raw;
#[path = "common/server.rs"]
mod server;
use raw::Raw;
use server::Server;

fn map(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("maps")
        .join(format!("{name}.json"))
}

/// Runs `qsrmicro bot --connect ADDR ARGS --json` to its end.
fn bot(addr: &str, args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("bot")
        .args(["--connect", addr, "--json"])
        .args(args)
        .env("RUST_LOG", "qsrmicro=info")
        .output()
        .expect("run qsrmicro bot")
}

fn bench(map_name: &str, agent: &str, episodes: u32, seed: u64) -> Value {
    let out = cli::succeed(
        Command::new(BIN)
            .arg("bench")
            .arg("--map")
            .arg(map(map_name))
            .args(["--agent", agent, "--json", "--sequential"])
            .args(["--episodes", &episodes.to_string()])
            .args(["--seed", &seed.to_string()]),
    );
    cli::json(&out)
}

/// The part of a bench object that does not depend on wall time.
fn outcome(v: &Value) -> Value {
    let mut results = v["results"].clone();
    for r in results.as_array_mut().unwrap() {
        let r = r.as_object_mut().unwrap();
        // Wall-time figures differ from run to run.
        r.retain(|k, _| {
            !matches!(k.as_str(), "episodes_per_second" | "sim_frames_per_second")
                && !k.starts_with("decision_us")
        });
    }
    serde_json::json!({
        "map": v["map"], "episodes": v["episodes"], "seed": v["seed"],
        "scoring": v["scoring"], "interrupted": v["interrupted"], "results": results,
    })
}

impl Raw {
    /// Starts `qsrmicro bot` (one episode, no retries, plus `args`) against a listener of
    /// the test's own, which plays the server's side over the returned connection.
    fn accept_bot(args: &[&str]) -> (Child, Raw) {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let child = Command::new(BIN)
            .args([
                "bot",
                "--connect",
                &addr,
                "--episodes",
                "1",
                "--retries",
                "0",
            ])
            .args(args)
            .stderr(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let (s, _) = listener.accept().unwrap();
        (child, Raw::of(s))
    }
}

#[test]
fn serve_and_bot_play_every_map_like_the_benchmark() {
    let seed = 11;
    for (m, agents, episodes) in [
        ("kiting", &["expert", "random"][..], 3u32),
        (
            "dragoons_vs_hydralisks",
            &["expert", "random", "builtin"][..],
            3,
        ),
        ("fall_of_the_empire", &["expert", "random"][..], 2),
    ] {
        for agent in agents {
            let server = Server::start(&[
                "--map",
                map(m).to_str().unwrap(),
                "--episodes",
                &episodes.to_string(),
                "--seed",
                &seed.to_string(),
                "--json",
                // Generous: on a loaded machine a slow frame must not become a late one.
                "--deadline-ms",
                "30000",
            ]);
            let b = bot(
                &server.addr,
                &["--agent", agent, "--episodes", &episodes.to_string()],
            );
            assert!(
                b.status.success(),
                "{m} {agent}: {}",
                String::from_utf8_lossy(&b.stderr)
            );
            let report: Value = serde_json::from_slice(&b.stdout).unwrap();
            let served = server.finish();
            let expected = bench(m, agent, episodes, seed);
            assert_eq!(outcome(&served), outcome(&expected), "{m} {agent}");
            assert_eq!(served["late_frames"], 0, "{m} {agent}");
            assert_eq!(served["disconnected_episodes"], 0);
            // The bot saw the same episodes end: its `end` kills sum to the served kills
            // on kill-scored maps, and it answered every frame the server sent.
            assert_eq!(
                report["episodes"].as_array().unwrap().len(),
                episodes as usize
            );
            assert_eq!(report["frames"], served["frames_served"], "{m} {agent}");
            assert_eq!(report["decision_us"]["count"], served["frames_served"]);
            let frames: u64 = report["episodes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["frames"].as_u64().unwrap())
                .sum();
            let mean = expected["results"][0]["frames_mean"].as_f64().unwrap();
            assert!((frames as f64 / episodes as f64 - mean).abs() < 1e-9);
        }
    }
}

#[test]
fn garbage_and_truncated_lines_mid_session_get_errors_and_the_session_goes_on() {
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--json",
        "--deadline-ms",
        "30000",
        "--max-line",
        "100000",
    ]);
    let mut c = Raw::connect(&server.addr);
    let start = c.hello("raw");
    assert!(start["seed"].is_u64(), "the emulator sends the agent seed");
    let f0 = c.recv().unwrap();
    assert_eq!(
        (f0["type"].as_str(), f0["frame"].as_u64()),
        (Some("frame"), Some(0))
    );
    // Line 1 was the hello; every bad line gets an error naming it, and the game waits.
    c.send("this is not json");
    let e = c.recv_error();
    assert!(e.starts_with("line 2: malformed JSON"), "{e}");
    c.send(r#"{"type":"commands","frame":0,"comm"#);
    let e = c.recv_error();
    assert!(e.starts_with("line 3: malformed JSON"), "{e}");
    c.send(r#"{"type":"fly"}"#);
    let e = c.recv_error();
    assert!(e.contains("line 4: unknown message type `fly`"), "{e}");
    c.send(&"x".repeat(150_000));
    let e = c.recv_error();
    assert!(
        e.contains("line 5: 150000 bytes is over the maximum line length of 100000 bytes"),
        "{e}"
    );
    c.send(r#"{"type":"commands","frame":0,"commands":[{"type":"move","unit":1}]}"#);
    let e = c.recv_error();
    assert!(
        e.contains("line 6: `commands` message, field `commands"),
        "{e}"
    );
    c.send(r#"{"type":"hello","protocol":2,"name":"again"}"#);
    let e = c.recv_error();
    assert!(e.contains("line 7: unexpected `hello`"), "{e}");
    c.send(r#"{"type":"commands","frame":9,"commands":[]}"#);
    let e = c.recv_error();
    assert!(e.contains("frame 9, but the game is at frame 0"), "{e}");
    // A good answer: the session goes on.
    c.answer(0);
    let f1 = c.recv().unwrap();
    assert_eq!(
        (f1["type"].as_str(), f1["frame"].as_u64()),
        (Some("frame"), Some(1))
    );
    // Closing in the middle of a line ends the episode (the only one): a disconnect.
    c.writer.write_all(br#"{"type":"comm"#).unwrap();
    c.writer.shutdown(Shutdown::Write).unwrap();
    let served = server.finish();
    assert_eq!(served["disconnected_episodes"], 1);
    assert_eq!(served["results"][0]["episodes"], 0);
    // The seven above and the line cut by the close.
    assert_eq!(served["bad_lines"].as_u64().unwrap(), 8);
    assert_eq!(served["late_frames"], 0);
}

#[test]
fn connections_that_never_say_hello_use_up_no_episode() {
    let seed = 5;
    let server = Server::start(&[
        "--map",
        map("dragoons_vs_hydralisks").to_str().unwrap(),
        "--seed",
        &seed.to_string(),
        "--json",
        "--handshake-timeout-ms",
        "300",
        "--deadline-ms",
        "30000",
    ]);
    // Silent: refused after the handshake timeout.
    let mut silent = Raw::connect(&server.addr);
    let e = silent.recv_error();
    assert!(e.contains("no `hello` within 300 ms"), "{e}");
    assert!(silent.recv().is_none(), "closed after the error");
    // Something else first: refused with a reason.
    let mut rude = Raw::connect(&server.addr);
    rude.send(r#"{"type":"commands","frame":0,"commands":[]}"#);
    let e = rude.recv_error();
    assert!(
        e.contains("expected a `hello` message first, got `commands`"),
        "{e}"
    );
    assert!(rude.recv().is_none());
    // Gone before saying anything.
    drop(TcpStream::connect(&server.addr).unwrap());
    // The real bot still gets episode 0, the benchmark's first episode.
    let b = bot(&server.addr, &["--agent", "expert", "--episodes", "1"]);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let served = server.finish();
    assert_eq!(served["refused_connections"], 3);
    assert_eq!(
        outcome(&served),
        outcome(&bench("dragoons_vs_hydralisks", "expert", 1, seed))
    );
}

#[test]
fn a_disconnect_mid_episode_keeps_its_trace_and_the_next_episode_is_played() {
    let dir = std::env::temp_dir().join(format!("qsrmicro-net-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("served.jsonl");
    let seed = 21;
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--episodes",
        "2",
        "--seed",
        &seed.to_string(),
        "--json",
        "--deadline-ms",
        "30000",
        "--record",
        trace.to_str().unwrap(),
    ]);
    let mut c = Raw::connect(&server.addr);
    c.hello("expert");
    for f in 0..10 {
        let m = c.recv().unwrap();
        assert_eq!(m["frame"].as_u64(), Some(f));
        c.answer(f);
    }
    assert_eq!(c.recv().unwrap()["frame"], 10);
    drop(c);
    let b = bot(&server.addr, &["--agent", "expert", "--episodes", "1"]);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let served = server.finish();
    assert_eq!(served["disconnected_episodes"], 1);
    assert_eq!(served["results"][0]["episodes"], 1);

    let t = qsrmicro::trace::read_trace(&trace).unwrap();
    assert_eq!(t.header.agent, "expert");
    assert_eq!(t.episodes.len(), 2);
    let (cut, whole) = (&t.episodes[0], &t.episodes[1]);
    assert!(cut.end.disconnected);
    assert_eq!((cut.frames.len(), cut.end.frames), (10, 10));
    assert!(!whole.end.disconnected);
    assert_eq!(whole.seed, qsrmicro::sim::episode_seed(seed, 1));
    assert_eq!(whole.frames.len() as u32, whole.end.frames);
    // The second episode is the benchmark's episode 1, frame for frame.
    let out = Command::new(BIN)
        .arg("play")
        .arg("--map")
        .arg(map("kiting"))
        .args([
            "--agent",
            "expert",
            "--json",
            "--seed",
            &whole.seed.to_string(),
        ])
        .output()
        .unwrap();
    let played: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(played["frames"], whole.end.frames);
    assert_eq!(played["score_value"], whole.end.score_value);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn another_protocol_version_is_refused_clearly_on_both_sides() {
    // A bot of version 3 against the server.
    let dir = std::env::temp_dir().join(format!("qsrmicro-refused-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("served.jsonl");
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--json",
        "--record",
        trace.to_str().unwrap(),
    ]);
    let mut c = Raw::connect(&server.addr);
    c.send(r#"{"type":"hello","protocol":3,"name":"future"}"#);
    let e = c.recv_error();
    assert!(
        e.contains("the bot speaks version 3, this side speaks version 2"),
        "{e}"
    );
    assert!(c.recv().is_none(), "closed after the refusal");
    // A bot that refuses the server's `start` (as `qsrmicro bot` does for another
    // version) and leaves: no episode used either.
    let mut c = Raw::connect(&server.addr);
    c.hello("picky");
    c.send(r#"{"type":"error","message":"protocol version mismatch: the server speaks version 2, this side speaks version 3"}"#);
    drop(c);
    let b = bot(&server.addr, &["--agent", "builtin", "--episodes", "1"]);
    assert!(
        b.status.success(),
        "the next bot must play: {}\nserver: {}",
        String::from_utf8_lossy(&b.stderr),
        server.stderr()
    );
    let log = server.stderr();
    let served = server.finish();
    assert_eq!(served["refused_connections"], 2);
    assert_eq!(served["disconnected_episodes"], 0);
    assert_eq!(served["results"][0]["episodes"], 1);
    // The refused bot played nothing, so neither the run nor its trace is named for it.
    assert_eq!(served["results"][0]["agent"], "builtin", "{served}");
    let t = qsrmicro::trace::read_trace(&trace).unwrap();
    assert_eq!(t.header.agent, "builtin");
    assert_eq!(t.episodes.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        log.contains("protocol version mismatch: the bot speaks version 3"),
        "{log}"
    );
    // Its `error` line is read when it arrives before the close; a close with frame 0
    // unread resets the connection and can lose the line (refused all the same).
    assert!(
        log.contains("the bot answered `start` with: protocol version mismatch")
            || log.contains("the bot left before answering frame 0"),
        "{log}"
    );

    // A server of version 3 against the bot.
    let (child, mut c) = Raw::accept_bot(&[]);
    let hello = c.recv().unwrap();
    assert_eq!(
        (hello["type"].as_str(), hello["protocol"].as_u64()),
        (Some("hello"), Some(2))
    );
    let scenario = qsrmicro::sim::Scenario::load(&map("kiting")).unwrap();
    let mut start = qsrmicro::net::convert::start_of(&scenario, 0, "builtin", None);
    start.protocol = 3;
    c.send_message(qsrmicro::protocol::Message::Start(start));
    let e = c.recv_error();
    assert!(
        e.contains("the server speaks version 3, this side speaks version 2"),
        "{e}"
    );
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success(), "the bot must fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("protocol version mismatch: the server speaks version 3"),
        "{err}"
    );
}

#[test]
fn the_bot_waits_for_a_server_and_reconnects_when_it_comes_back() {
    // A free port, then nobody on it: the bot retries until a server appears there.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let child = Command::new(BIN)
        .args(["bot", "--connect", &addr, "--agent", "expert", "--json"])
        .args(["--episodes", "2", "--retries", "600", "--retry-ms", "50"])
        .env("RUST_LOG", "qsrmicro=info")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // Two servers one after the other, one episode each (seeds 0 and 1 of the bench).
    let mut results = Vec::new();
    for seed in [0u64, 1] {
        let mut server = Command::new(BIN)
            .arg("serve")
            .arg("--map")
            .arg(map("kiting"))
            .args([
                "--port",
                &port.to_string(),
                "--json",
                "--seed",
                &seed.to_string(),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut out = String::new();
        server
            .stdout
            .take()
            .unwrap()
            .read_to_string(&mut out)
            .unwrap();
        assert!(server.wait().unwrap().success());
        let v: Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(outcome(&v), outcome(&bench("kiting", "expert", 1, seed)));
        results.push(v);
    }
    let out = cli::checked("the bot", child.wait_with_output().unwrap());
    let report = cli::json(&out);
    assert_eq!(report["episodes"].as_array().unwrap().len(), 2);
    assert_eq!(report["dropped_episodes"], 0);
}

#[test]
fn a_late_answer_counts_as_no_commands_and_is_applied_on_the_next_frame() {
    let dir = std::env::temp_dir().join(format!("qsrmicro-late-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("late.jsonl");
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--json",
        "--deadline-ms",
        "1000",
        "--record",
        trace.to_str().unwrap(),
    ]);
    let mut c = Raw::connect(&server.addr);
    c.hello("late");
    let f0 = c.recv().unwrap();
    let unit = f0["units"][0]["id"].as_u64().unwrap();
    // No answer to frame 0: after the deadline the game steps on without one. The
    // deadline (1 s) is frame 1's too: its answers below must beat it on a loaded machine.
    let f1 = c.recv().unwrap();
    assert_eq!(f1["frame"], 1);
    // The answer to frame 0 arrives during frame 1, then frame 1's own answer.
    c.send(&format!(
        r#"{{"type":"commands","frame":0,"commands":[{{"type":"move","unit":{unit},"x":100,"y":100}}]}}"#
    ));
    c.send(&format!(
        r#"{{"type":"commands","frame":1,"commands":[{{"type":"stop","unit":{unit}}}]}}"#
    ));
    assert_eq!(c.recv().unwrap()["frame"], 2);
    drop(c);
    let served = server.finish();
    assert_eq!(served["late_frames"], 1);
    assert_eq!(served["disconnected_episodes"], 1);
    let t = qsrmicro::trace::read_trace(&trace).unwrap();
    let frames = &t.episodes[0].frames;
    assert!(
        frames[0].commands.is_empty(),
        "frame 0 stepped without commands"
    );
    // Oldest first: the late move, then frame 1's stop.
    let json = serde_json::to_value(&frames[1].commands).unwrap();
    assert_eq!(json[0]["type"], "move", "{json}");
    assert_eq!(json[1]["type"], "stop", "{json}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn real_time_never_waits_for_the_bot() {
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--json",
        "--realtime",
    ]);
    let mut c = Raw::connect(&server.addr);
    let start = c.hello("silent");
    assert_eq!(start["lockstep"], false);
    assert!(start["deadline_ms"].is_null());
    // Never answering, the frames still come, one after the other.
    for f in 0..6 {
        assert_eq!(c.recv().unwrap()["frame"], f);
    }
    drop(c);
    let served = server.finish();
    assert_eq!(served["realtime"], true);
    // Every frame stepped without an answer is late; the sixth may end by the close.
    assert!(served["late_frames"].as_u64().unwrap() >= 5, "{served}");
    assert_eq!(served["round_trip_us"]["count"], 0);
}

#[test]
fn the_bot_answers_garbage_with_errors_and_survives_a_cut_connection() {
    let (child, mut c) = Raw::accept_bot(&["--json", "--agent", "expert"]);
    assert_eq!(c.recv().unwrap()["type"], "hello");
    let scenario = qsrmicro::sim::Scenario::load(&map("kiting")).unwrap();
    let start = qsrmicro::net::convert::start_of(&scenario, 0, "builtin", Some(1000));
    c.send_message(qsrmicro::protocol::Message::Start(start));
    // Line 1 was the start.
    c.send("{{{{");
    let e = c.recv_error();
    assert!(e.starts_with("line 2: malformed JSON"), "{e}");
    c.send(r#"{"type":"frame","frame":0,"score":{"kills":0,"losses":0},"units":[{"id":1}]}"#);
    let e = c.recv_error();
    assert!(
        e.contains("line 3: `frame` message, field `units[0]"),
        "{e}"
    );
    // A real frame of the map still gets its commands.
    let episode = qsrmicro::sim::Episode::new(&scenario, 1);
    let frame = qsrmicro::net::convert::frame_of(&episode.observe(0));
    c.send_message(qsrmicro::protocol::Message::Frame(frame));
    let answer = c.recv().unwrap();
    assert_eq!(
        (answer["type"].as_str(), answer["frame"].as_u64()),
        (Some("commands"), Some(0))
    );
    // Cut in the middle of a line: the bot counts a dropped episode and ends normally.
    c.writer.write_all(br#"{"type":"fra"#).unwrap();
    drop(c);
    let out = cli::checked("the bot", child.wait_with_output().unwrap());
    let report = cli::json(&out);
    assert_eq!(report["dropped_episodes"], 1);
    assert_eq!(report["frames"], 1);
}

/// A bot's-eye view of one frame: our Vulture and the enemies, from the `frame` JSON.
fn vulture_and_zerglings(f: &Value) -> (Value, Vec<Value>) {
    let units = f["units"].as_array().unwrap();
    let v = units
        .iter()
        .find(|u| u["player"] == 0)
        .expect("our Vulture")
        .clone();
    let z = units.iter().filter(|u| u["player"] == 1).cloned().collect();
    (v, z)
}

fn xy(u: &Value) -> (f64, f64) {
    (u["x"].as_f64().unwrap(), u["y"].as_f64().unwrap())
}

#[test]
fn a_running_vulture_told_to_attack_its_chaser_slides_to_a_halt_and_turns_before_it_fires() {
    // As a bot in any language sees it over the wire (bridge/PROTOCOL.md): on the kiting
    // map, the Vulture runs straight away from the first Zergling until it is at top speed
    // (6.4 px/frame) with the Zergling in range behind it, then is ordered to attack it.
    // BW (OpenBW `stop_flingy`, `update_unit_heading`, `unit_can_fire_weapon`): it slides
    // one halt distance (57 px) facing forward, comes to rest, turns 112/256 at 40/256 per
    // frame and only then fires. The cooldown it reports goes above 0 in the frame it
    // fires.
    let server = Server::start(&[
        "--map",
        map("kiting").to_str().unwrap(),
        "--seed",
        "1",
        "--json",
        "--deadline-ms",
        "30000",
    ]);
    let mut c = Raw::connect(&server.addr);
    c.hello("wire-vulture");
    let mut ordered: Option<(u64, (f64, f64))> = None;
    let mut rest: Option<(u64, f64)> = None;
    let mut fired = None;
    let mut running = false;
    for _ in 0..2000 {
        let f = c.recv().expect("a frame");
        assert_eq!(f["type"], "frame", "{f}");
        let frame = f["frame"].as_u64().unwrap();
        let (v, zs) = vulture_and_zerglings(&f);
        let (vx, vy) = (v["vx"].as_f64().unwrap(), v["vy"].as_f64().unwrap());
        let speed = (vx * vx + vy * vy).sqrt();
        let (px, py) = xy(&v);
        let nearest = zs.iter().min_by(|a, b| {
            let d = |u: &Value| {
                let (x, y) = xy(u);
                (x - px).hypot(y - py)
            };
            d(a).total_cmp(&d(b))
        });
        let mut cmds = String::new();
        match (ordered, nearest) {
            (None, Some(z)) => {
                let (zx, zy) = xy(z);
                let d = (zx - px).hypot(zy - py);
                if !running && d <= 180.0 {
                    // Run straight away from it, far enough to keep top speed.
                    let (gx, gy) = (px + (px - zx) / d * 450.0, py + (py - zy) / d * 450.0);
                    let (gx, gy) = (gx.clamp(20.0, 1000.0), gy.clamp(20.0, 1000.0));
                    cmds = format!(
                        r#"{{"type":"move","unit":{},"x":{},"y":{}}}"#,
                        v["id"], gx as i32, gy as i32
                    );
                    running = true;
                } else if running && speed >= 6.39 {
                    // Centres 150 px apart: the boxes are within the grenade's 160 px.
                    assert!(d <= 150.0, "the chaser fell out of range: {d} px");
                    cmds = format!(
                        r#"{{"type":"attack","unit":{},"target":{}}}"#,
                        v["id"], z["id"]
                    );
                    ordered = Some((frame, (px, py)));
                }
            }
            (Some((f0, p0)), _) => {
                if rest.is_none() && speed == 0.0 {
                    rest = Some((frame - f0, (px - p0.0).hypot(py - p0.1)));
                }
                if fired.is_none() && v["cooldown"].as_i64().unwrap() > 0 {
                    fired = Some(frame - f0);
                }
            }
            _ => {}
        }
        c.send(&format!(
            r#"{{"type":"commands","frame":{frame},"commands":[{cmds}]}}"#
        ));
        if fired.is_some() {
            break;
        }
    }
    let (rest_after, slid) = rest.expect("the Vulture comes to rest");
    let fired = fired.expect("the Vulture fires");
    eprintln!("slid {slid:.1} px, at rest after {rest_after} frames, fired after {fired}");
    // 57 px of slide from 6.4 px/frame take about 13 frames.
    assert!(slid >= 52.0, "slid only {slid:.1} px before it stood");
    assert!(
        rest_after >= 11,
        "at rest {rest_after} frames after the order"
    );
    // Then 112/256 of a turn at 40/256 per frame: 3 frames.
    assert!(
        fired >= rest_after + 3,
        "fired {fired} frames after the order, at rest after {rest_after}"
    );
    drop(c);
    server.finish();
}
