//! `qsrmicro bot`: an agent as a network client. It connects, says `hello`, answers each
//! `frame` with `commands`, and after `end` connects again for the next episode; when
//! the server is away it retries a bounded number of times.

use super::block_on;
use super::convert::observation_of;
use super::latency::{Latencies, LatencySummary};
use crate::agents::{Agent, EpisodeInfo, by_name};
use crate::game::Command;
use crate::protocol::{
    AsyncMessageReader, AsyncMessageWriter, Commands, End, HandshakeError, Hello, Message, Start,
    accept_start,
};
use anyhow::Context;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::io::{AsyncBufRead, AsyncWrite, BufReader, BufWriter};
use tokio::net::TcpStream;
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tracing::{info, warn};

/// How to run the bot.
#[derive(Clone, Debug)]
pub struct BotOptions {
    /// Server address, `HOST:PORT`.
    pub connect: String,
    /// Agent spec for [`by_name`].
    pub agent: String,
    /// Episodes to play (ended or dropped), then exit; without it, play until the server
    /// stays away for all retries.
    pub episodes: Option<u32>,
    /// Connection attempts after a failed one before giving up.
    pub retries: u32,
    /// Milliseconds between connection attempts.
    pub retry_ms: u64,
    /// Maximum line length, bytes, both ways.
    pub max_line: usize,
}

impl BotOptions {
    /// Defaults: 50 retries 100 ms apart (5 s), 4 MiB lines, episodes until the server goes.
    pub fn new(connect: &str, agent: &str) -> Self {
        BotOptions {
            connect: connect.to_string(),
            agent: agent.to_string(),
            episodes: None,
            retries: 50,
            retry_ms: 100,
            max_line: crate::protocol::DEFAULT_MAX_LINE,
        }
    }
}

/// What the bot did, printed at the end.
#[derive(Clone, Debug, Serialize)]
pub struct BotReport {
    pub agent: String,
    /// The `end` of every episode played to its end.
    pub episodes: Vec<End>,
    /// Episodes the connection dropped in.
    pub dropped_episodes: u32,
    /// Frames answered.
    pub frames: u64,
    /// Real time only: stale frames passed over for a newer one already received.
    pub skipped_frames: u64,
    /// Time in the agent's `act`, microseconds per frame.
    pub decision_us: LatencySummary,
    /// From sending a frame's `commands` to receiving the next `frame`: both wire legs
    /// and the server's step, microseconds.
    pub round_trip_us: LatencySummary,
}

/// `qsrmicro bot`: runs the bot; returns the text to print on stdout at the end.
pub fn bot_cli(opts: &BotOptions, json: bool) -> anyhow::Result<String> {
    let r = run_bot(opts)?;
    Ok(if json {
        format!("{}\n", serde_json::to_string(&r)?)
    } else {
        let wins = r
            .episodes
            .iter()
            .filter(|e| e.result == crate::protocol::GameResult::Win)
            .count();
        format!(
            "bot {}: {} episodes ({} won), {} dropped, {} frames ({} stale frames skipped)\ndecision latency: {}\nround trip (commands → next frame): {}\n",
            r.agent,
            r.episodes.len(),
            wins,
            r.dropped_episodes,
            r.frames,
            r.skipped_frames,
            r.decision_us,
            r.round_trip_us
        )
    })
}

/// Runs the bot until it has played `opts.episodes` or the server is gone.
pub fn run_bot(opts: &BotOptions) -> anyhow::Result<BotReport> {
    let agent = by_name(&opts.agent)?;
    block_on(bot(opts, agent))?
}

type Reader = AsyncMessageReader<BufReader<OwnedReadHalf>>;
type Writer = AsyncMessageWriter<BufWriter<OwnedWriteHalf>>;

/// Latency samples over the whole run.
#[derive(Default)]
struct Timing {
    frames: u64,
    /// Real time: frames passed over because a newer one was already there.
    skipped: u64,
    decision: Latencies,
    round_trip: Latencies,
}

