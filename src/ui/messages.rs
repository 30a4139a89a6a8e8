//! The browser UI's additions to the wire protocol (`bridge/PROTOCOL.md`, "The browser
//! UI's additions"): what the page asks of the game (speed, pause, restart, another map,
//! DART noise, the watch timeline) and what the server tells only a page (its state, the
//! scores).
//! A client's text message is one of these or a protocol message; anything else gets an
//! `error` naming what was wrong, and the session goes on.

use crate::protocol::{DecodeError, MESSAGE_TYPES, Message, decode_line};
use crate::run::perturb::Noise;
use serde::{Deserialize, Serialize};

/// Game speeds a client may ask for, as factors of BW's Fastest (23.81 frames/s): from
/// BW's Slowest-like 0.25 to 16 (above 1 is faster than BW plays, for watching and tests).
pub const SPEED_RANGE: (f64, f64) = (0.25, 16.0);

/// The `"type"` tags of the UI's client messages.
pub const UI_TYPES: &[&str] = &["speed", "pause", "restart", "map", "noise", "seek"];

/// What a page asks of the game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum UiRequest {
    /// Play at `factor` × Fastest (see [`SPEED_RANGE`]).
    Speed { factor: f64 },
    /// Stop or resume the game clock (orders given while paused apply on the next frame).
    Pause { paused: bool },
    /// End the episode now (it is kept, marked as left early) and start the next one.
    Restart {},
    /// End the episode now and play the next one on map `name` (one of `state.maps`).
    Map { name: String },
    /// DART from the next episode on: `Some`, each move, attack-move and patrol point the
    /// client gives is turned about its unit with probability `p` by up to ±`turn`
    /// degrees before it is played (the trace keeps the one given); `None`, played as
    /// given. On the wire `{"type":"noise","on":true,"p":0.2,"turn":90}` or `"on":false`.
    Noise { noise: Option<NoiseState> },
    /// Watching: jump to frame `frame` of episode `episode` of the trace.
    Seek { episode: u32, frame: u32 },
}

/// One client text message: a protocol message or a UI request.
#[derive(Clone, Debug, PartialEq)]
pub enum ClientMessage {
    Protocol(Message),
    Ui(UiRequest),
}

/// Decodes client message number `line` (from 1). Errors are the text of the `error`
/// message to send back: the message number, the type and the field that was wrong.
pub fn decode_client(line: u64, bytes: &[u8]) -> Result<ClientMessage, String> {
    #[derive(Deserialize)]
    struct Tag<'a> {
        #[serde(rename = "type", borrow)]
        kind: std::borrow::Cow<'a, str>,
    }
    let ui = serde_json::from_slice::<Tag>(bytes)
        .ok()
        .filter(|t| UI_TYPES.contains(&t.kind.as_ref()))
        .map(|t| t.kind.into_owned());
    if let Some(kind) = ui {
        // Each type's fields as a plain struct, so an error names the field (an
        // internally tagged enum buffers the message and loses the path).
        fn body<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, (String, String)> {
            let de = &mut serde_json::Deserializer::from_slice(bytes);
            serde_path_to_error::deserialize(de)
                .map_err(|e| (e.path().to_string(), e.inner().to_string()))
        }
        #[derive(Deserialize)]
        struct SpeedBody {
            factor: f64,
        }
        #[derive(Deserialize)]
        struct PauseBody {
            paused: bool,
        }
        #[derive(Deserialize)]
        struct MapBody {
            name: String,
        }
        #[derive(Deserialize)]
        struct NoiseBody {
            on: bool,
            #[serde(default)]
            p: Option<f64>,
            #[serde(default)]
            turn: Option<f64>,
        }
        #[derive(Deserialize)]
        struct SeekBody {
            episode: u32,
            frame: u32,
        }
        let parsed = match kind.as_str() {
            "speed" => body::<SpeedBody>(bytes).map(|b| UiRequest::Speed { factor: b.factor }),
            "pause" => body::<PauseBody>(bytes).map(|b| UiRequest::Pause { paused: b.paused }),
            "map" => body::<MapBody>(bytes).map(|b| UiRequest::Map { name: b.name }),
            "noise" => body::<NoiseBody>(bytes).and_then(|b| {
                if !b.on {
                    return Ok(UiRequest::Noise { noise: None });
                }
                let need = |v: Option<f64>, field: &str, what: &str| {
                    v.ok_or_else(|| (field.to_string(), format!("missing: `on` needs {what}")))
                };
                let p = need(b.p, "p", "a probability in 0..=1")?;
                let turn = need(b.turn, "turn", "degrees in 0..=180")?;
                Ok(UiRequest::Noise {
                    noise: Some(NoiseState { p, turn }),
                })
            }),
            "seek" => body::<SeekBody>(bytes).map(|b| UiRequest::Seek {
                episode: b.episode,
                frame: b.frame,
            }),
            _ => Ok(UiRequest::Restart {}),
        };
        let req = parsed.map_err(|(path, reason)| {
            format!("line {line}: `{kind}` message, field `{path}`: {reason}")
        })?;
        if let UiRequest::Speed { factor } = req
            && !(SPEED_RANGE.0..=SPEED_RANGE.1).contains(&factor)
        {
            return Err(format!(
                "line {line}: `speed` message, field `factor`: {factor} is outside {} to {}",
                SPEED_RANGE.0, SPEED_RANGE.1
            ));
        }
        if let UiRequest::Noise { noise: Some(n) } = &req {
            n.noise()
                .check_named("field `p`", "field `turn`")
                .map_err(|e| format!("line {line}: `noise` message, {e}"))?;
        }
        return Ok(ClientMessage::Ui(req));
    }
    decode_line(line, bytes)
        .map(ClientMessage::Protocol)
        .map_err(|e| match e {
            DecodeError::UnknownType { line, found } => format!(
                "line {line}: unknown message type `{found}` (known: {}, {})",
                MESSAGE_TYPES.join(", "),
                UI_TYPES.join(", ")
            ),
            other => other.to_string(),
        })
}

