//! `random`: the floor of the benchmark tables. Every unit, at random intervals, either
//! moves to a uniformly random walkable point near it or attacks a uniformly random
//! visible enemy. Seeded from the episode seed, so a rerun plays the same.

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation, Rect, UnitId};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

/// Radius around a unit in which random move targets are drawn, pixels.
pub const MOVE_RADIUS: i32 = 192;
/// A unit gets a new random command after a random wait in this range, frames (so that
/// orders can play out: re-ordering every frame would cancel every Dragoon shot).
pub const DECISION_FRAMES: std::ops::RangeInclusive<u32> = 4..=24;
/// Tries to find a walkable point before the unit is left with its current order.
const MOVE_TRIES: usize = 16;

/// Uniformly random moves and attacks.
pub struct RandomAgent {
    rng: Pcg32,
    /// (unit, frame of its next decision), kept sorted by unit id.
    next_decision: Vec<(UnitId, u32)>,
}

impl Default for RandomAgent {
    fn default() -> Self {
        Self::new()
    }
}

impl RandomAgent {
    pub fn new() -> Self {
        RandomAgent {
            rng: Pcg32::seed_from_u64(0),
            next_decision: Vec::new(),
        }
    }
}

impl Agent for RandomAgent {
    fn name(&self) -> String {
        "random".to_string()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        // A stream of its own per player, so both sides of a random-vs-random game differ.
        self.rng = Pcg32::seed_from_u64(info.seed ^ (0x5241_4e44 + info.player as u64));
        self.next_decision.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        for u in &obs.own {
            let due = match self.next_decision.binary_search_by_key(&u.id, |e| e.0) {
                Ok(i) => &mut self.next_decision[i].1,
                Err(i) => {
                    self.next_decision.insert(i, (u.id, obs.frame));
                    &mut self.next_decision[i].1
                }
            };
            if obs.frame < *due {
                continue;
            }
            *due = obs.frame + self.rng.random_range(DECISION_FRAMES);
            let attack = !obs.enemies.is_empty() && self.rng.random_bool(0.5);
            if attack {
                let target = obs.enemies[self.rng.random_range(0..obs.enemies.len())].id;
                out.push(Command::Attack { unit: u.id, target });
                continue;
            }
            for _ in 0..MOVE_TRIES {
                let x = u.x + self.rng.random_range(-MOVE_RADIUS..=MOVE_RADIUS);
                let y = u.y + self.rng.random_range(-MOVE_RADIUS..=MOVE_RADIUS);
                let fits = u.unit_type.data().flyer
                    || obs
                        .map
                        .walk
                        .rect_walkable(&Rect::unit_box(u.unit_type, x, y));
                if fits {
                    out.push(Command::Move { unit: u.id, x, y });
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::expert::test_util::unit;
    use crate::game::{MapInfo, UnitType};
    use std::sync::Arc;

    fn walled_map() -> Arc<MapInfo> {
        let mut m = MapInfo::open("test", 640, 640);
        // A wall: everything with x >= 320 is blocked.
        for ty in 0..80 {
            for tx in 40..80 {
                m.walk.set(tx, ty, false);
            }
        }
        Arc::new(m)
    }

    fn play(seed: u64, frames: u32) -> Vec<Command> {
        let map = walled_map();
        let mut a = RandomAgent::new();
        a.start_episode(&EpisodeInfo {
            map: &map,
            player: 0,
            seed,
            index: 0,
        });
        let mut all = Vec::new();
        for frame in 0..frames {
            let obs = Observation {
                frame,
                player: 0,
                map: map.clone(),
                own: vec![
                    unit(1, UnitType::ProtossDragoon, 0, 250, 300),
                    unit(2, UnitType::ProtossDragoon, 0, 200, 200),
                ],
                enemies: vec![
                    unit(10, UnitType::ZergHydralisk, 1, 100, 100),
                    unit(11, UnitType::ZergHydralisk, 1, 120, 100),
                ],
                score: Default::default(),
            };
            let mut out = Vec::new();
            a.act(&obs, &mut out);
            all.extend(out);
        }
        all
    }

    #[test]
    fn moves_to_walkable_points_and_attacks_visible_enemies() {
        let cmds = play(7, 400);
        let (mut moves, mut attacks) = (0, 0);
        for c in &cmds {
            match *c {
                Command::Move { x, y, .. } => {
                    moves += 1;
                    let r = Rect::unit_box(UnitType::ProtossDragoon, x, y);
                    assert!(walled_map().walk.rect_walkable(&r), "{c:?} not walkable");
                }
                Command::Attack { target, .. } => {
                    attacks += 1;
                    assert!(target == 10 || target == 11);
                }
                _ => panic!("unexpected {c:?}"),
            }
        }
        assert!(
            moves > 10 && attacks > 10,
            "moves {moves} attacks {attacks}"
        );
        // Not every frame: orders get time to play out.
        assert!(cmds.len() < 2 * 400 / 3, "{} commands", cmds.len());
    }

    #[test]
    fn same_seed_same_play_other_seed_other_play() {
        assert_eq!(play(3, 200), play(3, 200));
        assert_ne!(play(3, 200), play(4, 200));
    }
}
