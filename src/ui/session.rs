//! One `/ws` connection playing: the handshake of the wire protocol (`hello` → `start`),
//! then episode after episode of [`Game`] stepped by the server at the chosen speed
//! (factor × 23.81 frames/s, paused, or lock-step for bots that want `serve`'s timing).
//! The client plays player 0 (a person in the page, or any bot); the map's opponent
//! agent plays player 1 here. Commands that arrive between two game frames are applied
//! on the next one, oldest first, and recorded with that frame.
//!
//! With DART noise (`ui --noise`, or the page's `noise` message, from the next episode
//! on) the client's commands are perturbed by [`Perturber`] before they are played, as
//! `record --noise` perturbs an agent's, seeded by the episode's seed; the trace records
//! the commands as the client gave them.

use super::App;
use super::messages::{
    ClientMessage, NoiseState, UiEvent, UiRequest, UiState, decode_client, encode_event,
};
use crate::agents::by_name;
use crate::game::{Command, FRAMES_PER_SECOND, Observation};
use crate::net::convert::{frame_of, start_of};
use crate::protocol::{Commands, End, GameResult, Message, check_hello};
use crate::run::Game;
use crate::run::perturb::{Noise, Perturber};
use crate::sim::{EpisodeResult, Scenario, Scoring};
use crate::trace::{EpisodeEnd, FrameRecord};
use axum::extract::ws::{Message as WsMessage, WebSocket};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::time::{sleep_until, timeout};
use tracing::{info, warn};

/// The command types the emulator accepts; the page greys the hotkey of any other and says
/// "not available". A new `Command` variant is one more entry.
pub const COMMAND_TYPES: &[&str] = &["move", "attack", "stop", "attack_move", "hold", "patrol"];

/// How a connection asked to play (`/ws?ui=1&lockstep=1&map=NAME&speed=F`).
#[derive(Clone, Debug, Default, serde::Deserialize)]
pub struct Params {
    /// A page: it also gets the UI's own events and stays for the next episode.
    #[serde(default)]
    pub ui: Option<u8>,
    /// Wait for each frame's `commands` (up to the deadline) instead of real time.
    #[serde(default)]
    pub lockstep: Option<u8>,
    /// The map to start on (default: the server's).
    #[serde(default)]
    pub map: Option<String>,
    /// The speed to start at, factor of Fastest.
    #[serde(default)]
    pub speed: Option<f64>,
}

/// How an episode stopped.
enum Leave {
    Finished(EpisodeResult),
    Restart,
    Map(String),
    Closed(String),
}

/// What the connection is set to.
pub(super) struct Session {
    pub(super) ws: WebSocket,
    pub(super) app: Arc<App>,
    pub(super) ui: bool,
    pub(super) speed: f64,
    pub(super) paused: bool,
    lockstep: bool,
    map: String,
    name: String,
    /// DART noise for the episodes to come (a `noise` message changes it).
    noise: Option<Noise>,
    /// DART noise of the episode in progress, fixed when it starts.
    episode_noise: Option<Noise>,
    /// Client messages read so far (the `line` of error messages).
    pub(super) line: u64,
}

/// Plays on one connection until it closes (a bot: after its episode ends).
pub async fn run(ws: WebSocket, app: Arc<App>, params: Params, peer: String) {
    let map = params
        .map
        .clone()
        .filter(|m| app.catalogue.get(m).is_some())
        .unwrap_or_else(|| app.catalogue.default_map().name().to_string());
    let mut s = Session {
        ws,
        ui: params.ui.unwrap_or(0) != 0,
        speed: params.speed.unwrap_or(app.speed).clamp(
            super::messages::SPEED_RANGE.0,
            super::messages::SPEED_RANGE.1,
        ),
        paused: false,
        lockstep: params.lockstep.unwrap_or(0) != 0,
        map,
        name: String::new(),
        noise: app.noise,
        episode_noise: None,
        line: 0,
        app,
    };
    if let Some(m) = &params.map
        && s.app.catalogue.get(m).is_none()
    {
        let _ = s
            .send_error(format!(
                "unknown map `{m}` (known: {})",
                s.app.catalogue.names().join(", ")
            ))
            .await;
        let _ = s.ws.send(WsMessage::Close(None)).await;
        return;
    }
    match s.handshake().await {
        Ok(name) => s.name = name,
        Err(why) => {
            warn!("{peer}: refused: {why}");
            let _ = s.send_error(why).await;
            let _ = s.ws.send(WsMessage::Close(None)).await;
            return;
        }
    }
    if let Some(trace) = s.app.watch.clone() {
        info!("{peer}: `{}` watches", s.name);
        if let Err(e) = s.watch(&trace).await {
            warn!("{peer}: {e}");
        }
        let _ = s.ws.send(WsMessage::Close(None)).await;
        return;
    }
    info!("{peer}: `{}` plays", s.name);
    if let Err(e) = s.play_on(&peer).await {
        warn!("{peer}: {e}");
        let _ = s.send_error(format!("the server failed: {e}")).await;
    }
    let _ = s.ws.send(WsMessage::Close(None)).await;
}