async fn bot(opts: &BotOptions, mut agent: Box<dyn Agent>) -> anyhow::Result<BotReport> {
    let name = agent.name();
    let mut ends = Vec::new();
    let mut dropped = 0u32;
    let mut timing = Timing::default();
    // Handshakes cut short in a row (a server closing as we connect): bounded like connects.
    let mut cut_short = 0u32;
    loop {
        let played = ends.len() as u32 + dropped;
        if opts.episodes.is_some_and(|n| played >= n) {
            break;
        }
        let stream = match connect(opts).await {
            Ok(s) => s,
            Err(e) if opts.episodes.is_none() && played > 0 => {
                info!("the server is gone ({e:#}); stopping after {played} episodes");
                break;
            }
            Err(e) => return Err(e),
        };
        let _ = stream.set_nodelay(true);
        let (r, w) = stream.into_split();
        let mut reader = AsyncMessageReader::with_max_line(BufReader::new(r), opts.max_line);
        let mut writer = AsyncMessageWriter::with_max_line(BufWriter::new(w), opts.max_line);
        let (start, seed) = match handshake(&mut reader, &mut writer, &name).await {
            Ok(s) => s,
            // The server closed before `start` (it is finishing, or restarting): try again.
            Err(e @ (HandshakeError::Closed { .. } | HandshakeError::Io { .. }))
                if cut_short < opts.retries =>
            {
                cut_short += 1;
                warn!("handshake with {}: {e}; reconnecting", opts.connect);
                tokio::time::sleep(Duration::from_millis(opts.retry_ms)).await;
                continue;
            }
            Err(e) => return Err(anyhow::Error::new(e).context(format!("server {}", opts.connect))),
        };
        cut_short = 0;
        info!(
            "playing {} as player {} ({})",
            start.map.name,
            start.self_player,
            if start.lockstep {
                "lock-step"
            } else {
                "real time"
            }
        );
        match play(
            &mut reader,
            &mut writer,
            agent.as_mut(),
            &start,
            seed,
            ends.len() as u32 + dropped,
            &mut timing,
        )
        .await
        {
            Ok(end) => {
                info!(
                    "episode over: {:?}, kills {} losses {}, {} frames",
                    end.result, end.score.kills, end.score.losses, end.frames
                );
                ends.push(end);
            }
            Err(why) => {
                warn!("episode dropped: {why}");
                dropped += 1;
            }
        }
    }
    Ok(BotReport {
        agent: name,
        episodes: ends,
        dropped_episodes: dropped,
        frames: timing.frames,
        skipped_frames: timing.skipped,
        decision_us: timing.decision.summary(),
        round_trip_us: timing.round_trip.summary(),
    })
}

/// Connects, retrying `opts.retries` times `opts.retry_ms` apart.
async fn connect(opts: &BotOptions) -> anyhow::Result<TcpStream> {
    let mut attempt = 0;
    loop {
        match TcpStream::connect(opts.connect.as_str()).await {
            Ok(s) => return Ok(s),
            Err(e) if attempt < opts.retries => {
                if attempt == 0 {
                    info!("cannot connect to {} ({e}); retrying", opts.connect);
                }
                attempt += 1;
                tokio::time::sleep(Duration::from_millis(opts.retry_ms)).await;
            }
            Err(e) => {
                return Err(e).with_context(|| {
                    format!(
                        "cannot connect to {} after {} attempts",
                        opts.connect,
                        attempt + 1
                    )
                });
            }
        }
    }
}

/// Sends `hello` and accepts `start` (whose `seed`, from the emulator, seeds the agent);
/// a server of another version is told so and refused.
async fn handshake(
    reader: &mut Reader,
    writer: &mut Writer,
    name: &str,
) -> Result<(Start, Option<u64>), HandshakeError> {
    writer.write(&Message::Hello(Hello::new(name))).await?;
    let result = accept_start(reader.read().await?);
    if let Err(e) = &result
        && !matches!(e, HandshakeError::Closed { .. } | HandshakeError::Peer(_))
    {
        let _ = writer.write(&e.to_message()).await;
    }
    result.map(|s| {
        let seed = s.seed;
        (s, seed)
    })
}

