//! `qsrmicro serve`: the emulator as a server. Each episode: accept a bot, handshake
//! (`hello` → `start`), then per frame `frame` → `commands`, and `end`. The bot plays
//! player 0; the map's opponent agent plays player 1 in-process. Episode `i` is seeded
//! as in `qsrmicro bench` (`episode_seed(seed, i)`), so results equal the in-process run.

use super::block_on;
use super::convert::{frame_of, start_of};
use super::latency::{Latencies, LatencySummary};
use crate::agents::by_name;
use crate::game::{Command, FRAMES_PER_SECOND, Observation, Score};
use crate::protocol::{
    AsyncMessageReader, AsyncMessageWriter, Commands, End, GameResult, Message, serve_handshake,
};
use crate::run::Game;
use crate::run::report::{BenchReport, summarize};
use crate::sim::{EpisodeResult, Scenario, Scoring, episode_seed};
use crate::trace::{EpisodeEnd, FrameRecord, TraceHeader, TraceSource, TraceWriter};
use anyhow::Context;
use serde::Serialize;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::io::{AsyncWriteExt, BufReader, BufWriter};
use tokio::net::TcpListener;
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::time::timeout_at;
use tracing::{error, info, warn};

/// How to run the server.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    pub map: PathBuf,
    /// Address to listen on (127.0.0.1 unless told otherwise).
    pub bind: IpAddr,
    /// TCP port; 0 picks a free one (the address is printed on stderr).
    pub port: u16,
    /// Episodes to play, then exit. Disconnected episodes count; refused connections do not.
    pub episodes: u32,
    /// Run seed; episode i is seeded with `episode_seed(seed, i)`, as in `qsrmicro bench`.
    pub seed: u64,
    /// Trace file of what the connected bots saw and did (`.gz` for gzip).
    pub record: Option<PathBuf>,
    /// Step at 23.81 frames per second and never wait for the bot (default: lock-step).
    pub realtime: bool,
    /// Lock-step: milliseconds to wait for a frame's `commands` before stepping without them.
    pub deadline_ms: u32,
    /// Milliseconds a new connection has to send its `hello`.
    pub handshake_timeout_ms: u64,
    /// Maximum line length, bytes, both ways.
    pub max_line: usize,
}

impl ServeOptions {
    /// Defaults for map `map`: 127.0.0.1, one episode, seed 0, lock-step with a 1000 ms
    /// deadline, 10 s for the handshake, 4 MiB lines.
    pub fn new(map: PathBuf, port: u16) -> Self {
        ServeOptions {
            map,
            bind: IpAddr::from([127, 0, 0, 1]),
            port,
            episodes: 1,
            seed: 0,
            record: None,
            realtime: false,
            deadline_ms: 1000,
            handshake_timeout_ms: 10_000,
            max_line: crate::protocol::DEFAULT_MAX_LINE,
        }
    }
}

/// What `qsrmicro serve --json` prints: the `qsrmicro bench --json` object for the
/// connected bot (finished episodes only), plus what the network added. Its
/// `decision_us_*` figures are the round trip (`round_trip_us`), as the game waits for it.
#[derive(Clone, Debug, Serialize)]
pub struct ServeReport {
    #[serde(flatten)]
    pub bench: BenchReport,
    /// Frames sent to the bot over all episodes.
    pub frames_served: u64,
    /// Frames whose `commands` did not arrive in time (stepped without them).
    pub late_frames: u64,
    /// Episodes ended by the bot's connection dropping (not in `results`).
    pub disconnected_episodes: u32,
    /// Connections that never completed the handshake (they used up no episode).
    pub refused_connections: u32,
    /// Lines from the bot answered with an `error` message during episodes.
    pub bad_lines: u64,
    /// Whether the server ran in real time (23.81 fps) rather than lock-step.
    pub realtime: bool,
    /// From sending a `frame` to reading its `commands`: both wire legs, decoding and
    /// the bot's decision, microseconds. The server's opponent decides in the same window,
    /// so a figure is never below the opponent's decision time (a few µs for `builtin`).
    pub round_trip_us: LatencySummary,
}