impl Session {
    pub(super) async fn send_text(&mut self, text: String) -> Result<(), String> {
        self.ws
            .send(WsMessage::Text(text.into()))
            .await
            .map_err(|e| format!("sending: {e}"))
    }

    pub(super) async fn send_msg(&mut self, m: &Message) -> Result<(), String> {
        let mut line = crate::protocol::encode_line(m);
        line.pop();
        self.send_text(String::from_utf8_lossy(&line).into_owned())
            .await
    }

    pub(super) async fn send_error(&mut self, text: String) -> Result<(), String> {
        self.send_msg(&Message::error(text)).await
    }

    pub(super) async fn send_event(&mut self, e: &UiEvent) -> Result<(), String> {
        if !self.ui {
            return Ok(());
        }
        self.send_text(encode_event(e)).await
    }

    /// The next client message: `None` when the connection is gone; a bad one decodes to
    /// the text of its `error` answer.
    pub(super) async fn recv(&mut self) -> Option<Result<ClientMessage, String>> {
        loop {
            let m = match self.ws.recv().await? {
                Ok(m) => m,
                Err(_) => return None,
            };
            match m {
                WsMessage::Text(t) => {
                    self.line += 1;
                    if t.trim().is_empty() {
                        continue;
                    }
                    return Some(decode_client(self.line, t.as_bytes()));
                }
                WsMessage::Binary(_) => {
                    self.line += 1;
                    return Some(Err(format!(
                        "line {}: a binary message; messages are JSON text, one per text message",
                        self.line
                    )));
                }
                WsMessage::Close(_) => return None,
                WsMessage::Ping(_) | WsMessage::Pong(_) => continue,
            }
        }
    }

    /// Reads the client's `hello` (within the handshake timeout) and checks its version.
    async fn handshake(&mut self) -> Result<String, String> {
        let wait = Duration::from_millis(self.app.handshake_timeout_ms);
        match timeout(wait, self.recv()).await {
            Err(_) => Err(format!(
                "handshake: no `hello` within {} ms",
                self.app.handshake_timeout_ms
            )),
            Ok(None) => Err("handshake: the connection closed before `hello`".into()),
            Ok(Some(Err(e))) => Err(format!("handshake: {e}")),
            Ok(Some(Ok(ClientMessage::Protocol(Message::Hello(h))))) => {
                check_hello(&h).map_err(|e| e.to_string())?;
                Ok(h.name)
            }
            Ok(Some(Ok(other))) => Err(format!(
                "handshake: the first message must be `hello`, got `{}`",
                kind_of(&other)
            )),
        }
    }

    fn state(&self, episode: u32, s: &Scenario) -> UiEvent {
        let rec = self.app.recording.lock().unwrap_or_else(|p| p.into_inner());
        let limit = s.file().end.frame_limit;
        UiEvent::State(UiState {
            mode: if self.app.spectate.is_some() {
                "spectate"
            } else {
                "play"
            },
            map: s.name().to_string(),
            maps: self.app.catalogue.names(),
            speed: self.speed,
            paused: self.paused,
            lockstep: self.lockstep,
            episode,
            player: match &self.app.spectate {
                Some(agent) => agent.clone(),
                None => rec.player().to_string(),
            },
            recording: rec
                .path_of(s.name(), self.episode_noise.as_ref())
                .map(|p| p.display().to_string()),
            noise: self.episode_noise.as_ref().map(NoiseState::of),
            noise_next: self.noise.as_ref().map(NoiseState::of),
            commands: COMMAND_TYPES.to_vec(),
            waves: super::catalogue::spawn_frames(s, limit),
            frame_limit: limit,
        })
    }

