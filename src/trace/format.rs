//! The learning-trace file format: JSON lines, one record per line.
//!
//! ```text
//! {"type":"header","format":"qsrmicro-trace","version":1,...}   first line, once
//! {"type":"episode_start","episode":0,"seed":...}               then per episode:
//! {"type":"frame","episode":0,"obs":{...},"commands":[...]}     one line per frame
//! {"type":"episode_end","episode":0,"frames":...,"score":...}   the episode's result
//! ```
//! A frame holds what the observed player saw (its [`Observation`], map excluded: the
//! map is in the header) and the commands it issued that frame. The format does not
//! depend on where the play came from: the emulator, a human in a browser, or a BW
//! replay through the bridge all write it.

use crate::game::{Command, MapInfo, Observation, PlayerId, Score};
use serde::{Deserialize, Serialize};

/// The `format` field of every trace header.
pub const TRACE_FORMAT: &str = "qsrmicro-trace";
/// The version this build writes and reads.
pub const TRACE_VERSION: u32 = 1;
/// The `labels` value of a trace header whose frames carry a labeller's commands rather
/// than the ones played (DAgger: the learner plays, the expert says what it would have
/// done; DART: the demonstrator's commands, played perturbed).
pub const LABELS_COMMANDS: &str = "commands";

/// Where the observed play came from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceSource {
    Emulator,
    Human,
    Replay,
    Bwapi,
}

/// The first line of a trace file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceHeader {
    pub format: String,
    pub version: u32,
    /// Version of the qsrmicro that wrote the file.
    pub qsrmicro: String,
    /// Name of the map (scenario) played.
    pub map: String,
    /// The map as the observed player knew it.
    pub map_info: MapInfo,
    /// Spec of the observed agent (`expert`, `human`, `replay:player 1`).
    pub agent: String,
    /// The observed player slot.
    pub player: PlayerId,
    /// Run seed (episode seeds are in each `episode_start`).
    pub seed: u64,
    pub source: TraceSource,
    /// Where the action labels come from: absent, the observed player's orders (read from
    /// the next frame); `"commands"`, each frame's `commands` are a labeller's, not the
    /// actor's (DAgger: the learner plays, the expert says what it would do).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<String>,
    /// The agent whose commands are the labels (with `"labels": "commands"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labeller: Option<String>,
    /// How the played commands were perturbed from the recorded ones (`record --noise`,
    /// DART: `dart p=0.2 turn=90`); absent when they were played as recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perturbation: Option<String>,
    /// In a shard's part of a sharded recording (`record --shard`): which job and shard
    /// it is, and which episodes it holds. Absent in a whole trace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<Box<crate::shard::PartHeader>>,
}

impl TraceHeader {
    /// Marks the frames' commands as the labels, given by `labeller` (DAgger's expert,
    /// or the player of commands played perturbed): `train` reads them instead of the
    /// next frame's orders.
    pub fn set_command_labels(&mut self, labeller: &str) {
        self.labels = Some(LABELS_COMMANDS.to_string());
        self.labeller = Some(labeller.to_string());
    }

    /// A header for this build's format and version.
    pub fn new(
        map_info: MapInfo,
        agent: &str,
        player: PlayerId,
        seed: u64,
        source: TraceSource,
    ) -> Self {
        TraceHeader {
            format: TRACE_FORMAT.to_string(),
            version: TRACE_VERSION,
            qsrmicro: env!("CARGO_PKG_VERSION").to_string(),
            map: map_info.name.clone(),
            map_info,
            agent: agent.to_string(),
            player,
            seed,
            source,
            labels: None,
            labeller: None,
            perturbation: None,
            part: None,
        }
    }
}

/// One observed frame: what the player saw and what it commanded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameRecord {
    pub episode: u32,
    pub obs: Observation,
    pub commands: Vec<Command>,
}

/// How an episode ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeEnd {
    pub episode: u32,
    pub seed: u64,
    /// Frames played.
    pub frames: u32,
    /// Score of each player.
    pub score: Vec<Score>,
    pub winner: Option<PlayerId>,
    /// The map's score for the observed player: kills, or 1/0 for a win/loss map.
    pub score_value: f64,
    /// True when the observed player's connection dropped before the episode ended
    /// (`qsrmicro serve`): the frames up to the drop are kept, the result is not a real one.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub disconnected: bool,
}

impl EpisodeEnd {
    /// The end line of trace episode `episode`, played to its end with result `r`.
    pub fn finished(episode: u32, r: &crate::sim::EpisodeResult) -> Self {
        EpisodeEnd {
            episode,
            seed: r.seed,
            frames: r.frames,
            score: r.score.to_vec(),
            winner: r.winner,
            score_value: r.score_value,
            disconnected: false,
        }
    }
}

/// One line of a trace file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TraceLine {
    Header(TraceHeader),
    EpisodeStart { episode: u32, seed: u64 },
    Frame(FrameRecord),
    EpisodeEnd(EpisodeEnd),
}

/// One whole recorded episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeTrace {
    pub episode: u32,
    pub seed: u64,
    pub frames: Vec<FrameRecord>,
    pub end: EpisodeEnd,
}