/// What the server tells a page (never a plain bot: see `/ws?ui=1`).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum UiEvent {
    /// The game's settings, after every `start` and every change.
    State(UiState),
    /// The scores of the episodes played on this server so far, after every `end`.
    Scores { episodes: Vec<EpisodeScore> },
    /// Watching: the commands the observed player gave on frame `frame`.
    Orders {
        frame: u32,
        commands: Vec<crate::game::Command>,
    },
    /// Spectating an agent that explains itself (a learned one): what it saw and chose
    /// for each of its units on frame `frame`, sent right after that frame's `frame`.
    Decisions {
        frame: u32,
        decisions: Vec<crate::game::Decision>,
    },
    /// Watching: where the replay is and how long the trace's episodes are.
    Timeline {
        episode: u32,
        frame: u32,
        /// Frames of each episode of the trace, in order.
        lengths: Vec<u32>,
    },
}

/// DART noise as the page sets and shows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseState {
    /// Probability that one move, attack-move or patrol point is turned, 0..=1.
    pub p: f64,
    /// Largest turn of a perturbed point about its unit, degrees, 0..=180.
    pub turn: f64,
}

impl NoiseState {
    /// The perturbation `record --noise` plays.
    pub fn noise(&self) -> Noise {
        Noise {
            p: self.p,
            max_turn_deg: self.turn,
        }
    }

    pub fn of(n: &Noise) -> Self {
        NoiseState {
            p: n.p,
            turn: n.max_turn_deg,
        }
    }
}

/// The game's settings as the page shows them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UiState {
    /// `play` (a person or bot plays player 0), `watch` (a trace replays) or `spectate`.
    pub mode: &'static str,
    pub map: String,
    /// Maps the page may pick (`map` requests).
    pub maps: Vec<String>,
    /// Speed, factor of Fastest.
    pub speed: f64,
    pub paused: bool,
    pub lockstep: bool,
    /// Index of the episode in progress (its trace episode when recording).
    pub episode: u32,
    /// The person's name as the trace records it (spectating: the agent's spec).
    pub player: String,
    /// The trace file this episode goes to, if recording.
    pub recording: Option<String>,
    /// DART noise on the person's commands in this episode (null: played as given).
    pub noise: Option<NoiseState>,
    /// DART noise the next episode will be played with (a `noise` message changes it).
    pub noise_next: Option<NoiseState>,
    /// Command types the server accepts (the page's hotkeys for others say "not yet").
    pub commands: Vec<&'static str>,
    /// Frames at which the map sends units (waves and timed triggers), for the wave HUD.
    pub waves: Vec<u32>,
    /// The episode's frame limit.
    pub frame_limit: u32,
}

