//! The relay proper: an rsbwapi `AiModule` that serves one bot in a game, or records
//! replays as learning traces, and the game loop around it ([`run`]), which survives
//! StarCraft closing. In a game it converts every frame to a `frame` message, offers it
//! to the bot without waiting, and applies whatever `commands` have arrived since the
//! last frame (late ones included: they apply on the frame they arrive in).

use crate::commands::{CommandSink, apply};
use crate::convert::{convert_units, display_map_name, frame_message, start_message};
use crate::link::BotLink;
use crate::live::{LiveGame, LiveSink};
use crate::map_file::{default_player, write_map};
use crate::replay::{ReplayRecorder, clean_name};
use crate::source::GameSource;
use qsrmicro::game::{Command, PlayerId, Score};
use qsrmicro::protocol::{Commands, End, GameResult, Message, Start};
use rsbwapi::{AiModule, Game, Unit};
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
    /// Write the map (walkability, regions, starting units) here at the start (`{map}`
    /// in the path becomes the map's name).
    pub save_map: Option<PathBuf>,
    /// Frame limit of the saved map, frames.
    pub map_frame_limit: u32,
    /// Replay mode: the directory of the learning traces (one per player and map).
    pub trace_dir: PathBuf,
    /// Replay mode: record only this BWAPI player (and make it player 0 of the saved map).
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
        self.finish_with(
            if winner {
                GameResult::Win
            } else {
                GameResult::Loss
            },
            frames,
        );
    }

    /// The game is over with `result` (`Unfinished` when the game's pipe closed): `end`
    /// to the bot, then close.
    pub fn finish_with(&mut self, result: GameResult, frames: u32) {
        if let Some(bot) = self.bot.take() {
            bot.send(Message::End(End {
                result,
                score: self.score,
                frames,
            }));
            bot.close(Duration::from_secs(2));
        }
        tracing::info!("game over ({result:?}): {:?}", self.stats);
    }
}

/// The rsbwapi module: [`RelayCore`] on a live game, or the replay recorder.
pub struct Relay {
    core: RelayCore,
    recorder: Option<ReplayRecorder>,
    /// Whether the current game is a replay.
    replay: bool,
    /// The current game's last frame.
    last_frame: u32,
    /// Between a game's start and its end.
    in_game: bool,
    /// Games (or replays) started.
    games: u32,
    /// The replay that started was recorded before (BWAPI's `mapiteration = SEQUENCE`
    /// starts again at the folder's first replay after its last).
    come_round: bool,
}

impl Relay {
    pub fn new(cfg: RelayConfig) -> std::io::Result<Relay> {
        Ok(Relay {
            core: RelayCore::new(cfg)?,
            recorder: None,
            replay: false,
            last_frame: 0,
            in_game: false,
            games: 0,
            come_round: false,
        })
    }

    fn record_frame(&mut self, game: &Game) {
        let Some(rec) = self.recorder.as_mut() else {
            return;
        };
        if let Err(e) = rec.frame(&LiveGame(game)) {
            tracing::error!("replay not recorded: {e}");
            rec.abandon();
            self.recorder = None;
        }
    }

    /// Ends the replay's episodes (`disconnected`: cut short) and says where they went.
    fn finish_replay(&mut self, disconnected: bool) {
        let Some(mut rec) = self.recorder.take() else {
            return;
        };
        match rec.finish(disconnected) {
            Ok(eps) => {
                for e in eps {
                    tracing::info!(
                        "replay: player {} `{}`: episode {} of {} ({} frames, {} kills, {} losses, {}{})",
                        e.player,
                        e.name,
                        e.episode,
                        e.path.display(),
                        e.frames,
                        e.score.kills,
                        e.score.losses,
                        match e.winner {
                            Some(0) => "won",
                            Some(_) => "lost",
                            None => "no winner known",
                        },
                        if disconnected { ", cut short" } else { "" }
                    );
                }
            }
            Err(e) => tracing::error!("replay not recorded: {e}"),
        }
    }

    /// The game ended without BWAPI's end event (its pipe closed: StarCraft quit or
    /// crashed): `end` (`unfinished`) to the bot, or the replay's episodes kept and
    /// marked cut short (`disconnected`).
    pub fn cut_short(&mut self) {
        if !self.in_game {
            return;
        }
        self.in_game = false;
        if self.replay {
            self.finish_replay(true);
        } else {
            self.core
                .finish_with(GameResult::Unfinished, self.last_frame);
        }
    }
}

/// `--save-map`'s path for map `name`: `{map}` in it becomes the map's name (file-name
/// safe), so a folder of replays on several maps saves each map once.
pub fn map_path(path: &std::path::Path, name: &str) -> PathBuf {
    PathBuf::from(path.to_string_lossy().replace("{map}", &clean_name(name)))
}