    /// Episodes until the connection closes (a bot's: one).
    async fn play_on(&mut self, peer: &str) -> anyhow::Result<()> {
        loop {
            let Some(s) = self.app.catalogue.get(&self.map).cloned() else {
                anyhow::bail!("map `{}` is gone", self.map);
            };
            // Never with a spectated agent: `ui` refuses `--noise` with `--spectate`, and
            // `set_noise` a `noise` message.
            self.episode_noise = self.noise;
            let noise = self.episode_noise;
            let (index, seed) = self.app.lock_recording().begin(&s, noise.as_ref())?;
            let mut game = Game::new(&s, seed);
            let mut perturber = noise.map(|n| Perturber::new(n, seed));
            let leave = self
                .episode(&s, &mut game, index, perturber.as_mut())
                .await?;
            let ep = game.episode();
            let (end, shown) = match &leave {
                Leave::Finished(r) => (EpisodeEnd::finished(index, r), result_of(&s, r)),
                _ => (
                    EpisodeEnd {
                        episode: index,
                        seed,
                        frames: ep.frame(),
                        score: vec![ep.score(0), ep.score(1)],
                        winner: None,
                        score_value: match s.scoring() {
                            Scoring::Kills => ep.score(0).kills as f64,
                            Scoring::WinLoss => 0.0,
                        },
                        disconnected: true,
                    },
                    None,
                ),
            };
            let shown_name = shown.map_or("left", result_name);
            self.app
                .lock_recording()
                .finish(&s, noise.as_ref(), &end, shown_name)?;
            let turned = perturber.map_or(String::new(), |p| {
                format!(
                    "; {} of {} point commands perturbed ({})",
                    p.turned,
                    p.points,
                    noise.map_or(String::new(), |n| n.describe())
                )
            });
            info!(
                "{peer}: episode {index} on {} ended ({shown_name}) after {} frames{turned}",
                s.name(),
                end.frames
            );
            match leave {
                Leave::Finished(r) => {
                    let _ = self
                        .send_msg(&Message::End(End {
                            result: result_of(&s, &r).unwrap_or(GameResult::Draw),
                            score: r.score[0],
                            frames: r.frames,
                        }))
                        .await;
                    let scores = self.app.lock_recording().scores().to_vec();
                    let _ = self.send_event(&UiEvent::Scores { episodes: scores }).await;
                    if !self.ui || !self.between_episodes().await {
                        return Ok(());
                    }
                }
                Leave::Restart => {}
                Leave::Map(m) => self.map = m,
                Leave::Closed(why) => {
                    info!("{peer}: left: {why}");
                    return Ok(());
                }
            }
        }
    }

    /// After an `end`: waits for the page's `restart` or `map`; false when it closes.
    async fn between_episodes(&mut self) -> bool {
        loop {
            let m = match self.recv().await {
                None => return false,
                Some(m) => m,
            };
            match m {
                Ok(ClientMessage::Ui(UiRequest::Restart {})) => return true,
                Ok(ClientMessage::Ui(UiRequest::Map { name })) => {
                    if self.app.catalogue.get(&name).is_some() {
                        self.map = name;
                        return true;
                    }
                    let _ = self.send_error(self.unknown_map(&name)).await;
                }
                Ok(ClientMessage::Ui(UiRequest::Speed { factor })) => self.speed = factor,
                Ok(ClientMessage::Ui(UiRequest::Pause { paused })) => self.paused = paused,
                Ok(ClientMessage::Ui(UiRequest::Noise { noise })) => {
                    if let Some(e) = self.set_noise(noise) {
                        let _ = self.send_error(e).await;
                    }
                }
                // Answers to the last frame, sent before the `end` arrived.
                Ok(ClientMessage::Protocol(Message::Commands(_))) => {}
                Ok(other) => {
                    let text = format!(
                        "line {}: unexpected `{}` message between episodes (expected `restart` or `map`); ignored",
                        self.line,
                        kind_of(&other)
                    );
                    let _ = self.send_error(text).await;
                }
                Err(e) => {
                    let _ = self.send_error(e).await;
                }
            }
        }
    }

