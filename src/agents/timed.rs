//! Decision time: a wrapper that times every `act` call of an agent (the whole team's
//! decision in one frame), so benchmarks can report p50, p99 and max per agent.
//!
//! Wall time counts whatever the host does meanwhile: on a loaded machine a decision of
//! 0.2 ms of CPU can take 80 ms of wall time when the scheduler runs another process in
//! between. [`DecisionClock::Thread`] measures the deciding thread's CPU time instead,
//! which is what a bot's own code costs.

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Which clock times a decision.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DecisionClock {
    /// Elapsed time (`Instant`, read through the vDSO, about 25 ns a reading).
    #[default]
    Wall,
    /// CPU time of the deciding thread (`CLOCK_THREAD_CPUTIME_ID`, a system call of
    /// about a microsecond a pair of readings, which dominates the figures of an agent
    /// as cheap as `builtin`); elapsed time where the platform has no such clock.
    Thread,
}

impl std::str::FromStr for DecisionClock {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "wall" => Ok(DecisionClock::Wall),
            "thread" => Ok(DecisionClock::Thread),
            _ => Err(format!("unknown clock `{s}` (known: wall, thread)")),
        }
    }
}

impl DecisionClock {
    /// Now on this clock, nanoseconds from an arbitrary origin.
    fn now_ns(self, origin: Instant) -> u64 {
        match self {
            DecisionClock::Wall => origin.elapsed().as_nanos() as u64,
            DecisionClock::Thread => {
                thread_cpu_ns().unwrap_or_else(|| origin.elapsed().as_nanos() as u64)
            }
        }
    }
}

/// CPU time of the calling thread, nanoseconds (std has no thread CPU clock, hence libc).
#[cfg(unix)]
fn thread_cpu_ns() -> Option<u64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the call only writes it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then(|| ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
}

#[cfg(not(unix))]
fn thread_cpu_ns() -> Option<u64> {
    None
}

/// An agent whose `act` calls are timed, in nanoseconds, one entry per frame.
pub struct Timed {
    inner: Box<dyn Agent>,
    times_ns: Vec<u32>,
    clock: DecisionClock,
    origin: Instant,
}

impl Timed {
    pub fn new(inner: Box<dyn Agent>) -> Self {
        Timed::with_clock(inner, DecisionClock::Wall)
    }

    /// An agent timed by `clock`.
    pub fn with_clock(inner: Box<dyn Agent>, clock: DecisionClock) -> Self {
        Timed {
            inner,
            times_ns: Vec::with_capacity(4096),
            clock,
            origin: Instant::now(),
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
        let t = self.clock.now_ns(self.origin);
        self.inner.act(obs, out);
        let ns = self.clock.now_ns(self.origin).saturating_sub(t);
        self.times_ns.push(ns.min(u32::MAX as u64) as u32);
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.inner.counters()
    }

    fn set_explaining(&mut self, on: bool) {
        self.inner.set_explaining(on)
    }

    fn decisions(&self) -> &[crate::game::Decision] {
        self.inner.decisions()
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

    /// Spins until this thread has used `ns` of CPU time (or, without a thread clock,
    /// that much wall time).
    fn spin(ns: u64) {
        let origin = Instant::now();
        let t0 = DecisionClock::Thread.now_ns(origin);
        while DecisionClock::Thread.now_ns(origin) - t0 < ns {
            std::hint::black_box(0u64);
        }
    }

    struct Sleeper;
    impl Agent for Sleeper {
        fn name(&self) -> String {
            "sleeper".into()
        }
        fn act(&mut self, _: &Observation, _: &mut Vec<Command>) {
            // Asleep, the thread uses no CPU: the wall clock sees 20 ms, the thread's
            // CPU clock almost nothing; then 1 ms of work that both see.
            std::thread::sleep(std::time::Duration::from_millis(20));
            spin(1_000_000);
        }
    }

    #[test]
    fn the_thread_clock_leaves_out_time_the_thread_did_not_run() {
        let obs = Observation::default();
        let mut out = Vec::new();
        let mut wall = Timed::with_clock(Box::new(Sleeper), DecisionClock::Wall);
        wall.act(&obs, &mut out);
        assert!(wall.times_ns()[0] >= 21_000_000, "{:?}", wall.times_ns());
        if thread_cpu_ns().is_some() {
            let mut cpu = Timed::with_clock(Box::new(Sleeper), DecisionClock::Thread);
            cpu.act(&obs, &mut out);
            let t = cpu.times_ns()[0];
            assert!((1_000_000..15_000_000).contains(&t), "{t} ns of CPU");
        }
    }
}