/// How one step of the game loop went.
pub enum Step {
    Ok,
    /// rsbwapi panicked because the game's pipe closed (StarCraft quit or crashed).
    PipeClosed,
    /// Some other panic, to be passed on once the bot has its `end`.
    Panicked(Box<dyn std::any::Any + Send>),
}

/// Whether a panic payload is rsbwapi's `Pipe closed while reading/writing`.
pub fn is_pipe_closed(payload: &(dyn std::any::Any + Send)) -> bool {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .is_some_and(|m| m.starts_with("Pipe closed"))
}

/// Runs one step of the game loop, catching rsbwapi's panics.
pub fn guard(step: impl FnOnce()) -> Step {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(step)) {
        Ok(()) => Step::Ok,
        Err(p) if is_pipe_closed(p.as_ref()) => Step::PipeClosed,
        Err(p) => Step::Panicked(p),
    }
}

/// Runs the relay on the BWAPI server it finds: one game, or replay after replay (BWAPI
/// starts the next with `auto_restart`) until StarCraft closes or a replay recorded
/// before comes again. rsbwapi panics when the
/// game's pipe closes; that panic is caught here and ends the game cleanly
/// ([`Relay::cut_short`]: the bot gets `end`) instead of killing the relay.
pub fn run(mut relay: Relay) {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !is_pipe_closed(info.payload()) {
            previous(info);
        }
    }));
    let mut client = rsbwapi::client::Client::default();
    loop {
        match guard(|| client.update(&mut relay)) {
            Step::Ok => {}
            Step::PipeClosed => {
                tracing::warn!("the game's pipe closed: StarCraft is gone");
                relay.cut_short();
                return;
            }
            Step::Panicked(p) => {
                relay.cut_short();
                std::panic::resume_unwind(p);
            }
        }
        let in_game = client.get_game().is_in_game();
        if relay.in_game && !in_game {
            // The game was left without its end event.
            relay.cut_short();
        }
        if !in_game && relay.games > 0 && !relay.replay {
            return;
        }
        if relay.come_round {
            tracing::info!("every replay of the folder is recorded; stopping");
            return;
        }
    }
}

impl AiModule for Relay {
    fn on_start(&mut self, game: &Game) {
        let src = LiveGame(game);
        self.in_game = true;
        self.games += 1;
        self.replay = game.is_replay();
        self.last_frame = 0;
        let cfg = &self.core.cfg;
        if let Some(path) = &cfg.save_map {
            let path = &map_path(path, &display_map_name(&src));
            match cfg
                .trace_player
                .or_else(|| default_player(&src))
                .ok_or_else(|| anyhow::anyhow!("no player has units qsrmicro models"))
                .and_then(|p| write_map(&src, p, cfg.map_frame_limit, path))
            {
                Ok(m) => tracing::info!(
                    "saved map {} (BWAPI player {} as player 0; {} + {} units) to {}",
                    m.file.name,
                    m.player,
                    m.file.players[0].units.len(),
                    m.file.players[1].units.len(),
                    path.display()
                ),
                Err(e) => tracing::error!("--save-map: {e:#}"),
            }
        }
        if self.replay {
            let mut rec = ReplayRecorder::new(&cfg.trace_dir, cfg.trace_player);
            match rec.begin(&src) {
                Ok(begun) => {
                    for p in &begun.already {
                        tracing::info!("replay: already in {}, not recorded again", p.display());
                    }
                    for p in &begun.recording {
                        tracing::info!("replay: recording to {}", p.display());
                    }
                    // Every trace held it: the folder of replays has come round.
                    self.come_round = begun.recording.is_empty() && !begun.already.is_empty();
                    if rec.recording() {
                        self.recorder = Some(rec);
                    }
                }
                Err(e) => tracing::error!("replay not recorded: {e}"),
            }
        } else {
            self.core.begin(&src);
        }
    }

    fn on_frame(&mut self, game: &Game) {
        self.last_frame = game.get_frame_count().max(0) as u32;
        if game.is_replay() {
            self.core.stats.frames += 1;
            self.record_frame(game);
        } else {
            self.core.step(&LiveGame(game), &mut LiveSink(game));
        }
    }

    fn on_unit_destroy(&mut self, game: &Game, unit: Unit) {
        let owner = unit.get_player();
        let (id, neutral) = (owner.get_id() as i32, owner.is_neutral());
        if game.is_replay() {
            if let Some(rec) = self.recorder.as_mut() {
                rec.unit_destroyed(id, neutral);
            }
        } else {
            self.core.unit_destroyed(id, neutral);
        }
    }

    fn on_player_left(&mut self, game: &Game, player: rsbwapi::Player) {
        if let Some(rec) = self.recorder.as_mut() {
            rec.player_left(player.get_id() as i32, game.get_frame_count().max(0) as u32);
        }
    }

    fn on_end(&mut self, game: &Game, winner: bool) {
        self.in_game = false;
        if self.replay {
            self.finish_replay(false);
        } else {
            self.core
                .finish(winner, game.get_frame_count().max(0) as u32);
        }
    }
}
