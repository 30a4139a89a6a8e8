//! The relay proper: an rsbwapi `AiModule` that serves one bot in a game, or records a
//! replay. In a game it converts every frame to a `frame` message, offers it to the bot
//! without waiting, and applies whatever `commands` have arrived since the last frame
//! (late ones included: they apply on the frame they arrive in).

use crate::commands::{CommandSink, apply};
use crate::convert::{convert_units, frame_message, start_message};
use crate::link::BotLink;
use crate::live::{LiveGame, LiveSink};
use crate::map_file::write_map;
use crate::replay::{ReplayRecorder, write_replay_frame};
use crate::source::GameSource;
use qsrmicro::game::{Command, PlayerId, Score};
use qsrmicro::protocol::{Commands, End, GameResult, Message, Start};
use rsbwapi::{AiModule, Game, Unit};
use std::io::{BufWriter, Write};
use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// At most this many rejected-command errors are sent back per frame.
const MAX_ERRORS_PER_FRAME: usize = 8;

/// How the relay runs.
#[derive(Clone, Debug)]
pub struct RelayConfig {
    /// Where bots connect (127.0.0.1 unless told otherwise).
    pub listen: std::net::SocketAddr,
    /// Hold the game at its start until a bot completed the handshake.
    pub wait_for_bot: bool,
    /// Write the map (walkability, regions, starting units) here at the start.
    pub save_map: Option<PathBuf>,
    /// Replay mode: where the per-frame records go.
    pub trace_out: PathBuf,
    /// Replay mode: record only this BWAPI player.
    pub trace_player: Option<i32>,
    /// Maximum line length both ways, bytes.
    pub max_line: usize,
    /// How long a new connection may take to send `hello`.
    pub hello_timeout: Duration,
}

/// Counters reported at the end.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RelayStats {
    pub frames: u64,
    pub frames_sent: u64,
    pub commands_applied: u64,
    pub commands_rejected: u64,
    /// `commands` messages that answered an older frame than the one they were applied on.
    pub late_commands: u64,
    pub skipped_unit_types: std::collections::BTreeMap<String, usize>,
}

/// The commands to apply this frame, oldest first, and how many messages were late
/// (answered a frame before `frame - 1`, i.e. the bot took more than a frame).
pub fn gather(batches: Vec<Commands>, frame: u32) -> (Vec<Command>, u64) {
    let late = batches
        .iter()
        .filter(|b| b.frame.saturating_add(1) < frame)
        .count() as u64;
    (batches.into_iter().flat_map(|b| b.commands).collect(), late)
}

/// The relay's game logic, independent of rsbwapi: fed by any [`GameSource`] and
/// [`CommandSink`], so it runs on a live game and, in tests, on a recorded buffer.
pub struct RelayCore {
    cfg: RelayConfig,
    listener: Option<TcpListener>,
    local_addr: std::net::SocketAddr,
    self_player: PlayerId,
    bot: Option<BotLink>,
    incoming: Arc<Mutex<Option<BotLink>>>,
    score: Score,
    pub stats: RelayStats,
}

impl RelayCore {
    /// A relay listening on `cfg.listen` (bound now, so a bad address fails before the
    /// game is joined).
    pub fn new(cfg: RelayConfig) -> std::io::Result<RelayCore> {
        let listener = TcpListener::bind(cfg.listen)?;
        Ok(RelayCore {
            local_addr: listener.local_addr()?,
            cfg,
            listener: Some(listener),
            self_player: 0,
            bot: None,
            incoming: Arc::new(Mutex::new(None)),
            score: Score::default(),
            stats: RelayStats::default(),
        })
    }

    /// The address bots connect to.
    pub fn local_addr(&self) -> std::net::SocketAddr {
        self.local_addr
    }

