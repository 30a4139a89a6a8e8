//! One running game of a scenario: the world plus the script (waves, triggers, score,
//! end conditions). The loop that lets two agents play it is `run::run_episode`.

use super::scenario::{Condition, MapFile, Placement, Scenario, Scoring, Vision};
use super::world::{World, WorldStats};
pub use crate::game::splitmix64;
use crate::game::{Command, MapInfo, Observation, PlayerId, Score};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The seed of episode `index` of a run seeded with `run_seed`: every agent benchmarked
/// with the same run seed meets the same seeded episodes. The run seed is mixed before the
/// index goes in, so two run seeds share no episode (with `run_seed ^ index`, run seeds
/// that differ only in low bits, such as 1 and 23, met each other's first episodes).
pub fn episode_seed(run_seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(run_seed) ^ index)
}

/// How an episode ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    pub seed: u64,
    /// Frames played.
    pub frames: u32,
    pub score: [Score; 2],
    /// The winner, if any (none at the frame limit or on a draw).
    pub winner: Option<PlayerId>,
    /// The scenario's score of player 0: its kills (`Kills`), or 1.0 / 0.0 for a win /
    /// no win (`WinLoss`).
    pub score_value: f64,
}

/// One running game: world and script state.
#[derive(Clone, Debug)]
pub struct Episode {
    file: Arc<MapFile>,
    world: World,
    seed: u64,
    /// Randomness of the script (spawn points), separate from the world's so that waves
    /// appear at the same places whatever the agents do.
    script_rng: Pcg32,
    /// Waves spawned so far, per wave entry.
    waves_spawned: Vec<u32>,
    /// Frame each trigger fired on, if it has.
    fired: Vec<Option<u32>>,
    result: Option<EpisodeResult>,
}

impl Episode {
    /// Starts an episode of `s` with `seed`: initial units placed, frame-0 waves spawned.
    pub fn new(s: &Scenario, seed: u64) -> Episode {
        let mut world = World::new(Arc::clone(&s.map), Arc::clone(&s.terrain), splitmix64(seed));
        for p in 0..2u8 {
            world.set_full_vision(p, s.file.players[p as usize].vision == Vision::Full);
        }
        let mut ep = Episode {
            file: Arc::clone(&s.file),
            world,
            seed,
            script_rng: Pcg32::seed_from_u64(splitmix64(seed ^ 0x5C41_7E00)),
            waves_spawned: vec![0; s.file.waves.len()],
            fired: vec![None; s.file.triggers.len()],
            result: None,
        };
        let file = Arc::clone(&ep.file);
        for (p, ps) in file.players.iter().enumerate() {
            for pl in &ps.units {
                ep.place(p as PlayerId, pl);
            }
        }
        ep.run_script();
        ep
    }

    pub fn frame(&self) -> u32 {
        self.world.frame()
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }
    pub fn map(&self) -> &Arc<MapInfo> {
        self.world.map()
    }
    /// The world (read-only: for tests, renderers, traces).
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn stats(&self) -> WorldStats {
        self.world.stats()
    }
    pub fn score(&self, p: PlayerId) -> Score {
        self.world.score(p)
    }

    /// What player `p` sees (fog of war applied).
    pub fn observe(&self, player: PlayerId) -> Observation {
        self.world.observe(player)
    }

    /// What player `p` sees, into reused buffers (no allocation once grown).
    pub fn observe_into(&self, player: PlayerId, out: &mut Observation) {
        self.world.observe_into(player, out)
    }

    /// Plays one frame with both players' commands; nothing happens once ended.
    pub fn step(&mut self, commands: [&[Command]; 2]) {
        if self.result.is_some() {
            return;
        }
        self.world.step(commands);
        self.run_script();
    }

    /// The result, once the episode has ended.
    pub fn result(&self) -> Option<EpisodeResult> {
        self.result.clone()
    }

    fn place(&mut self, p: PlayerId, pl: &Placement) {
        for _ in 0..pl.count {
            let (x, y) = match (&pl.region, pl.x, pl.y) {
                (Some(r), _, _) => {
                    let r = self.world.map().region(r).expect("validated region").rect;
                    (
                        self.script_rng.random_range(r.left..=r.right),
                        self.script_rng.random_range(r.top..=r.bottom),
                    )
                }
                (None, Some(x), Some(y)) => (x, y),
                _ => unreachable!("placements are validated"),
            };
            // A spot that cannot be found (a full map) drops the unit.
            let _ = self.world.spawn(p, pl.unit_type, x, y);
        }
    }

