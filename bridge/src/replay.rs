//! Replay mode: a replay of a real game as a learning trace, in the format `qsrmicro
//! record` writes (`src/trace/`), so `qsrmicro train` reads it unchanged.
//!
//! One replay is one episode of one trace per recorded player and map
//! (`DIR/<player>_<map>.trace.gz`, appended to when it exists, as the browser client
//! records people): header `source: replay`, agent `replay:<player name>`, run seed 0
//! (replays are not seeded by qsrmicro); each episode's seed is the recorded game's
//! random seed (BWAPI `getRandomSeed`), which tells replays apart. The recorded player is
//! player 0 of its trace and every other playing player is player 1, as in the emulator
//! and in the map `--save-map` writes. Each frame holds what the player saw (its units
//! of modelled types, enemies within their sight range: the emulator's fog of war, since
//! a replay has none) and the actions it gave, read from unit orders (BWAPI has no
//! `getLastCommand` for recorded players). As in every trace, the learner labels a frame
//! from the unit's order in the next frame; the actions are what a person's commands are
//! in the browser client's traces. The episode is written whole and flushed when the
//! replay ends; a replay cut short (StarCraft closed) is kept, marked `disconnected`.
//! The episode's winner is read from who left the game ([`winner_by_leaving`]): a replay
//! records no result.

use crate::convert::{bwapi_type_name, display_map_name, map_info, orders, unit_state};
use crate::source::{GameSource, RawUnit};
use qsrmicro::game::{
    Command, MapInfo, Observation, Order, PlayerId, Score, UnitState, approx_distance,
};
use qsrmicro::trace::{
    EpisodeEnd, FrameRecord, TraceError, TraceHeader, TraceSource, TraceWriter, read_trace,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What the learning traces of replays name their agent: `replay:<player name>`.
pub const AGENT_PREFIX: &str = "replay:";

/// Why a replay could not be recorded; each names the frame and what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("frame {frame}: unit {unit}: {message}")]
    BadUnit {
        frame: i32,
        unit: u32,
        message: String,
    },
    #[error("replay on `{map}`: {message}")]
    Players { map: String, message: String },
    #[error("{}: {message}", path.display())]
    Dir { path: PathBuf, message: String },
    #[error("replay: {0} (call `begin` at the replay's start)")]
    NotStarted(&'static str),
    #[error(transparent)]
    Trace(#[from] TraceError),
}

/// What a unit was told, as far as orders show it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Intent {
    order: i32,
    target: Option<u32>,
    position: Option<(i32, i32)>,
}

/// Turns order changes into actions.
///
/// An action is recorded when a unit's (order, order target, target position) differs
/// from the previous frame (the position of an attack on a unit is its target's, so it
/// does not count): `Move` → `move` to the order's position, an attack order →
/// `attack` its target, `AttackMove` → `attack_move`, `HoldPosition` → `hold`, `Patrol` →
/// `patrol` to the order's position, BWAPI's `Stop` → `stop`.
/// Simplifications: a repeated identical click is invisible in orders; an attack a unit
/// acquires by itself (from guard) looks the same as an ordered one; other orders
/// (gather, build, cast …) are not actions here.
#[derive(Debug, Default)]
pub struct ActionTracker {
    last: HashMap<u32, Intent>,
}

impl ActionTracker {
    pub fn new() -> Self {
        Self::default()
    }

    /// The actions visible in `units` this frame, per BWAPI player id.
    pub fn actions(&mut self, units: &[RawUnit]) -> HashMap<i32, Vec<Command>> {
        let mut out: HashMap<i32, Vec<Command>> = HashMap::new();
        let mut seen = HashMap::with_capacity(units.len());
        for u in units {
            // The point of an attack on a unit is where its target is: that moving is
            // no new action.
            let on_unit = crate::convert::order_of(u.order) == Order::AttackUnit;
            let intent = Intent {
                order: u.order,
                target: u.order_target.or(u.target),
                position: if on_unit {
                    None
                } else {
                    u.order_target_position.or(u.target_position)
                },
            };
            seen.insert(u.id, intent);
            if self.last.get(&u.id) == Some(&intent) {
                continue;
            }
            if let Some(cmd) = command_of(u.id, &intent) {
                out.entry(u.player).or_default().push(cmd);
            }
        }
        self.last = seen;
        out
    }
}

fn command_of(unit: u32, i: &Intent) -> Option<Command> {
    if i.order == orders::STOP {
        return Some(Command::Stop { unit });
    }
    match crate::convert::order_of(i.order) {
        Order::Move => i.position.map(|(x, y)| Command::Move { unit, x, y }),
        Order::AttackUnit => i.target.map(|target| Command::Attack { unit, target }),
        Order::AttackMove => i.position.map(|(x, y)| Command::AttackMove { unit, x, y }),
        Order::Hold => Some(Command::Hold { unit }),
        Order::Patrol => i.position.map(|(x, y)| Command::Patrol { unit, x, y }),
        Order::Idle => None,
    }
}

/// Checks what a corrupt buffer or a foreign game could get wrong in a unit: its type
/// must be a BWAPI 4.4 unit type (a type qsrmicro does not model is fine: it is left
/// out), its player a BWAPI player slot (0..12).
pub fn check_unit(frame: i32, u: &RawUnit) -> Result<(), ReplayError> {
    let bad = |message: String| ReplayError::BadUnit {
        frame,
        unit: u.id,
        message,
    };
    if bwapi_type_name(u.bwapi_type).starts_with('#') {
        return Err(bad(format!(
            "type id {} is not a BWAPI 4.4 unit type",
            u.bwapi_type
        )));
    }
    if !(0..12).contains(&u.player) {
        return Err(bad(format!(
            "player {} is not a BWAPI player slot (0..12)",
            u.player
        )));
    }
    Ok(())
}

/// One recorded player's trace and episode in progress.
struct Recorded {
    bwapi: i32,
    name: String,
    path: PathBuf,
    writer: TraceWriter,
    /// Kills and losses of the player (index 0) and of the others (1).
    score: [Score; 2],
    frames: u32,
}

/// The traces a replay's start opened.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Begun {
    /// The traces the replay is recorded into.
    pub recording: Vec<PathBuf>,
    /// The traces that already hold this replay (same game seed): not recorded again.
    pub already: Vec<PathBuf>,
}

