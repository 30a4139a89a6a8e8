//! The player's side of the game: what an agent is told when an episode starts and the
//! trait every player implements. It lives with the shared vocabulary so that the runner,
//! the emulator's callers and the network all speak of agents without knowing any of them.

use super::{Command, Decision, MapInfo, Observation, PlayerId};

/// What an agent is told when an episode starts.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeInfo<'a> {
    pub map: &'a MapInfo,
    /// The player slot the agent controls.
    pub player: PlayerId,
    /// Seed of the episode; agents that use chance seed their streams from it so the
    /// same episode seed gives the same play, bit for bit.
    pub seed: u64,
    /// The episode's index in its run (0-based; episode `i` of a run seeded `s` is seeded
    /// `episode_seed(s, i)`): how many episodes the player has played before, which a
    /// demonstrator that learns as people do ([`human`](../agents/human)) improves over.
    pub index: u32,
}

/// A player of the game.
pub trait Agent: Send {
    /// A short name for tables and logs (`expert`, `learned:models/kiting.json`).
    fn name(&self) -> String;

    /// Called once before the first frame of every episode.
    fn start_episode(&mut self, _info: &EpisodeInfo<'_>) {}

    /// Decides this frame's commands; pushes them onto `out` (which is empty on entry).
    /// Units not commanded keep their current order.
    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>);

    /// Counts the agent keeps about its play this episode (name, value), summed over
    /// episodes by benchmarks; e.g. the learned agent's flips and cancelled shots.
    fn counters(&self) -> Vec<(&'static str, u64)> {
        Vec::new()
    }

    /// Asks the agent to explain each decision it makes from now on ([`Agent::decisions`]),
    /// for a viewer; off by default, so that play pays nothing for it. Explaining never
    /// changes what the agent plays. Agents that cannot explain ignore it.
    fn set_explaining(&mut self, _on: bool) {}

    /// The explanations of the decisions of the last [`Agent::act`], one per unit decided
    /// for, while explaining; empty for agents that do not explain.
    fn decisions(&self) -> &[Decision] {
        &[]
    }
}
