//! Decision time: a wrapper that times every `act` call of an agent (the whole team's
//! decision in one frame), so benchmarks can report p50, p99 and max per agent.

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// An agent whose `act` calls are timed, in nanoseconds, one entry per frame.
pub struct Timed {
    inner: Box<dyn Agent>,
    times_ns: Vec<u32>,
}

impl Timed {
    pub fn new(inner: Box<dyn Agent>) -> Self {
        Timed {
            inner,
            times_ns: Vec::with_capacity(4096),
        }
    }

    /// Decision time of every frame played so far, nanoseconds.
    pub fn times_ns(&self) -> &[u32] {
        &self.times_ns
    }

    /// Takes the recorded times, leaving the record empty.
    pub fn take_times(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.times_ns)
    }
}

impl Agent for Timed {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.inner.start_episode(info)
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let t = Instant::now();
        self.inner.act(obs, out);
        let ns = t.elapsed().as_nanos().min(u32::MAX as u128) as u32;
        self.times_ns.push(ns);
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.inner.counters()
    }
}

/// Quantiles of per-frame decision times, microseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DecisionTimes {
    pub frames: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl DecisionTimes {
    /// Nearest-rank quantiles of `ns` (sorted in place).
    pub fn from_ns(ns: &mut [u32]) -> Self {
        if ns.is_empty() {
            return DecisionTimes::default();
        }
        ns.sort_unstable();
        let q = |p: f64| {
            let rank = ((p * ns.len() as f64).ceil() as usize).clamp(1, ns.len());
            ns[rank - 1] as f64 / 1000.0
        };
        DecisionTimes {
            frames: ns.len() as u64,
            p50_us: q(0.50),
            p99_us: q(0.99),
            max_us: ns[ns.len() - 1] as f64 / 1000.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let mut v: Vec<u32> = (1..=100).rev().map(|i| i * 1000).collect();
        let d = DecisionTimes::from_ns(&mut v);
        assert_eq!(
            (d.frames, d.p50_us, d.p99_us, d.max_us),
            (100, 50.0, 99.0, 100.0)
        );
        assert_eq!(DecisionTimes::from_ns(&mut []), DecisionTimes::default());
    }
}
