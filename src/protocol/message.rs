//! The protocol's messages: one JSON object per line, tagged by `"type"`.

use crate::game::{
    Command, DamageType, MapInfo, PlayerId, Race, Score, UnitSize, UnitState, UnitType,
};
use serde::{Deserialize, Serialize};

/// The protocol version this build speaks; sent in `hello` and `start`. Peers with a
/// different version are rejected with an `error` message (see [`super::handshake`]).
pub const PROTOCOL_VERSION: u32 = 2;

/// Every message of the protocol, tagged by `"type"` (`hello`, `start`, …).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Message {
    /// bot → server, first message of a session.
    Hello(Hello),
    /// server → bot, answer to a valid `hello`: the map and who is who.
    Start(Start),
    /// server → bot, once per game frame.
    Frame(FrameUpdate),
    /// bot → server, the answer to one `frame`.
    Commands(Commands),
    /// server → bot, the episode is over.
    End(End),
    /// either way: something was wrong with what the peer sent (the session continues
    /// unless the error is about the handshake).
    Error(ErrorMessage),
}

impl Message {
    /// The `"type"` tag of this message.
    pub fn kind(&self) -> &'static str {
        match self {
            Message::Hello(_) => "hello",
            Message::Start(_) => "start",
            Message::Frame(_) => "frame",
            Message::Commands(_) => "commands",
            Message::End(_) => "end",
            Message::Error(_) => "error",
        }
    }

    /// An `error` message with this text.
    pub fn error(message: impl Into<String>) -> Self {
        Message::Error(ErrorMessage {
            message: message.into(),
        })
    }
}

/// The `"type"` tags the protocol knows, in the order of [`Message`].
pub const MESSAGE_TYPES: &[&str] = &["hello", "start", "frame", "commands", "end", "error"];

/// bot → server: `{"type":"hello","protocol":2,"name":"learned:models/kiting.json"}`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Hello {
    /// Protocol version the bot speaks.
    pub protocol: u32,
    /// The bot's name, for logs and tables.
    pub name: String,
}

impl Hello {
    /// A `hello` of this build's protocol version.
    pub fn new(name: impl Into<String>) -> Self {
        Hello {
            protocol: PROTOCOL_VERSION,
            name: name.into(),
        }
    }
}

/// One player slot of the game.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlayerInfo {
    pub id: PlayerId,
    pub name: String,
    /// The player's race, when it is one of the three (BWAPI reports Random/None before
    /// the game starts and for neutral).
    #[serde(default)]
    pub race: Option<Race>,
}

/// The key figures of a ground weapon (BWAPI `WeaponType`), in pixels and frames.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WeaponInfo {
    pub name: String,
    /// Damage per hit, hit points.
    pub damage: i32,
    /// Frames between attacks.
    pub cooldown: i32,
    /// Minimum and maximum range, pixels between unit boxes.
    pub min_range: i32,
    pub max_range: i32,
    pub damage_type: DamageType,
}

/// The key figures of a unit type present in the game, so a bot need not ship the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitTypeInfo {
    /// BWAPI name; an unknown name is a decode error that names it.
    #[serde(rename = "type")]
    pub unit_type: UnitType,
    pub bwapi_id: u16,
    pub hp: i32,
    pub shields: i32,
    pub armor: i32,
    pub size: UnitSize,
    /// Top speed, pixels per frame.
    pub top_speed: f64,
    /// Sight range, pixels.
    pub sight: i32,
    /// Unit box extents from the centre, pixels: left, up, right, down.
    pub dimensions: [i32; 4],
    pub flyer: bool,
    #[serde(default)]
    pub weapon: Option<WeaponInfo>,
}

impl From<UnitType> for UnitTypeInfo {
    fn from(t: UnitType) -> Self {
        let d = t.data();
        UnitTypeInfo {
            unit_type: t,
            bwapi_id: d.bwapi_id,
            hp: d.hp,
            shields: d.shields,
            armor: d.armor,
            size: d.size,
            top_speed: d.top_speed(),
            sight: d.sight,
            dimensions: [d.dim_left, d.dim_up, d.dim_right, d.dim_down],
            flyer: d.flyer,
            weapon: d.weapon.map(|w| WeaponInfo {
                name: w.name.to_string(),
                damage: w.damage,
                cooldown: w.cooldown,
                min_range: w.min_range,
                max_range: w.max_range,
                damage_type: w.damage_type,
            }),
        }
    }
}

/// server → bot: the answer to a valid `hello`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// Protocol version the server speaks.
    pub protocol: u32,
    /// The map: size in pixels, 8 px walkability grid, named regions.
    pub map: MapInfo,
    pub players: Vec<PlayerInfo>,
    /// The player slot the bot controls.
    pub self_player: PlayerId,
    /// The unit types present in the game, with their key figures.
    pub unit_types: Vec<UnitTypeInfo>,
    /// Game frames per second (23.81 at BW's "Fastest").
    pub frame_rate: f64,
    /// True when the server waits for the bot's `commands` before the next frame (the
    /// emulator's default); false when the game runs on regardless (real StarCraft).
    #[serde(default)]
    pub lockstep: bool,
    /// Milliseconds the server waits for `commands` in lock-step before it counts the
    /// frame as late and steps without them.
    #[serde(default)]
    pub deadline_ms: Option<u32>,
    /// Seed of the bot's agent for this episode (the emulator sends it so a seeded agent
    /// plays over the socket exactly as it does in-process; absent from real StarCraft).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl Start {
    /// `unit_types` for these types: each once, in table order.
    pub fn unit_types_of(types: impl IntoIterator<Item = UnitType>) -> Vec<UnitTypeInfo> {
        let mut v: Vec<UnitType> = types.into_iter().collect();
        v.sort();
        v.dedup();
        v.into_iter().map(UnitTypeInfo::from).collect()
    }
}

/// server → bot: one frame as the bot's player sees it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameUpdate {
    /// Frame number from the start of the game.
    pub frame: u32,
    /// Units the bot's player can see: its own and visible enemies (fog of war applied).
    pub units: Vec<UnitState>,
    pub score: Score,
}

/// bot → server: the commands for one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Commands {
    /// The frame these commands answer; a late answer is applied on the next frame.
    pub frame: u32,
    pub commands: Vec<Command>,
}

/// How an episode ended, from the bot's player's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GameResult {
    Win,
    Loss,
    Draw,
    /// No winner: a score map hit its time limit, the game or replay was left, or a peer
    /// disconnected.
    Unfinished,
}

/// server → bot: the episode is over.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct End {
    pub result: GameResult,
    pub score: Score,
    /// Frames the episode lasted.
    pub frames: u32,
}

/// Either way: what was wrong with what the peer sent.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ErrorMessage {
    pub message: String,
}