/// `qsrmicro serve`: runs the server; returns the text to print on stdout at the end.
pub fn serve_cli(opts: &ServeOptions, json: bool) -> anyhow::Result<String> {
    let report = run_serve(opts)?;
    Ok(if json {
        format!("{}\n", serde_json::to_string(&report)?)
    } else {
        format!(
            "{}served {} frames, {} late, {} disconnected episodes, {} refused connections; round trip {}\n",
            crate::run::report::format_report(&report.bench),
            report.frames_served,
            report.late_frames,
            report.disconnected_episodes,
            report.refused_connections,
            report.round_trip_us
        )
    })
}

/// Runs the server until `opts.episodes` episodes have been played.
pub fn run_serve(opts: &ServeOptions) -> anyhow::Result<ServeReport> {
    let s = Scenario::load(&opts.map)?;
    by_name(s.opponent())?;
    block_on(serve(opts, &s))?
}

/// One accepted connection.
struct Conn {
    peer: SocketAddr,
    reader: AsyncMessageReader<BufReader<OwnedReadHalf>>,
    writer: AsyncMessageWriter<BufWriter<OwnedWriteHalf>>,
}

/// Counters over the whole run.
#[derive(Default)]
struct Stats {
    frames: u64,
    late: u64,
    bad_lines: u64,
    round_trip: Latencies,
}

/// How one episode ended.
enum Outcome {
    Finished(EpisodeResult),
    Disconnected(String),
    /// The handshake did not complete after all: `start` could not be sent, or the bot
    /// answered it with an `error` (e.g. another protocol version) and left before
    /// answering frame 0. The episode is not used up and its trace is dropped.
    Refused(String),
}