/// One episode written when a replay ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedEpisode {
    pub path: PathBuf,
    /// BWAPI player index and name of the recorded player.
    pub player: i32,
    pub name: String,
    /// The episode's index in its trace.
    pub episode: u32,
    pub frames: u32,
    pub score: Score,
    /// The episode's winner: 0 (the recorded player), 1 (the other side), or `None`
    /// when who left the game does not tell ([`winner_by_leaving`]).
    pub winner: Option<PlayerId>,
}

/// The winner of a replay between `playing` (BWAPI ids), from `left`, the players who
/// left the game with the frame each left on, in the order they left.
///
/// A replay does not record the game's result. Replay parsers name the winner by who left:
/// screp (`rep/replay.go`, `computeWinners`) takes the team that has the most players
/// left in the game once the leave-game commands are counted, and, when every player
/// left, the team of the last one to leave. For two players that is: the one who had not
/// left when the replay ended wins (the first to leave lost, which is how Brood War games
/// end: the loser leaves); if both left, the one who left on the later frame. `None` when
/// that does not decide: not two playing players (a team game's sides are not known
/// here), neither left (the replay's saver leaves unrecorded, so a replay that ends on
/// the loser's own leaving shows no one leave; a computer never leaves), or both left on
/// the same frame (BWAPI reports those in slot order, not in the order they left).
pub fn winner_by_leaving(playing: &[i32], left: &[(i32, u32)]) -> Option<i32> {
    let [a, b] = playing else {
        return None;
    };
    let when = |p: i32| left.iter().find(|l| l.0 == p).map(|l| l.1);
    match (when(*a), when(*b)) {
        (None, Some(_)) => Some(*a),
        (Some(_), None) => Some(*b),
        (Some(fa), Some(fb)) if fa > fb => Some(*a),
        (Some(fa), Some(fb)) if fb > fa => Some(*b),
        _ => None,
    }
}

