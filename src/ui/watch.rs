//! `qsrmicro ui --watch TRACE`: a recorded trace (expert, learned or human) replayed to
//! the page as the observed player saw it — `start`, then its frames at the chosen speed,
//! with pause, and `seek` for the timeline; the commands each frame recorded go along as
//! `orders` events, so the page shows where the player's orders went.

use super::messages::{ClientMessage, UiEvent, UiRequest, UiState};
use super::session::Session;
use crate::game::{FRAMES_PER_SECOND, UnitType};
use crate::net::convert::frame_of;
use crate::protocol::{Message, PROTOCOL_VERSION, PlayerInfo, Start};
use crate::trace::Trace;
use std::time::Instant;
use tokio::time::sleep_until;

/// The `start` message of a trace: its map, the unit types its frames show.
pub fn start_of_trace(t: &Trace) -> Start {
    let types: Vec<UnitType> = t
        .episodes
        .iter()
        .flat_map(|e| &e.frames)
        .flat_map(|f| f.obs.own.iter().chain(&f.obs.enemies))
        .map(|u| u.unit_type)
        .collect();
    let h = &t.header;
    Start {
        protocol: PROTOCOL_VERSION,
        map: h.map_info.clone(),
        players: (0..2u8)
            .map(|p| PlayerInfo {
                id: p,
                name: if p == h.player {
                    h.agent.clone()
                } else {
                    "opponent".to_string()
                },
                race: None,
            })
            .collect(),
        self_player: h.player,
        unit_types: Start::unit_types_of(types),
        frame_rate: FRAMES_PER_SECOND,
        lockstep: false,
        deadline_ms: None,
        seed: None,
    }
}

impl Session {
    fn watch_state(&self, t: &Trace, ep: usize) -> UiEvent {
        UiEvent::State(UiState {
            mode: "watch",
            map: t.header.map.clone(),
            maps: vec![t.header.map.clone()],
            speed: self.speed,
            paused: self.paused,
            lockstep: false,
            episode: t.episodes[ep].episode,
            player: t.header.agent.clone(),
            recording: None,
            noise: None,
            noise_next: None,
            commands: Vec::new(),
            waves: Vec::new(),
            frame_limit: t.episodes[ep].frames.len() as u32,
        })
    }

    async fn watch_begin(
        &mut self,
        t: &Trace,
        start: &Start,
        ep: usize,
        frame: usize,
    ) -> Result<(), String> {
        self.send_msg(&Message::Start(start.clone())).await?;
        let state = self.watch_state(t, ep);
        self.send_event(&state).await?;
        self.send_event(&UiEvent::Timeline {
            episode: ep as u32,
            frame: frame as u32,
            lengths: t.episodes.iter().map(|e| e.frames.len() as u32).collect(),
        })
        .await
    }

    /// Replays `t` until the connection closes.
    pub(super) async fn watch(&mut self, t: &Trace) -> anyhow::Result<()> {
        let start = start_of_trace(t);
        let (mut ep, mut i) = (0usize, 0usize);
        if self.watch_begin(t, &start, ep, i).await.is_err() {
            return Ok(());
        }
        let mut next_tick = Instant::now() + self.period();
        loop {
            let frames = &t.episodes[ep].frames;
            let at_end = i >= frames.len();
            if at_end && ep + 1 < t.episodes.len() {
                ep += 1;
                i = 0;
                if self.watch_begin(t, &start, ep, i).await.is_err() {
                    return Ok(());
                }
                continue;
            }
            if !at_end {
                let rec = &frames[i];
                if self
                    .send_msg(&Message::Frame(frame_of(&rec.obs)))
                    .await
                    .is_err()
                {
                    return Ok(());
                }
                if !rec.commands.is_empty() {
                    let orders = UiEvent::Orders {
                        frame: rec.obs.frame,
                        commands: rec.commands.clone(),
                    };
                    if self.send_event(&orders).await.is_err() {
                        return Ok(());
                    }
                }
            }
            // Wait for the next tick (or, paused or at the end, for a request).
            let mut jump: Option<(usize, usize)> = None;
            loop {
                let incoming = if self.paused || at_end {
                    self.recv().await
                } else {
                    tokio::select! {
                        m = self.recv() => m,
                        _ = sleep_until(next_tick.into()) => break,
                    }
                };
                let reply = match incoming {
                    None => return Ok(()),
                    Some(Err(e)) => Some(e),
                    Some(Ok(ClientMessage::Ui(UiRequest::Speed { factor }))) => {
                        self.speed = factor;
                        next_tick = next_tick.min(Instant::now() + self.period());
                        let s = self.watch_state(t, ep);
                        let _ = self.send_event(&s).await;
                        None
                    }
                    Some(Ok(ClientMessage::Ui(UiRequest::Pause { paused }))) => {
                        if self.paused && !paused {
                            next_tick = Instant::now() + self.period();
                        }
                        self.paused = paused;
                        let s = self.watch_state(t, ep);
                        let _ = self.send_event(&s).await;
                        None
                    }
                    Some(Ok(ClientMessage::Ui(UiRequest::Seek { episode, frame }))) => {
                        match t.episodes.get(episode as usize) {
                            Some(e) => {
                                let f = (frame as usize).min(e.frames.len().saturating_sub(1));
                                jump = Some((episode as usize, f));
                                break;
                            }
                            None => Some(format!(
                                "line {}: `seek` to episode {episode}, but the trace has {} episodes",
                                self.line,
                                t.episodes.len()
                            )),
                        }
                    }
                    Some(Ok(ClientMessage::Ui(UiRequest::Restart {}))) => {
                        jump = Some((0, 0));
                        break;
                    }
                    Some(Ok(ClientMessage::Ui(UiRequest::Map { .. }))) => Some(format!(
                        "line {}: watching a trace: its map is the only one",
                        self.line
                    )),
                    Some(Ok(ClientMessage::Ui(UiRequest::Noise { .. }))) => Some(format!(
                        "line {}: watching a trace: no commands are played, so none is perturbed",
                        self.line
                    )),
                    Some(Ok(ClientMessage::Protocol(Message::Commands(_)))) => Some(format!(
                        "line {}: watching a trace: commands are not played",
                        self.line
                    )),
                    Some(Ok(ClientMessage::Protocol(Message::Error(_)))) => None,
                    Some(Ok(ClientMessage::Protocol(other))) => Some(format!(
                        "line {}: unexpected `{}` message while watching; ignored",
                        self.line,
                        other.kind()
                    )),
                };
                if let Some(text) = reply
                    && self.send_error(text).await.is_err()
                {
                    return Ok(());
                }
            }
            match jump {
                Some((e, f)) => {
                    let changed = e != ep;
                    ep = e;
                    i = f;
                    if changed {
                        if self.watch_begin(t, &start, ep, i).await.is_err() {
                            return Ok(());
                        }
                    } else {
                        let tl = UiEvent::Timeline {
                            episode: ep as u32,
                            frame: i as u32,
                            lengths: t.episodes.iter().map(|e| e.frames.len() as u32).collect(),
                        };
                        let _ = self.send_event(&tl).await;
                    }
                    next_tick = Instant::now() + self.period();
                }
                None => {
                    i += 1;
                    next_tick += self.period();
                    let now = Instant::now();
                    if next_tick < now {
                        next_tick = now + self.period();
                    }
                }
            }
        }
    }
}
