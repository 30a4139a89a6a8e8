//! Between the emulator's [`Observation`] and the wire's `frame` message, and the
//! `start` message of a scenario.

use crate::game::{MapInfo, Observation, PlayerId, Race, UnitType};
use crate::protocol::{Frame, PROTOCOL_VERSION, PlayerInfo, Start};
use crate::sim::Scenario;
use std::sync::Arc;

/// The `frame` message of an observation: own units first, then the visible enemies.
pub fn frame_of(obs: &Observation) -> Frame {
    Frame {
        frame: obs.frame,
        units: obs.own.iter().chain(&obs.enemies).cloned().collect(),
        score: obs.score,
    }
}

/// What `player` saw, rebuilt from a `frame`: its units are its own, every other unit an
/// enemy, in the frame's order. `frame_of` then `observation_of` gives back the same
/// observation, so a bot decides on exactly what the in-process agent would.
pub fn observation_of(frame: Frame, player: PlayerId, map: &Arc<MapInfo>) -> Observation {
    let (own, enemies) = frame.units.into_iter().partition(|u| u.player == player);
    Observation {
        frame: frame.frame,
        player,
        map: Arc::clone(map),
        own,
        enemies,
        score: frame.score,
    }
}

/// Every unit type a scenario can put on the map (initial units, waves, triggers).
pub fn unit_types_of(s: &Scenario) -> Vec<UnitType> {
    let f = s.file();
    f.players
        .iter()
        .flat_map(|p| p.units.iter().map(|u| u.unit_type))
        .chain(f.waves.iter().map(|w| w.unit_type))
        .chain(
            f.triggers
                .iter()
                .flat_map(|t| t.spawn.iter().map(|s| s.unit_type)),
        )
        .collect()
}

/// The race of player `p` in a scenario: that of its first unit type (initial units, then
/// waves, then triggers), none if it never gets units.
fn race_of(s: &Scenario, p: PlayerId) -> Option<Race> {
    let f = s.file();
    f.players[p as usize]
        .units
        .iter()
        .map(|u| u.unit_type)
        .chain(
            f.waves
                .iter()
                .filter(|w| w.player == p)
                .map(|w| w.unit_type),
        )
        .chain(
            f.triggers
                .iter()
                .flat_map(|t| t.spawn.iter().filter(|s| s.player == p))
                .map(|s| s.unit_type),
        )
        .map(|t| t.data().race)
        .next()
}

/// The `start` message of scenario `s` for a bot playing `self_player`; `deadline_ms` is
/// `Some` in lock-step.
pub fn start_of(
    s: &Scenario,
    self_player: PlayerId,
    opponent_name: &str,
    deadline_ms: Option<u32>,
) -> Start {
    Start {
        protocol: PROTOCOL_VERSION,
        map: MapInfo::clone(s.map()),
        players: (0..2u8)
            .map(|p| PlayerInfo {
                id: p,
                name: if p == self_player {
                    "bot".to_string()
                } else {
                    opponent_name.to_string()
                },
                race: race_of(s, p),
            })
            .collect(),
        self_player,
        unit_types: Start::unit_types_of(unit_types_of(s)),
        frame_rate: crate::game::FRAMES_PER_SECOND,
        lockstep: deadline_ms.is_some(),
        deadline_ms,
    }
}