/// Plays one episode: answers every `frame` until `end`; `Err` when the connection drops.
async fn play<R: AsyncBufRead + Unpin, W: AsyncWrite + Unpin>(
    reader: &mut AsyncMessageReader<R>,
    writer: &mut AsyncMessageWriter<W>,
    agent: &mut dyn Agent,
    start: &Start,
    seed: Option<u64>,
    index: u32,
    timing: &mut Timing,
) -> Result<End, String> {
    // The agent is told the map its observations will carry (one Arc, so what the agent
    // or the map computes on first use is shared), with the goal routes of the game's unit
    // types computed before the first frame.
    let map = Arc::new(start.map.clone());
    map.prepare_goal_routes(start.unit_types.iter().map(|t| t.unit_type));
    agent.start_episode(&EpisodeInfo {
        map: &map,
        player: start.self_player,
        seed: seed.unwrap_or(0),
        index,
    });
    let mut cmds: Vec<Command> = Vec::new();
    let mut last_sent: Option<Instant> = None;
    // A line read ahead while looking for a newer frame (real time), handled next.
    let mut ahead = None;
    loop {
        let next = match ahead.take() {
            Some(n) => n,
            None => reader.read().await,
        };
        let reply = match next {
            Ok(None) => return Err("the server closed the connection mid-episode".into()),
            Err(e) => return Err(format!("reading: {e}")),
            Ok(Some(Err(e))) => {
                warn!("{e}");
                Some(e.to_message())
            }
            Ok(Some(Ok(Message::Frame(mut frame)))) => {
                if !start.lockstep {
                    // Real time: the game went on while we thought; answer the newest
                    // frame already here, not the stale ones before it.
                    while let Ok(n) = tokio::time::timeout(Duration::ZERO, reader.read()).await {
                        match n {
                            Ok(Some(Ok(Message::Frame(newer)))) => {
                                timing.skipped += 1;
                                frame = newer;
                            }
                            other => {
                                ahead = Some(other);
                                break;
                            }
                        }
                    }
                }
                if let Some(t) = last_sent.take() {
                    timing.round_trip.push(t.elapsed());
                }
                let f = frame.frame;
                let obs = observation_of(frame, start.self_player, &map);
                cmds.clear();
                let t0 = Instant::now();
                agent.act(&obs, &mut cmds);
                timing.decision.push(t0.elapsed());
                timing.frames += 1;
                let msg = Message::Commands(Commands {
                    frame: f,
                    commands: std::mem::take(&mut cmds),
                });
                if let Err(e) = writer.write(&msg).await {
                    return Err(format!("sending commands for frame {f}: {e}"));
                }
                last_sent = Some(Instant::now());
                if let Message::Commands(c) = msg {
                    cmds = c.commands;
                }
                None
            }
            Ok(Some(Ok(Message::End(end)))) => return Ok(end),
            Ok(Some(Ok(Message::Error(e)))) => {
                warn!("the server reports: {}", e.message);
                None
            }
            Ok(Some(Ok(other))) => Some(Message::error(format!(
                "line {}: unexpected `{}` message during an episode (expected `frame` or `end`); ignored",
                reader.lines(),
                other.kind()
            ))),
        };
        if let Some(m) = reply
            && let Err(e) = writer.write(&m).await
        {
            return Err(format!("sending an error: {e}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, Score};
    use crate::protocol::{FrameUpdate, GameResult, PROTOCOL_VERSION, decode_line, encode_line};

    fn start(lockstep: bool) -> Start {
        Start {
            protocol: PROTOCOL_VERSION,
            map: MapInfo::open("m", 256, 256),
            players: vec![],
            self_player: 0,
            unit_types: vec![],
            frame_rate: 23.81,
            lockstep,
            deadline_ms: None,
            seed: None,
        }
    }

    /// Feeds three frames and an `end` at once; returns the frames the bot answered.
    fn answered(lockstep: bool) -> (Vec<u32>, u64) {
        let mut input = Vec::new();
        for f in 0..3 {
            input.extend(encode_line(&Message::Frame(FrameUpdate {
                frame: f,
                units: vec![],
                score: Score::default(),
            })));
        }
        input.extend(encode_line(&Message::End(End {
            result: GameResult::Draw,
            score: Score::default(),
            frames: 3,
        })));
        let mut reader = AsyncMessageReader::new(&input[..]);
        let mut out = Vec::new();
        let mut timing = Timing::default();
        let mut agent = by_name("builtin").unwrap();
        let end = block_on(async {
            let mut writer = AsyncMessageWriter::new(&mut out);
            play(
                &mut reader,
                &mut writer,
                agent.as_mut(),
                &start(lockstep),
                None,
                0,
                &mut timing,
            )
            .await
        })
        .unwrap()
        .unwrap();
        assert_eq!(end.frames, 3);
        let frames = out
            .split(|&b| b == b'\n')
            .filter(|l| !l.is_empty())
            .map(|l| match decode_line(1, l).unwrap() {
                Message::Commands(c) => c.frame,
                m => panic!("{m:?}"),
            })
            .collect();
        (frames, timing.skipped)
    }

    #[test]
    fn lock_step_answers_every_frame_real_time_only_the_newest() {
        assert_eq!(answered(true), (vec![0, 1, 2], 0));
        assert_eq!(answered(false), (vec![2], 2));
    }
}