    /// Takes a `noise` request for the next episodes; the text of the `error` to answer
    /// when it cannot be taken (spectating: no person's commands to perturb).
    fn set_noise(&mut self, noise: Option<NoiseState>) -> Option<String> {
        if self.app.spectate.is_some() {
            return Some(format!(
                "line {}: `noise` perturbs a player's commands, but this game is spectated (an agent plays player 0); ignored",
                self.line
            ));
        }
        self.noise = noise.map(|n| n.noise());
        None
    }

    fn unknown_map(&self, name: &str) -> String {
        format!(
            "line {}: unknown map `{name}` (known: {})",
            self.line,
            self.app.catalogue.names().join(", ")
        )
    }

    pub(super) fn period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / (FRAMES_PER_SECOND * self.speed))
    }

    /// Plays one episode, the client's commands perturbed by `noise` when it is given;
    /// `Err` only for the server's own failures (the trace file).
    async fn episode(
        &mut self,
        s: &Scenario,
        game: &mut Game<'_>,
        index: u32,
        mut noise: Option<&mut Perturber>,
    ) -> anyhow::Result<Leave> {
        let deadline_ms = self.app.deadline_ms;
        let mut start = start_of(s, 0, s.opponent(), self.lockstep.then_some(deadline_ms));
        start.seed = Some(game.info(0).seed);
        start.players[0].name = self.name.clone();
        if let Err(e) = self.send_msg(&Message::Start(start)).await {
            return Ok(Leave::Closed(e));
        }
        let state = self.state(index, s);
        if let Err(e) = self.send_event(&state).await {
            return Ok(Leave::Closed(e));
        }
        let mut opponent = by_name(s.opponent())?;
        opponent.start_episode(&game.info(1));
        // Spectating: an agent plays player 0 here and the client only watches.
        let mut player = match &self.app.spectate {
            Some(spec) => {
                let mut a = by_name(spec)?;
                a.start_episode(&game.info(0));
                // A page draws the agent's decisions (a learned agent's overlay); a plain
                // client gets none, and the agent then keeps none.
                a.set_explaining(self.ui);
                Some(a)
            }
            None => None,
        };
        let mut obs = [Observation::default(), Observation::default()];
        let mut theirs: Vec<Command> = Vec::new();
        let mut mine: Vec<Command> = Vec::new();
        // With noise: `mine` perturbed, what is played (`mine` is recorded).
        let mut played: Vec<Command> = Vec::new();
        let mut next_tick = Instant::now() + self.period();
        loop {
            if let Some(r) = game.result() {
                return Ok(Leave::Finished(r));
            }
            let f = game.episode().frame();
            game.observe_into(0, &mut obs[0]);
            game.observe_into(1, &mut obs[1]);
            if let Err(e) = self.send_msg(&Message::Frame(frame_of(&obs[0]))).await {
                return Ok(Leave::Closed(e));
            }
            let sent = Instant::now();
            theirs.clear();
            opponent.act(&obs[1], &mut theirs);
            let mut answered = player.is_some();
            if let Some(a) = player.as_mut() {
                a.act(&obs[0], &mut mine);
                if !a.decisions().is_empty() {
                    let e = UiEvent::Decisions {
                        frame: f,
                        decisions: a.decisions().to_vec(),
                    };
                    if let Err(e) = self.send_event(&e).await {
                        return Ok(Leave::Closed(e));
                    }
                }
            }
            loop {
                let wake = if self.paused {
                    None
                } else if self.lockstep {
                    match (answered, self.app.spectate.is_some()) {
                        (true, false) => break,
                        // Spectating: the agent has acted; read what the client has sent
                        // already (a refused order, a pause) and wait for nothing more.
                        (true, true) => Some(Instant::now()),
                        _ => Some(sent + Duration::from_millis(deadline_ms as u64)),
                    }
                } else {
                    Some(next_tick)
                };
                let incoming = match wake {
                    None => self.recv().await,
                    Some(t) => tokio::select! {
                        // A message already there is read before the clock is looked at.
                        biased;
                        m = self.recv() => m,
                        _ = sleep_until(t.into()) => break,
                    },
                };
                let reply = match incoming {
                    None => return Ok(Leave::Closed("the connection closed".into())),
                    Some(Err(e)) => Some(e),
                    Some(Ok(ClientMessage::Protocol(Message::Commands(c))))
                        if self.app.spectate.is_some() =>
                    {
                        // The agent plays player 0; a spectator's orders would steer it.
                        Some(format!(
                            "line {}: `commands` for frame {}, but this game is spectated (an agent plays player 0); ignored",
                            self.line, c.frame
                        ))
                    }
                    Some(Ok(ClientMessage::Protocol(Message::Commands(Commands {
                        frame,
                        commands,
                    }))))
                        if frame <= f =>
                    {
                        mine.extend(commands);
                        answered |= frame == f;
                        None
                    }
                    Some(Ok(ClientMessage::Protocol(Message::Commands(c)))) => Some(format!(
                        "line {}: `commands` for frame {}, but the game is at frame {f}; ignored",
                        self.line, c.frame
                    )),
                    Some(Ok(ClientMessage::Protocol(Message::Error(e)))) => {
                        warn!("the client reports: {}", e.message);
                        None
                    }
                    Some(Ok(ClientMessage::Protocol(other))) => Some(format!(
                        "line {}: unexpected `{}` message during an episode (expected `commands`); ignored",
                        self.line,
                        other.kind()
                    )),
                    Some(Ok(ClientMessage::Ui(req))) => match req {
                        UiRequest::Restart {} => return Ok(Leave::Restart),
                        UiRequest::Map { name } if self.app.catalogue.get(&name).is_some() => {
                            return Ok(Leave::Map(name));
                        }
                        UiRequest::Map { name } => Some(self.unknown_map(&name)),
                        UiRequest::Speed { factor } => {
                            self.speed = factor;
                            next_tick = next_tick.min(Instant::now() + self.period());
                            let state = self.state(index, s);
                            let _ = self.send_event(&state).await;
                            None
                        }
                        UiRequest::Pause { paused } => {
                            if self.paused && !paused {
                                next_tick = Instant::now() + self.period();
                            }
                            self.paused = paused;
                            let state = self.state(index, s);
                            let _ = self.send_event(&state).await;
                            None
                        }
                        UiRequest::Noise { noise } => {
                            let e = self.set_noise(noise);
                            if e.is_none() {
                                let state = self.state(index, s);
                                let _ = self.send_event(&state).await;
                            }
                            e
                        }
                        UiRequest::Seek { .. } => Some(format!(
                            "line {}: `seek` is for watching a trace; this game is played live",
                            self.line
                        )),
                    },
                };
                if let Some(text) = reply
                    && let Err(e) = self.send_error(text).await
                {
                    return Ok(Leave::Closed(e));
                }
            }
            let noise_now = self.episode_noise;
            self.app.lock_recording().frame(
                s,
                noise_now.as_ref(),
                &FrameRecord {
                    episode: index,
                    obs: obs[0].clone(),
                    commands: mine.clone(),
                },
            )?;
            match noise.as_deref_mut() {
                Some(p) => {
                    played.clone_from(&mine);
                    p.apply(&obs[0], &mut played);
                    game.step([&played, &theirs]);
                }
                None => game.step([&mine, &theirs]),
            }
            mine.clear();
            if !self.lockstep {
                // Keep the schedule; after a stall, start it again from now.
                next_tick += self.period();
                let now = Instant::now();
                if next_tick < now {
                    next_tick = now + self.period();
                }
            }
        }
    }
}

/// The protocol's result of a finished episode for player 0.
fn result_of(s: &Scenario, r: &EpisodeResult) -> Option<GameResult> {
    Some(match r.winner {
        Some(0) => GameResult::Win,
        Some(_) => GameResult::Loss,
        None if r.frames >= s.file().end.frame_limit => GameResult::Unfinished,
        None => GameResult::Draw,
    })
}

fn result_name(r: GameResult) -> &'static str {
    match r {
        GameResult::Win => "win",
        GameResult::Loss => "loss",
        GameResult::Draw => "draw",
        GameResult::Unfinished => "unfinished",
    }
}

fn kind_of(m: &ClientMessage) -> String {
    match m {
        ClientMessage::Protocol(p) => p.kind().to_string(),
        ClientMessage::Ui(u) => serde_json::to_value(u)
            .ok()
            .and_then(|v| v.get("type").and_then(|t| t.as_str()).map(str::to_string))
            .unwrap_or_default(),
    }
}
