//! Between the emulator's [`Observation`] and the wire's `frame` message, and the
//! `start` message of a scenario.

use crate::game::{MapInfo, Observation, PlayerId, Race, UnitType};
use crate::protocol::{FrameUpdate, PROTOCOL_VERSION, PlayerInfo, Start};
use crate::sim::Scenario;
#[cfg(test)]
use std::path::Path;
use std::sync::Arc;

/// The `frame` message of an observation: own units first, then the visible enemies.
pub fn frame_of(obs: &Observation) -> FrameUpdate {
    FrameUpdate {
        frame: obs.frame,
        units: obs.own.iter().chain(&obs.enemies).cloned().collect(),
        score: obs.score,
    }
}

/// What `player` saw, rebuilt from a `frame`: its units are its own, every other unit an
/// enemy, in the frame's order. `frame_of` then `observation_of` gives back the same
/// observation, so a bot decides on exactly what the in-process agent would.
pub fn observation_of(frame: FrameUpdate, player: PlayerId, map: &Arc<MapInfo>) -> Observation {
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
        seed: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::by_name;
    use crate::game::Command;
    use crate::protocol::{Message, decode_line, encode_line};
    use crate::sim::{Episode, episode_seed};

    /// Over the wire and back, every frame of an episode is the observation the
    /// in-process agent sees, bit for bit (floats included).
    #[test]
    fn observations_survive_the_wire_exactly() {
        let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("maps");
        for name in ["kiting", "dragoons_vs_hydralisks", "fall_of_the_empire"] {
            let s = Scenario::load(&maps.join(format!("{name}.json"))).unwrap();
            let start = start_of(&s, 0, s.opponent(), None);
            let Message::Start(start) =
                decode_line(1, &encode_line(&Message::Start(start))).unwrap()
            else {
                panic!("not a start")
            };
            assert_eq!(&start.map, s.map().as_ref(), "{name}: map");
            let map = Arc::new(start.map);
            let mut ep = Episode::new(&s, episode_seed(3, 0));
            let mut agents = [by_name("expert").unwrap(), by_name(s.opponent()).unwrap()];
            let mut cmds: [Vec<Command>; 2] = [Vec::new(), Vec::new()];
            let mut checked = 0;
            while ep.result().is_none() && checked < 400 {
                for p in 0..2u8 {
                    let obs = ep.observe(p);
                    let line = encode_line(&Message::Frame(frame_of(&obs)));
                    let Message::Frame(f) = decode_line(1, &line[..line.len() - 1]).unwrap() else {
                        panic!("not a frame")
                    };
                    let back = observation_of(f, p, &map);
                    // Fields one by one, so a failure does not print the whole map.
                    assert_eq!(
                        (
                            back.frame,
                            back.player,
                            &back.own,
                            &back.enemies,
                            back.score
                        ),
                        (obs.frame, obs.player, &obs.own, &obs.enemies, obs.score),
                        "{name}: frame {}",
                        obs.frame
                    );
                    assert_eq!(back.map.as_ref(), obs.map.as_ref(), "{name}: map");
                    cmds[p as usize].clear();
                    agents[p as usize].act(&obs, &mut cmds[p as usize]);
                }
                ep.step([&cmds[0], &cmds[1]]);
                checked += 1;
            }
            assert!(checked > 100, "{name}: only {checked} frames");
        }
    }

    #[test]
    fn start_names_every_unit_type_and_race() {
        let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("maps");
        let s = Scenario::load(&maps.join("dragoons_vs_hydralisks.json")).unwrap();
        let start = start_of(&s, 0, s.opponent(), Some(40));
        let types: Vec<UnitType> = start.unit_types.iter().map(|t| t.unit_type).collect();
        // Each type once, in the unit table's order.
        assert_eq!(
            types,
            vec![UnitType::ZergHydralisk, UnitType::ProtossDragoon]
        );
        assert_eq!(start.players[0].race, Some(Race::Protoss));
        assert_eq!(start.players[1].race, Some(Race::Zerg));
        assert!(start.lockstep && start.deadline_ms == Some(40));
    }
}