async fn serve(opts: &ServeOptions, s: &Scenario) -> anyhow::Result<ServeReport> {
    let listener = TcpListener::bind((opts.bind, opts.port))
        .await
        .with_context(|| format!("cannot listen on {}:{}", opts.bind, opts.port))?;
    let addr = listener.local_addr()?;
    // The port matters to whoever starts us with `--port 0`: always on stderr.
    eprintln!("qsrmicro serve: listening on {addr}");
    info!(map = s.name(), episodes = opts.episodes, "serving");
    let deadline_ms = (!opts.realtime).then_some(opts.deadline_ms);
    let start = start_of(s, 0, s.opponent(), deadline_ms);
    let mut trace: Option<TraceWriter> = None;
    let mut stats = Stats::default();
    let mut results = Vec::new();
    let (mut played, mut disconnected, mut refused) = (0u32, 0u32, 0u32);
    let mut bot_name: Option<String> = None;
    let mut play_secs = 0.0;
    while played < opts.episodes {
        let (stream, peer) = match listener.accept().await {
            Ok(c) => c,
            Err(e) => {
                warn!("accept failed: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        // Frames are small and answered at once: do not let Nagle hold them back.
        let _ = stream.set_nodelay(true);
        let (r, w) = stream.into_split();
        let mut conn = Conn {
            peer,
            reader: AsyncMessageReader::with_max_line(BufReader::new(r), opts.max_line),
            writer: AsyncMessageWriter::with_max_line(BufWriter::new(w), opts.max_line),
        };
        let limit = Instant::now() + Duration::from_millis(opts.handshake_timeout_ms);
        let hello = match timeout_at(
            limit.into(),
            serve_handshake(&mut conn.reader, &mut conn.writer),
        )
        .await
        {
            Ok(Ok(h)) => h,
            Ok(Err(e)) => {
                error!("{peer}: refused: {e}");
                refused += 1;
                continue;
            }
            Err(_) => {
                let msg = format!(
                    "handshake: no `hello` within {} ms",
                    opts.handshake_timeout_ms
                );
                let _ = conn.writer.write(&Message::error(msg.clone())).await;
                error!("{peer}: refused: {msg}");
                refused += 1;
                continue;
            }
        };
        info!(
            "{peer}: bot `{}` connected for episode {played}",
            hello.name
        );
        // The run is named for its first bot that plays; a refused one names nothing.
        let first = bot_name.is_none();
        match &bot_name {
            None => bot_name = Some(hello.name.clone()),
            Some(n) if *n != hello.name => warn!(
                "{peer}: bot `{}` is not `{n}`, the first bot of this run; results and trace keep the first name",
                hello.name
            ),
            Some(_) => {}
        }
        if trace.is_none()
            && let Some(path) = &opts.record
        {
            let header = TraceHeader::new(
                crate::game::MapInfo::clone(s.map()),
                &hello.name,
                0,
                opts.seed,
                TraceSource::Emulator,
            );
            trace = Some(TraceWriter::create(path, &header)?);
        }
        let seed = episode_seed(opts.seed, played as u64);
        let began = Instant::now();
        let outcome = play(
            &mut conn,
            s,
            &start,
            (seed, played),
            opts,
            &mut stats,
            trace.as_mut(),
        )
        .await?;
        play_secs += began.elapsed().as_secs_f64();
        played += 1;
        match outcome {
            Outcome::Finished(r) => {
                info!(
                    "{peer}: episode {} ended after {} frames, score {}",
                    played - 1,
                    r.frames,
                    r.score_value
                );
                results.push(r);
            }
            Outcome::Disconnected(why) => {
                warn!("{peer}: episode {} ended early: {why}", played - 1);
                disconnected += 1;
            }
            Outcome::Refused(why) => {
                error!("{peer}: refused: {why}");
                played -= 1;
                refused += 1;
                if first {
                    // Its trace holds only a header with its name: the next bot's
                    // connection writes the file afresh under its own.
                    bot_name = None;
                    trace = None;
                }
            }
        }
    }
    let name = bot_name.unwrap_or_else(|| "none".to_string());
    // The bot decides in another process: its decision time as the game sees it is the
    // round trip (frame sent → commands read), wire legs included.
    let rt = stats.round_trip.summary();
    let decision = crate::agents::timed::DecisionTimes {
        frames: rt.count,
        p50_us: rt.p50_us as f64,
        p99_us: rt.p99_us as f64,
        max_us: rt.max_us as f64,
    };
    let agent = summarize(name, &results, play_secs, decision);
    Ok(ServeReport {
        bench: BenchReport {
            map: s.name().to_string(),
            episodes: opts.episodes,
            seed: opts.seed,
            scoring: s.scoring(),
            sim_frames_per_second: agent.sim_frames_per_second,
            results: vec![agent],
            interrupted: false,
        },
        frames_served: stats.frames,
        late_frames: stats.late,
        disconnected_episodes: disconnected,
        refused_connections: refused,
        bad_lines: stats.bad_lines,
        realtime: opts.realtime,
        round_trip_us: stats.round_trip.summary(),
    })
}

/// The `start` line for one episode: the scenario's `start` with the bot's agent seed.
fn start_line(start: &crate::protocol::Start, agent_seed: u64) -> Vec<u8> {
    let mut start = start.clone();
    start.seed = Some(agent_seed);
    crate::protocol::encode_line(&Message::Start(start))
}

/// The score of player 0 so far, as the map scores it (for a disconnected episode).
fn score_value(s: &Scenario, score: Score, winner: Option<u8>) -> f64 {
    match s.scoring() {
        Scoring::Kills => score.kills as f64,
        Scoring::WinLoss => f64::from(u8::from(winner == Some(0))),
    }
}

/// Plays one episode with the connected bot. Errors are the server's own (the trace
/// file); the bot's failures end the episode as [`Outcome::Disconnected`].
async fn play(
    conn: &mut Conn,
    s: &Scenario,
    start: &crate::protocol::Start,
    (seed, index): (u64, u32),
    opts: &ServeOptions,
    stats: &mut Stats,
    mut trace: Option<&mut TraceWriter>,
) -> anyhow::Result<Outcome> {
    // The runner's game: the same agent seeds as `run_episode` gives in-process agents.
    let mut game = Game::nth(s, opts.seed, index);
    debug_assert_eq!(game.episode().seed(), seed);
    let line = start_line(start, game.info(0).seed);
    if line.len() - 1 > opts.max_line {
        anyhow::bail!(
            "the `start` message is {} bytes, over the maximum line length of {} bytes (raise --max-line on both sides)",
            line.len() - 1,
            opts.max_line
        );
    }
    {
        let w = conn.writer.get_mut();
        if let Err(e) = async {
            w.write_all(&line).await?;
            w.flush().await
        }
        .await
        {
            // The handshake did not complete: no episode used.
            return Ok(Outcome::Refused(format!("sending `start` failed: {e}")));
        }
    }
    let mut opponent = by_name(s.opponent())?;
    opponent.start_episode(&game.info(1));
    let trace_episode = match trace.as_deref_mut() {
        Some(t) => t.start_episode(seed)?,
        None => 0,
    };
    let period = Duration::from_secs_f64(1.0 / FRAMES_PER_SECOND);
    let mut next_tick = Instant::now() + period;
    let mut obs = [Observation::default(), Observation::default()];
    let mut cmds: [Vec<Command>; 2] = [Vec::new(), Vec::new()];
    // The bot's first `error` message, if it sent one (see `Outcome::Refused`).
    let mut refusal: Option<String> = None;
    let outcome = loop {
        if let Some(r) = game.result() {
            let result = match r.winner {
                Some(0) => GameResult::Win,
                Some(_) => GameResult::Loss,
                None if r.frames >= s.file().end.frame_limit => GameResult::Unfinished,
                None => GameResult::Draw,
            };
            let end = Message::End(End {
                result,
                score: r.score[0],
                frames: r.frames,
            });
            // The result stands even if the bot left before hearing it.
            let _ = conn.writer.write(&end).await;
            let _ = conn.writer.get_mut().shutdown().await;
            break Outcome::Finished(r);
        }
        let f = game.episode().frame();
        game.observe_into(0, &mut obs[0]);
        game.observe_into(1, &mut obs[1]);
        if let Err(e) = conn.writer.write(&Message::Frame(frame_of(&obs[0]))).await {
            if f == 0 {
                break Outcome::Refused(refusal_reason(conn, refusal.take(), &e).await);
            }
            break Outcome::Disconnected(format!("sending frame {f}: {e}"));
        }
        let sent = Instant::now();
        stats.frames += 1;
        // The opponent decides while the bot does.
        cmds[1].clear();
        opponent.act(&obs[1], &mut cmds[1]);
        cmds[0].clear();
        let deadline = if opts.realtime {
            next_tick
        } else {
            sent + Duration::from_millis(opts.deadline_ms as u64)
        };
        match collect(
            conn,
            f,
            deadline,
            opts.realtime,
            &mut cmds[0],
            stats,
            &mut refusal,
        )
        .await
        {
            Ok(true) => stats.round_trip.push(sent.elapsed().min(deadline - sent)),
            Ok(false) => stats.late += 1,
            Err(why) => {
                if f == 0 && (refusal.is_some() || cmds[0].is_empty()) {
                    break Outcome::Refused(refusal_reason(conn, refusal.take(), &why).await);
                }
                break Outcome::Disconnected(why);
            }
        }
        if opts.realtime {
            // Keep the 23.81 fps schedule; after a stall, start it again from now.
            next_tick += period;
            let now = Instant::now();
            if next_tick < now {
                next_tick = now + period;
            }
        }
        if let Some(t) = trace.as_deref_mut() {
            t.frame(&FrameRecord {
                episode: trace_episode,
                obs: obs[0].clone(),
                commands: cmds[0].clone(),
            })?;
        }
        game.step([&cmds[0], &cmds[1]]);
    };
    if let Outcome::Refused(_) = outcome {
        if let Some(t) = trace {
            t.abandon_episode();
        }
        return Ok(outcome);
    }
    if let Some(t) = trace {
        let end = match &outcome {
            Outcome::Finished(r) => EpisodeEnd::finished(trace_episode, r),
            _ => EpisodeEnd {
                episode: trace_episode,
                seed,
                frames: game.episode().frame(),
                score: vec![game.episode().score(0), game.episode().score(1)],
                winner: None,
                score_value: score_value(s, game.episode().score(0), None),
                disconnected: true,
            },
        };
        t.end_episode(&end)?;
    }
    Ok(outcome)
}

/// Why a bot that left before answering frame 0 played nothing (one rule for both ways
/// of noticing: the frame could not be sent, or no answer came): the `error` it sent —
/// already read (`refusal`) or still in the socket — else how it left. A bot that sends
/// an `error` and closes at once can have its line lost to the reset its close causes.
async fn refusal_reason(
    conn: &mut Conn,
    refusal: Option<String>,
    how: &dyn std::fmt::Display,
) -> String {
    let said = match refusal {
        Some(r) => Some(r),
        None => last_error(conn).await,
    };
    match said {
        Some(r) => format!("the bot answered `start` with: {r}"),
        None => format!("the bot left before answering frame 0 ({how})"),
    }
}

/// The first `error` message among the lines the bot already sent (read for at most
/// 100 ms).
async fn last_error(conn: &mut Conn) -> Option<String> {
    let until = Instant::now() + Duration::from_millis(100);
    loop {
        match timeout_at(until.into(), conn.reader.read()).await {
            Ok(Ok(Some(Ok(Message::Error(e))))) => return Some(e.message),
            Ok(Ok(Some(_))) => continue,
            _ => return None,
        }
    }
}

/// Reads the bot's lines until `deadline`, or in lock-step until the `commands` of frame
/// `f`. Every `commands` that arrives goes into `out`, oldest first: late answers to
/// earlier frames are applied on this one. Returns whether frame `f` was answered in
/// time; `Err` when the connection is gone.
async fn collect(
    conn: &mut Conn,
    f: u32,
    deadline: Instant,
    realtime: bool,
    out: &mut Vec<Command>,
    stats: &mut Stats,
    refusal: &mut Option<String>,
) -> Result<bool, String> {
    let mut answered = false;
    loop {
        if answered && !realtime {
            return Ok(true);
        }
        let incoming = match timeout_at(deadline.into(), conn.reader.read()).await {
            Err(_) => return Ok(answered),
            Ok(Err(e)) => return Err(format!("reading: {e}")),
            Ok(Ok(None)) => return Err("the bot closed the connection".to_string()),
            Ok(Ok(Some(m))) => m,
        };
        let reply = match incoming {
            Err(e) => {
                warn!("{}: {e}", conn.peer);
                Some(e.to_string())
            }
            Ok(Message::Commands(Commands { frame, commands })) if frame <= f => {
                out.extend(commands);
                answered |= frame == f;
                None
            }
            Ok(Message::Commands(c)) => Some(format!(
                "line {}: `commands` for frame {}, but the game is at frame {f}; ignored",
                conn.reader.lines(),
                c.frame
            )),
            Ok(Message::Error(e)) => {
                warn!("{}: the bot reports: {}", conn.peer, e.message);
                refusal.get_or_insert(e.message);
                None
            }
            Ok(other) => Some(format!(
                "line {}: unexpected `{}` message during an episode (expected `commands`); ignored",
                conn.reader.lines(),
                other.kind()
            )),
        };
        if let Some(text) = reply {
            stats.bad_lines += 1;
            if let Err(e) = conn.writer.write(&Message::error(text)).await {
                return Err(format!("sending an error: {e}"));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_line_carries_the_agent_seed_and_decodes_as_start() {
        let s = Scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/kiting.json"),
        )
        .unwrap();
        let start = start_of(&s, 0, s.opponent(), Some(40));
        let line = start_line(&start, 12345);
        let msg = crate::protocol::decode_line(1, &line[..line.len() - 1]).unwrap();
        let Message::Start(got) = msg else {
            panic!("not a start message")
        };
        assert_eq!(got.seed, Some(12345));
        assert_eq!(crate::protocol::Start { seed: None, ..got }, start);
    }
}