/// Records replays into learning traces: [`ReplayRecorder::begin`] at a replay's start,
/// [`ReplayRecorder::frame`] every frame, [`ReplayRecorder::unit_destroyed`] on BWAPI's
/// `onUnitDestroy`, [`ReplayRecorder::player_left`] on its `onPlayerLeft`,
/// [`ReplayRecorder::finish`] at its end.
pub struct ReplayRecorder {
    dir: PathBuf,
    /// Only this BWAPI player, or every playing one.
    pub only_player: Option<i32>,
    tracker: ActionTracker,
    map: Arc<MapInfo>,
    seed: u64,
    /// BWAPI ids of the playing players (neutral units and observers are left out).
    playing: Vec<i32>,
    /// The playing players who left the game, with the frame each left on, in order.
    left: Vec<(i32, u32)>,
    players: Vec<Recorded>,
}

/// A file-name-safe form of a player or map name (as the browser client names traces).
pub fn clean_name(s: &str) -> String {
    qsrmicro::trace::file_safe(s)
}

/// The trace file of player `name` on map `map` in `dir`.
pub fn trace_path(dir: &Path, name: &str, map: &str) -> PathBuf {
    qsrmicro::trace::player_trace_path(dir, name, map)
}

impl ReplayRecorder {
    /// Records into directory `dir` (created if missing) every playing player, or only
    /// BWAPI player `only_player`.
    pub fn new(dir: &Path, only_player: Option<i32>) -> Self {
        ReplayRecorder {
            dir: dir.to_path_buf(),
            only_player,
            tracker: ActionTracker::new(),
            map: Arc::new(MapInfo::default()),
            seed: 0,
            playing: Vec::new(),
            left: Vec::new(),
            players: Vec::new(),
        }
    }