/// One episode's result on the page's score list.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeScore {
    pub episode: u32,
    pub map: String,
    /// `win`, `loss`, `draw`, `unfinished`, or `left` (closed, restarted or another map).
    pub result: String,
    pub kills: u32,
    pub losses: u32,
    pub frames: u32,
    /// The map's score (kills, or 1/0 for a win/loss map).
    pub score_value: f64,
}

/// The JSON text of a UI event.
pub fn encode_event(e: &UiEvent) -> String {
    serde_json::to_string(e).unwrap_or_else(|err| {
        format!("{{\"type\":\"error\",\"message\":\"could not encode a UI event: {err}\"}}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ui_requests_decode() {
        assert_eq!(
            decode_client(1, br#"{"type":"speed","factor":2}"#),
            Ok(ClientMessage::Ui(UiRequest::Speed { factor: 2.0 }))
        );
        assert_eq!(
            decode_client(1, br#"{"type":"restart"}"#),
            Ok(ClientMessage::Ui(UiRequest::Restart {}))
        );
        assert!(matches!(
            decode_client(1, br#"{"type":"commands","frame":3,"commands":[]}"#),
            Ok(ClientMessage::Protocol(Message::Commands(_)))
        ));
    }

    #[test]
    fn bad_ui_requests_name_line_type_and_field() {
        let e = decode_client(4, br#"{"type":"speed","factor":"fast"}"#).unwrap_err();
        assert!(
            e.starts_with("line 4: `speed` message, field `factor`"),
            "{e}"
        );
        let e = decode_client(2, br#"{"type":"speed","factor":100}"#).unwrap_err();
        assert!(e.contains("outside 0.25 to 16"), "{e}");
        let e = decode_client(3, br#"{"type":"fly"}"#).unwrap_err();
        assert!(
            e.contains("unknown message type `fly`") && e.contains("pause"),
            "{e}"
        );
        let e = decode_client(5, b"{nope").unwrap_err();
        assert!(e.starts_with("line 5: malformed JSON"), "{e}");
        let e = decode_client(6, br#"{"type":"map"}"#).unwrap_err();
        assert!(e.contains("`map` message") && e.contains("name"), "{e}");
    }

    #[test]
    fn noise_requests_decode_and_out_of_range_ones_name_the_field() {
        assert_eq!(
            decode_client(1, br#"{"type":"noise","on":true,"p":0.2,"turn":90}"#),
            Ok(ClientMessage::Ui(UiRequest::Noise {
                noise: Some(NoiseState { p: 0.2, turn: 90.0 })
            }))
        );
        assert_eq!(
            decode_client(1, br#"{"type":"noise","on":false,"p":7}"#),
            Ok(ClientMessage::Ui(UiRequest::Noise { noise: None })),
            "off ignores the figures"
        );
        let e = decode_client(2, br#"{"type":"noise","on":true,"p":1.5,"turn":90}"#).unwrap_err();
        assert_eq!(
            e,
            "line 2: `noise` message, field `p`: 1.5 is not a probability in 0..=1"
        );
        let e = decode_client(3, br#"{"type":"noise","on":true,"p":0.2,"turn":-1}"#).unwrap_err();
        assert_eq!(
            e,
            "line 3: `noise` message, field `turn`: -1° is not in 0..=180"
        );
        let e = decode_client(4, br#"{"type":"noise","on":true,"turn":90}"#).unwrap_err();
        assert!(
            e.starts_with("line 4: `noise` message, field `p`: missing"),
            "{e}"
        );
        let e = decode_client(5, br#"{"type":"noise","on":true,"p":"lots","turn":9}"#).unwrap_err();
        assert!(e.starts_with("line 5: `noise` message, field `p`"), "{e}");
        let e = decode_client(6, br#"{"type":"noise","p":0.2,"turn":9}"#).unwrap_err();
        assert!(
            e.contains("`noise` message") && e.contains("missing field `on`"),
            "{e}"
        );
    }
}
