//! The episode runner: the one loop in which agents play a scenario of the emulator.
//! Benchmarks, recording, DAgger's rollouts and the network server all play through it,
//! so an episode seeded the same way is the same episode, bit for bit, whoever drives it.
//!
//! * [`run_episode`] — two in-process agents play one episode.
//! * [`Game`] — one episode stepped by a caller that gets the commands elsewhere (the
//!   server, whose player 0 is a bot across a socket).
//! * [`record`] — `qsrmicro record`: an agent's episodes into a learning trace, its
//!   commands perturbed as they are played with [`perturb`] (DART).
//! * [`report`] — what a set of episodes scored: the benchmark table's rows.

pub mod perturb;
pub mod record;
mod recorder;
pub mod report;

pub use recorder::Recorder;

use crate::game::{Agent, Command, EpisodeInfo, Observation, PlayerId};
use crate::sim::{Episode, EpisodeResult, Scenario, episode_seed, splitmix64};

/// The seed agent `player` is given in the episode seeded `episode_seed`: a stream apart
/// from the emulator's, the same in-process and over the network.
pub fn agent_seed(episode_seed: u64, player: PlayerId) -> u64 {
    splitmix64(episode_seed ^ (0xA6E7 + player as u64))
}

/// One episode being played: the emulator's [`Episode`] plus what the players are told.
/// The caller observes, decides both players' commands and steps.
pub struct Game<'s> {
    scenario: &'s Scenario,
    episode: Episode,
    /// The episode's index in its run ([`EpisodeInfo::index`]).
    index: u32,
}

impl<'s> Game<'s> {
    /// Starts the episode of `s` seeded `seed`, with the map's goal routes ready for its
    /// unit types (so no agent's decision pays for them).
    pub fn new(scenario: &'s Scenario, seed: u64) -> Self {
        scenario.map().prepare_goal_routes(scenario.unit_types());
        Game {
            scenario,
            episode: Episode::new(scenario, seed),
            index: 0,
        }
    }

    /// Episode `index` of a run seeded `run_seed`: seeded `episode_seed(run_seed, index)`,
    /// and its agents told the index.
    pub fn nth(scenario: &'s Scenario, run_seed: u64, index: u32) -> Self {
        Game {
            index,
            ..Game::new(scenario, episode_seed(run_seed, index as u64))
        }
    }

    /// What `player`'s agent is told before the first frame.
    pub fn info(&self, player: PlayerId) -> EpisodeInfo<'s> {
        EpisodeInfo {
            map: self.scenario.map(),
            player,
            seed: agent_seed(self.episode.seed(), player),
            index: self.index,
        }
    }

    /// The running episode (frame, scores, the world).
    pub fn episode(&self) -> &Episode {
        &self.episode
    }

    /// What `player` sees now, into a reused buffer.
    pub fn observe_into(&self, player: PlayerId, out: &mut Observation) {
        self.episode.observe_into(player, out)
    }

    /// Plays one frame with both players' commands.
    pub fn step(&mut self, commands: [&[Command]; 2]) {
        self.episode.step(commands)
    }

    /// The result, once the episode has ended.
    pub fn result(&self) -> Option<EpisodeResult> {
        self.episode.result()
    }
}

/// Plays one episode of `s` seeded `seed` with `agents[0]` as player 0 and `agents[1]` as
/// player 1 (the agents are told it is the first of its run; see [`run_nth_episode`]).
pub fn run_episode(s: &Scenario, agents: [&mut dyn Agent; 2], seed: u64) -> EpisodeResult {
    play(Game::new(s, seed), agents)
}

/// Plays episode `index` of a run of `s` seeded `run_seed` ([`Game::nth`]): what
/// benchmarks and recording play, so agents know how many episodes came before.
pub fn run_nth_episode(
    s: &Scenario,
    agents: [&mut dyn Agent; 2],
    run_seed: u64,
    index: u32,
) -> EpisodeResult {
    play(Game::nth(s, run_seed, index), agents)
}

fn play(mut game: Game<'_>, agents: [&mut dyn Agent; 2]) -> EpisodeResult {
    let [a0, a1] = agents;
    let mut agents: [&mut dyn Agent; 2] = [a0, a1];
    for (p, a) in agents.iter_mut().enumerate() {
        a.start_episode(&game.info(p as PlayerId));
    }
    let mut obs = [Observation::default(), Observation::default()];
    let mut cmds: [Vec<Command>; 2] = [Vec::new(), Vec::new()];
    loop {
        if let Some(r) = game.result() {
            return r;
        }
        for p in 0..2 {
            game.observe_into(p as PlayerId, &mut obs[p]);
            cmds[p].clear();
            agents[p].act(&obs[p], &mut cmds[p]);
        }
        game.step([&cmds[0], &cmds[1]]);
    }
}