    /// Whether anything can still be spawned for player `p`: waves left, or an unfired
    /// trigger for it that fires on a frame or on another, living, player entering a
    /// region. Triggers on a region being cleared do not keep a player alive (they reward
    /// the side that did the clearing, which must be alive to do it).
    fn pending(&self, p: PlayerId) -> bool {
        let file = &self.file;
        file.waves
            .iter()
            .zip(&self.waves_spawned)
            .any(|(w, &k)| w.player == p && w.waves.is_none_or(|n| k < n))
            || file.triggers.iter().zip(&self.fired).any(|(t, f)| {
                f.is_none()
                    && t.spawn.iter().any(|s| s.player == p)
                    && match &t.when {
                        Condition::Frame { .. } => true,
                        Condition::Entered { player, .. } => {
                            *player != p && self.world.alive_count(*player) > 0
                        }
                        Condition::Cleared { .. } => false,
                    }
            })
    }

    fn run_script(&mut self) {
        let frame = self.world.frame();
        if !self.file.waves.is_empty() || !self.file.triggers.is_empty() {
            self.spawn_due(frame);
        }
        // End conditions (fields borrowed apart: no reference count taken every frame).
        let (file, world) = (&self.file, &self.world);
        let end = &file.end;
        let mut winner = None;
        let mut ended = false;
        for r in &end.reached {
            let rect = world.map().region(&r.region).expect("validated").rect;
            if world.count_in(r.player, &rect) > 0 {
                ended = true;
                winner = Some(r.player);
                break;
            }
        }
        if !ended {
            let mut out = [false; 2];
            for &p in &end.eliminated {
                out[p as usize] = world.alive_count(p) == 0 && !self.pending(p);
            }
            match out {
                [true, true] => ended = true,
                [true, false] => (ended, winner) = (true, Some(1)),
                [false, true] => (ended, winner) = (true, Some(0)),
                [false, false] => {}
            }
        }
        if !ended && frame >= end.frame_limit {
            ended = true;
        }
        if ended {
            let score = [world.score(0), world.score(1)];
            let score_value = match file.scoring {
                Scoring::Kills => score[0].kills as f64,
                Scoring::WinLoss => f64::from(u8::from(winner == Some(0))),
            };
            self.result = Some(EpisodeResult {
                seed: self.seed,
                frames: frame,
                score,
                winner,
                score_value,
            });
        }
    }

    /// Spawns the waves due by `frame` and the units of the triggers that fire now.
    fn spawn_due(&mut self, frame: u32) {
        let file = Arc::clone(&self.file);
        // Waves.
        for (i, w) in file.waves.iter().enumerate() {
            loop {
                let k = self.waves_spawned[i];
                if w.waves.is_some_and(|n| k >= n) {
                    break;
                }
                let due = (w.start as u64) + (k as u64) * (w.every as u64);
                if due > frame as u64 {
                    break;
                }
                let count =
                    (w.count as u64 + k as u64 * w.growth as u64).min(w.max_count as u64) as u32;
                let region = w.regions[k as usize % w.regions.len()].clone();
                let pl = Placement {
                    unit_type: w.unit_type,
                    count: count.max(1),
                    x: None,
                    y: None,
                    region: Some(region),
                };
                if count > 0 {
                    self.place(w.player, &pl);
                }
                self.waves_spawned[i] += 1;
            }
        }
        // Triggers (one shot each).
        for (i, t) in file.triggers.iter().enumerate() {
            if self.fired[i].is_some() {
                continue;
            }
            if let Some(after) = &t.after {
                let j = file
                    .triggers
                    .iter()
                    .position(|o| &o.name == after)
                    .expect("validated");
                if self.fired[j].is_none_or(|f| f >= frame) {
                    continue;
                }
            }
            let holds = match &t.when {
                Condition::Frame { frame: f } => frame >= *f,
                Condition::Entered { player, region } => {
                    let r = self.world.map().region(region).expect("validated").rect;
                    self.world.count_in(*player, &r) > 0
                }
                Condition::Cleared { player, region } => {
                    let r = self.world.map().region(region).expect("validated").rect;
                    self.world.count_in(*player, &r) == 0
                }
            };
            if holds {
                self.fired[i] = Some(frame);
                for s in &t.spawn {
                    self.place(s.player, &s.placement());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::episode_seed;
    use std::collections::HashSet;

    #[test]
    fn run_seeds_share_no_episode() {
        // The training runs use seed 1, held-out checks 23 and benchmarks 1001: their
        // first thousand episodes must be different episodes.
        let set = |run: u64| {
            (0..1000)
                .map(|i| episode_seed(run, i))
                .collect::<HashSet<_>>()
        };
        let (a, b, c) = (set(1), set(23), set(1001));
        assert_eq!(a.len(), 1000);
        assert!(a.is_disjoint(&b) && a.is_disjoint(&c) && b.is_disjoint(&c));
    }
}
