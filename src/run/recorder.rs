//! Recording what an agent sees and does, frame by frame, while it plays.

use super::perturb::Perturber;
use crate::game::{Agent, Command, EpisodeInfo, Observation};
use crate::trace::FrameRecord;

/// Wraps an agent: it plays unchanged, and every frame's observation and commands are
/// kept as a [`FrameRecord`] until [`Recorder::take_frames`]. With a [`Perturber`]
/// (DART), the commands kept are the agent's and the ones played are perturbed.
pub struct Recorder<'a> {
    inner: &'a mut dyn Agent,
    episode: u32,
    frames: Vec<FrameRecord>,
    noise: Option<Perturber>,
}

impl<'a> Recorder<'a> {
    pub fn new(inner: &'a mut dyn Agent) -> Self {
        Recorder {
            inner,
            episode: 0,
            frames: Vec::new(),
            noise: None,
        }
    }

    /// Perturbs the commands played from now on (`None`: plays them as given); the
    /// recorded commands stay the agent's.
    pub fn set_noise(&mut self, noise: Option<Perturber>) {
        self.noise = noise;
    }

    /// The perturbation in use, with its counts.
    pub fn noise(&self) -> Option<&Perturber> {
        self.noise.as_ref()
    }

    /// Sets the episode index written into the next frames.
    pub fn set_episode(&mut self, episode: u32) {
        self.episode = episode;
    }

    /// The frames recorded since the last call.
    pub fn take_frames(&mut self) -> Vec<FrameRecord> {
        std::mem::take(&mut self.frames)
    }
}

impl Agent for Recorder<'_> {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.frames.clear();
        self.inner.start_episode(info);
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.inner.act(obs, out);
        self.frames.push(FrameRecord {
            episode: self.episode,
            obs: obs.clone(),
            commands: out.clone(),
        });
        if let Some(p) = &mut self.noise {
            p.apply(obs, out);
        }
    }
}
