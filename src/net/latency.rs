//! Latency samples and their summary (p50/p99/max), microseconds.

use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Collected latency samples, microseconds.
#[derive(Clone, Debug, Default)]
pub struct Latencies {
    us: Vec<u32>,
}

/// Percentiles of a set of latencies, microseconds (nearest rank).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    pub count: u64,
    pub p50_us: u32,
    pub p99_us: u32,
    pub max_us: u32,
    pub mean_us: f64,
}

impl Latencies {
    pub fn push(&mut self, d: Duration) {
        self.us.push(d.as_micros().min(u32::MAX as u128) as u32);
    }

    pub fn len(&self) -> usize {
        self.us.len()
    }

    pub fn is_empty(&self) -> bool {
        self.us.is_empty()
    }

    /// p50, p99 (nearest rank: the smallest sample with at least that share at or below
    /// it), max and mean; all zero without samples.
    pub fn summary(&self) -> LatencySummary {
        if self.us.is_empty() {
            return LatencySummary::default();
        }
        let mut v = self.us.clone();
        v.sort_unstable();
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        LatencySummary {
            count: v.len() as u64,
            p50_us: rank(0.50),
            p99_us: rank(0.99),
            max_us: v[v.len() - 1],
            mean_us: v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64,
        }
    }
}

impl std::fmt::Display for LatencySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "p50 {} µs, p99 {} µs, max {} µs over {} frames",
            self.p50_us, self.p99_us, self.max_us, self.count
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut l = Latencies::default();
        for us in (1..=100).rev() {
            l.push(Duration::from_micros(us));
        }
        let s = l.summary();
        assert_eq!((s.count, s.p50_us, s.p99_us, s.max_us), (100, 50, 99, 100));
        assert!((s.mean_us - 50.5).abs() < 1e-9);
        assert_eq!(Latencies::default().summary(), LatencySummary::default());
    }
}