    /// At the game's start: builds `start`, accepts bots from now on (a bot that drops
    /// can reconnect) and, if configured, waits for the first one.
    pub fn begin(&mut self, src: &impl GameSource) -> Start {
        let conv = convert_units(src);
        self.self_player = src.self_player().unwrap_or(0).clamp(0, 255) as PlayerId;
        let start = start_message(src, &conv, self.self_player);
        tracing::info!(
            "game on {} ({}×{} px), playing BWAPI player {}; {} units, skipped {:?}",
            start.map.name,
            start.map.width,
            start.map.height,
            self.self_player,
            conv.units.len(),
            conv.skipped
        );
        if let Some(listener) = self.listener.take() {
            let incoming = self.incoming.clone();
            let (timeout, max_line) = (self.cfg.hello_timeout, self.cfg.max_line);
            let s = start.clone();
            std::thread::spawn(move || {
                for stream in listener.incoming() {
                    let Ok(stream) = stream else { continue };
                    let peer = stream.peer_addr().ok();
                    match BotLink::handshake(stream, &s, timeout, max_line) {
                        Ok(link) => {
                            tracing::info!("bot `{}` connected from {peer:?}", link.hello.name);
                            *incoming.lock().unwrap_or_else(|p| p.into_inner()) = Some(link);
                        }
                        Err(e) => tracing::warn!("connection from {peer:?}: {e}"),
                    }
                }
            });
        }
        if self.cfg.wait_for_bot {
            tracing::info!("waiting for a bot on {}", self.local_addr);
            while self.take_incoming().is_none() {
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        start
    }

    /// Switches to a newly connected bot, if one is waiting.
    fn take_incoming(&mut self) -> Option<&BotLink> {
        if let Some(link) = self
            .incoming
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
            && let Some(old) = self.bot.replace(link)
        {
            old.close(Duration::ZERO);
        }
        self.bot.as_ref()
    }

    /// One game frame: offer the frame to the bot (never waiting), then apply every
    /// command that arrived since the last frame.
    pub fn step(&mut self, src: &impl GameSource, sink: &mut impl CommandSink) {
        self.stats.frames += 1;
        self.take_incoming();
        let Some(bot) = self.bot.as_ref().filter(|b| b.is_alive()) else {
            return;
        };
        let conv = convert_units(src);
        for (k, v) in &conv.skipped {
            let e = self.stats.skipped_unit_types.entry(k.clone()).or_default();
            *e = (*e).max(*v);
        }
        let frame = frame_message(src, &conv, self.score);
        let frame_no = frame.frame;
        bot.send_frame(Message::Frame(frame));
        self.stats.frames_sent += 1;
        let (cmds, late) = gather(bot.take_commands(), frame_no);
        self.stats.late_commands += late;
        let rejected = apply(
            sink,
            &cmds,
            &conv.units,
            self.self_player,
            src.map_size_px(),
        );
        self.stats.commands_applied += (cmds.len() - rejected.len()) as u64;
        self.stats.commands_rejected += rejected.len() as u64;
        for r in rejected.iter().take(MAX_ERRORS_PER_FRAME) {
            bot.send(Message::error(format!("frame {frame_no}: {r}")));
        }
    }

    /// A unit of BWAPI player `owner` was destroyed: a loss if it was the bot's, else a kill.
    pub fn unit_destroyed(&mut self, owner: i32, neutral: bool) {
        if neutral {
            return;
        }
        if owner == i32::from(self.self_player) {
            self.score.losses += 1;
        } else {
            self.score.kills += 1;
        }
    }

    /// The game is over: `end` to the bot, then close.
    pub fn finish(&mut self, winner: bool, frames: u32) {
        if let Some(bot) = self.bot.take() {
            bot.send(Message::End(End {
                result: if winner {
                    GameResult::Win
                } else {
                    GameResult::Loss
                },
                score: self.score,
                frames,
            }));
            bot.close(Duration::from_secs(2));
        }
        tracing::info!("game over: {:?}", self.stats);
    }
}

/// The rsbwapi module: [`RelayCore`] on a live game, or the replay recorder.
pub struct Relay {
    core: RelayCore,
    recorder: Option<(ReplayRecorder, BufWriter<std::fs::File>)>,
}

impl Relay {
    pub fn new(cfg: RelayConfig) -> std::io::Result<Relay> {
        Ok(Relay {
            core: RelayCore::new(cfg)?,
            recorder: None,
        })
    }

    fn record_frame(&mut self, game: &Game) {
        let Some((rec, out)) = self.recorder.as_mut() else {
            return;
        };
        for r in rec.record(&LiveGame(game)) {
            if let Err(e) = write_replay_frame(out, &r) {
                tracing::error!("writing {}: {e}", self.core.cfg.trace_out.display());
                self.recorder = None;
                return;
            }
        }
    }
}

impl AiModule for Relay {
    fn on_start(&mut self, game: &Game) {
        let src = LiveGame(game);
        let cfg = &self.core.cfg;
        if let Some(path) = &cfg.save_map {
            match write_map(&src, path) {
                Ok(m) => tracing::info!(
                    "saved map {} ({} units) to {}",
                    m.map.name,
                    m.units.len(),
                    path.display()
                ),
                Err(e) => tracing::error!("--save-map: {e:#}"),
            }
        }
        if game.is_replay() {
            match std::fs::File::create(&cfg.trace_out) {
                Ok(f) => {
                    tracing::info!("replay: recording to {}", cfg.trace_out.display());
                    self.recorder =
                        Some((ReplayRecorder::new(cfg.trace_player), BufWriter::new(f)));
                }
                Err(e) => tracing::error!("creating {}: {e}", cfg.trace_out.display()),
            }
        } else {
            self.core.begin(&src);
        }
    }

    fn on_frame(&mut self, game: &Game) {
        if game.is_replay() {
            self.core.stats.frames += 1;
            self.record_frame(game);
        } else {
            self.core.step(&LiveGame(game), &mut LiveSink(game));
        }
    }

    fn on_unit_destroy(&mut self, game: &Game, unit: Unit) {
        if !game.is_replay() {
            let owner = unit.get_player();
            self.core
                .unit_destroyed(owner.get_id() as i32, owner.is_neutral());
        }
    }

    fn on_end(&mut self, game: &Game, winner: bool) {
        if let Some((_, out)) = self.recorder.as_mut()
            && let Err(e) = out.flush()
        {
            tracing::error!("writing {}: {e}", self.core.cfg.trace_out.display());
        }
        self.core
            .finish(winner, game.get_frame_count().max(0) as u32);
    }
}