    /// At a replay's start: opens (or creates) each recorded player's trace and starts
    /// its episode. A trace that already holds an episode of this game (same random
    /// seed) is left alone: running the relay twice over a folder records each replay
    /// once.
    pub fn begin(&mut self, src: &impl GameSource) -> Result<Begun, ReplayError> {
        self.players.clear();
        self.left.clear();
        self.tracker = ActionTracker::new();
        let mut map = map_info(src);
        map.name = display_map_name(src);
        self.map = Arc::new(map);
        self.seed = u64::from(src.random_seed());
        let playing: Vec<_> = src
            .players()
            .into_iter()
            .filter(|p| !p.neutral && p.participating && (0..12).contains(&p.id))
            .collect();
        let names = || {
            playing
                .iter()
                .map(|p| format!("{} `{}`", p.id, p.name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let err = |message: String| ReplayError::Players {
            map: self.map.name.clone(),
            message,
        };
        self.playing = playing.iter().map(|p| p.id).collect();
        if playing.len() < 2 {
            return Err(err(format!(
                "{} playing player(s) ({}); a replay to learn from needs two sides",
                playing.len(),
                names()
            )));
        }
        if let Some(o) = self.only_player
            && !playing.iter().any(|p| p.id == o)
        {
            return Err(err(format!(
                "--trace-player {o} is not a playing player (playing: {})",
                names()
            )));
        }
        std::fs::create_dir_all(&self.dir).map_err(|e| ReplayError::Dir {
            path: self.dir.clone(),
            message: format!("cannot create the directory: {e}"),
        })?;
        let mut begun = Begun::default();
        for p in playing
            .iter()
            .filter(|p| self.only_player.is_none_or(|o| o == p.id))
        {
            // Nameless players, and players of the same name (computer players), are
            // told apart by their BWAPI slot.
            let twin = playing
                .iter()
                .any(|o| o.id != p.id && clean_name(&o.name) == clean_name(&p.name));
            let name = if p.name.trim().is_empty() {
                format!("player{}", p.id)
            } else if twin {
                format!("{} {}", p.name, p.id)
            } else {
                p.name.clone()
            };
            let path = trace_path(&self.dir, &name, &self.map.name);
            let header = TraceHeader::new(
                MapInfo::clone(&self.map),
                &format!("{AGENT_PREFIX}{name}"),
                0,
                0,
                TraceSource::Replay,
            );
            let mut writer = if path.exists() {
                if read_trace(&path)?
                    .episodes
                    .iter()
                    .any(|e| e.seed == self.seed)
                {
                    begun.already.push(path);
                    continue;
                }
                TraceWriter::append(&path, &header)?
            } else {
                TraceWriter::create(&path, &header)?
            };
            writer.start_episode(self.seed)?;
            self.players.push(Recorded {
                bwapi: p.id,
                name,
                path,
                writer,
                score: [Score::default(); 2],
                frames: 0,
            });
        }
        begun.recording = self.players.iter().map(|p| p.path.clone()).collect();
        Ok(begun)
    }

    /// Whether a replay is being recorded.
    pub fn recording(&self) -> bool {
        !self.players.is_empty()
    }

    /// Adds this frame to every recorded player's episode. A unit that is not a BWAPI
    /// unit (bad type id or player) is an error naming it; units of types qsrmicro does
    /// not model, of neutral players, unfinished ones and those off the map (loaded in a
    /// transport) are left out.
    pub fn frame(&mut self, src: &impl GameSource) -> Result<(), ReplayError> {
        if !self.recording() {
            return Err(ReplayError::NotStarted("a frame before the replay started"));
        }
        let frame = src.frame();
        // BWAPI raises `PlayerLeft` on the frame `leftGame` turns on: the same news.
        for p in src.players().iter().filter(|p| p.left) {
            self.player_left(p.id, frame.max(0) as u32);
        }
        let raw = src.units();
        for u in &raw {
            check_unit(frame, u)?;
        }
        let mut actions = self.tracker.actions(&raw);
        let (w, h) = src.map_size_px();
        let units: Vec<UnitState> = raw
            .iter()
            .filter(|u| {
                self.playing.contains(&u.player)
                    && u.completed
                    && u.x >= 0
                    && u.y >= 0
                    && (u.x as u32) < w
                    && (u.y as u32) < h
            })
            .filter_map(|u| unit_state(u).ok())
            .collect();
        for p in &mut self.players {
            let obs = observe(&self.map, &units, p.bwapi, frame.max(0) as u32, p.score[0]);
            let commands: Vec<Command> = actions
                .remove(&p.bwapi)
                .unwrap_or_default()
                .into_iter()
                .filter(|c| obs.own_unit(c.unit()).is_some())
                .collect();
            let episode = p.writer.next_episode();
            p.writer.frame(&FrameRecord {
                episode,
                obs,
                commands,
            })?;
            p.frames += 1;
        }
        Ok(())
    }

    /// A unit of BWAPI player `owner` was destroyed: a loss for its recorded player, a
    /// kill for the others (neutral units count for no one).
    pub fn unit_destroyed(&mut self, owner: i32, neutral: bool) {
        if neutral {
            return;
        }
        for p in &mut self.players {
            if p.bwapi == owner {
                p.score[0].losses += 1;
                p.score[1].kills += 1;
            } else {
                p.score[0].kills += 1;
                p.score[1].losses += 1;
            }
        }
    }

    /// BWAPI player `id` left the game on frame `frame` (BWAPI's `onPlayerLeft`, or its
    /// `leftGame` seen on a frame); a player seen leaving again, or one not playing, is
    /// ignored.
    pub fn player_left(&mut self, id: i32, frame: u32) {
        if self.playing.contains(&id) && !self.left.iter().any(|l| l.0 == id) {
            self.left.push((id, frame));
        }
    }

    /// The winner by who left the game so far ([`winner_by_leaving`]), a BWAPI id.
    pub fn winner(&self) -> Option<i32> {
        winner_by_leaving(&self.playing, &self.left)
    }

    /// The replay ended (`disconnected`: it was cut short): writes each recorded
    /// player's episode whole and flushes it. Score value: the player's kills. The
    /// winner is [`ReplayRecorder::winner`]: player 0 of a trace when it is that trace's
    /// player, else player 1.
    pub fn finish(&mut self, disconnected: bool) -> Result<Vec<RecordedEpisode>, ReplayError> {
        let mut out = Vec::new();
        let winner = self.winner();
        for mut p in std::mem::take(&mut self.players) {
            let episode = p.writer.next_episode();
            let won = winner.map(|w| if w == p.bwapi { 0 } else { 1 });
            p.writer.end_episode(&EpisodeEnd {
                episode,
                seed: self.seed,
                frames: p.frames,
                score: p.score.to_vec(),
                winner: won,
                score_value: f64::from(p.score[0].kills),
                disconnected,
            })?;
            out.push(RecordedEpisode {
                path: p.path,
                player: p.bwapi,
                name: p.name,
                episode,
                frames: p.frames,
                score: p.score[0],
                winner: won,
            });
        }
        Ok(out)
    }

    /// Drops the episodes in progress without writing them (after an error).
    pub fn abandon(&mut self) {
        for p in &mut self.players {
            p.writer.abandon_episode();
        }
        self.players.clear();
    }
}

/// What BWAPI player `bwapi` saw: its units as player 0, the other players' units within
/// sight range of one of them (BW's approximate distance, as the emulator's fog) as
/// player 1.
fn observe(
    map: &Arc<MapInfo>,
    units: &[UnitState],
    bwapi: i32,
    frame: u32,
    score: Score,
) -> Observation {
    let mine = |u: &&UnitState| i32::from(u.player) == bwapi;
    let own: Vec<UnitState> = units
        .iter()
        .filter(mine)
        .map(|u| UnitState {
            player: 0 as PlayerId,
            ..u.clone()
        })
        .collect();
    let enemies = units
        .iter()
        .filter(|u| i32::from(u.player) != bwapi)
        .filter(|t| {
            own.iter()
                .any(|u| approx_distance(u.x - t.x, u.y - t.y) <= u.unit_type.data().sight)
        })
        .map(|u| UnitState {
            player: 1,
            ..u.clone()
        })
        .collect();
    Observation {
        frame,
        player: 0,
        map: map.clone(),
        own,
        enemies,
        score,
    }
}

#[cfg(test)]
mod tests {
    use super::winner_by_leaving;

    #[test]
    fn the_one_who_stays_or_leaves_last_wins_a_two_player_replay() {
        assert_eq!(winner_by_leaving(&[0, 1], &[(1, 300)]), Some(0));
        assert_eq!(winner_by_leaving(&[0, 1], &[(0, 300)]), Some(1));
        assert_eq!(winner_by_leaving(&[0, 1], &[(0, 300), (1, 400)]), Some(1));
        assert_eq!(winner_by_leaving(&[0, 1], &[(1, 300), (0, 400)]), Some(0));
        assert_eq!(winner_by_leaving(&[0, 1], &[]), None, "no one left");
        assert_eq!(
            winner_by_leaving(&[0, 1], &[(0, 300), (1, 300)]),
            None,
            "both on one frame"
        );
        assert_eq!(
            winner_by_leaving(&[0, 1, 2], &[(1, 300), (2, 400)]),
            None,
            "not a two-player game"
        );
    }
}
