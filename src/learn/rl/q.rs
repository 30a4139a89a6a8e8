//! Action values Q(s, a) = Σ w[f, a] over the active binary features f of state s (a
//! tabular state is a single feature), and their SARSA(λ) update with replacing
//! eligibility traces (Sutton & Barto, *Reinforcement Learning*, 2nd ed., §12.7).
//!
//! Features index a weight table of 2^bits rows (collisions of hashed keys share a row, as
//! in tile coding's hashing). Weights are f32 updated in a fixed order, so the same
//! sequence of experience gives the same table, bit for bit.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The learning rates of SARSA(λ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SarsaParams {
    /// Step size, shared over the active features (each gets α / their number).
    pub alpha: f32,
    /// Discount per frame (a decision held for k frames discounts by γ^k).
    pub gamma: f32,
    /// Trace decay λ per frame.
    pub lambda: f32,
}

impl Default for SarsaParams {
    /// α 0.1, γ 0.99 and λ 0.95 per frame: a horizon of about 100 frames (4 s of game
    /// time), the time a Vulture's kite takes from shot to shot.
    fn default() -> Self {
        SarsaParams {
            alpha: 0.1,
            gamma: 0.99,
            lambda: 0.95,
        }
    }
}

/// A linear action-value function over hashed binary features.
#[derive(Clone, Debug, PartialEq)]
pub struct QFunction {
    actions: usize,
    bits: u8,
    /// `weights[row * actions + a]`.
    weights: Vec<f32>,
}

impl QFunction {
    /// All-zero values for `actions` actions over 2^`bits` feature rows.
    pub fn new(actions: usize, bits: u8) -> Self {
        QFunction {
            actions,
            bits,
            weights: vec![0.0; actions << bits],
        }
    }

    /// A function from its weights (as [`weights`](Self::weights) gives them); `None` when
    /// their number is not `actions × 2^bits`.
    pub fn from_weights(actions: usize, bits: u8, weights: Vec<f32>) -> Option<Self> {
        (bits <= 30 && weights.len() == actions << bits).then_some(QFunction {
            actions,
            bits,
            weights,
        })
    }

    pub fn actions(&self) -> usize {
        self.actions
    }

    pub fn bits(&self) -> u8 {
        self.bits
    }

    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// The row of a feature key.
    pub fn row(&self, key: u64) -> u32 {
        (crate::game::splitmix64(key) & ((1u64 << self.bits) - 1)) as u32
    }

    /// Q(s, a) for the active rows `rows` of s.
    pub fn value(&self, rows: &[u32], a: usize) -> f32 {
        rows.iter()
            .map(|&r| self.weights[r as usize * self.actions + a])
            .sum()
    }

    /// Q(s, ·) into `out` (one value per action).
    pub fn values(&self, rows: &[u32], out: &mut [f32]) {
        out.fill(0.0);
        for &r in rows {
            let w = &self.weights[r as usize * self.actions..][..self.actions];
            for (o, &x) in out.iter_mut().zip(w) {
                *o += x;
            }
        }
    }
}

/// One learner's eligibility traces: (weight index, eligibility), in the order they were
/// first set; traces below [`Traces::FLOOR`] are dropped.
#[derive(Clone, Debug, Default)]
pub struct Traces {
    entries: Vec<(u32, f32)>,
    at: HashMap<u32, usize>,
}

impl Traces {
    /// Eligibility below which a trace is dropped.
    pub const FLOOR: f32 = 1e-3;

    pub fn clear(&mut self) {
        self.entries.clear();
        self.at.clear();
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Replacing traces: the active rows of the action just taken get eligibility 1.
    pub fn visit(&mut self, q: &QFunction, rows: &[u32], a: usize) {
        for &r in rows {
            let i = r * q.actions as u32 + a as u32;
            match self.at.get(&i) {
                Some(&k) => self.entries[k].1 = 1.0,
                None => {
                    self.at.insert(i, self.entries.len());
                    self.entries.push((i, 1.0));
                }
            }
        }
    }

    /// The SARSA(λ) step after a decision held `frames` frames: with TD error `delta`,
    /// w += α / `active` · δ · e for every trace, then e *= (γλ)^frames.
    pub fn update(
        &mut self,
        q: &mut QFunction,
        p: &SarsaParams,
        delta: f32,
        active: usize,
        frames: u32,
    ) {
        let step = p.alpha / active.max(1) as f32 * delta;
        for &(i, e) in &self.entries {
            q.weights[i as usize] += step * e;
        }
        let decay = (p.gamma * p.lambda).powi(frames as i32);
        for t in &mut self.entries {
            t.1 *= decay;
        }
        if self.entries.iter().any(|t| t.1 < Self::FLOOR) {
            self.entries.retain(|t| t.1 >= Self::FLOOR);
            self.at.clear();
            for (k, t) in self.entries.iter().enumerate() {
                self.at.insert(t.0, k);
            }
        }
    }
}

/// The TD error of SARSA: r + γ^frames · Q(s′, a′) − Q(s, a); `next` is `None` at the
/// end of the episode (Q of the terminal state is 0).
pub fn td_error(p: &SarsaParams, reward: f32, frames: u32, q_now: f32, next: Option<f32>) -> f32 {
    reward + next.map_or(0.0, |n| p.gamma.powi(frames as i32) * n) - q_now
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A corridor of `n` cells: action 1 steps right, action 0 stays; reaching the end
    /// pays 1. SARSA(λ) with greedy play after exploration learns to step right from
    /// every cell, and the start's value approaches γ^(n-2) (n − 1 steps, the last one paid).
    #[test]
    fn sarsa_lambda_learns_the_corridor_values() {
        let n = 6u64;
        let p = SarsaParams {
            alpha: 0.5,
            gamma: 0.9,
            lambda: 0.8,
        };
        let mut q = QFunction::new(2, 8);
        let mut tr = Traces::default();
        let mut rng = 12345u64;
        for _ in 0..400 {
            tr.clear();
            let mut s = 0u64;
            let pick = |q: &QFunction, s: u64, rng: &mut u64| {
                *rng = crate::game::splitmix64(*rng);
                if *rng % 10 < 3 {
                    (*rng >> 8) as usize % 2
                } else {
                    let r = [q.row(s)];
                    usize::from(q.value(&r, 1) >= q.value(&r, 0))
                }
            };
            let mut a = pick(&q, s, &mut rng);
            for _ in 0..50 {
                let rows = [q.row(s)];
                tr.visit(&q, &rows, a);
                let s2 = if a == 1 { s + 1 } else { s };
                let q_now = q.value(&rows, a);
                if s2 == n - 1 {
                    let d = td_error(&p, 1.0, 1, q_now, None);
                    tr.update(&mut q, &p, d, 1, 1);
                    break;
                }
                let a2 = pick(&q, s2, &mut rng);
                let d = td_error(&p, 0.0, 1, q_now, Some(q.value(&[q.row(s2)], a2)));
                tr.update(&mut q, &p, d, 1, 1);
                s = s2;
                a = a2;
            }
        }
        for s in 0..n - 1 {
            let r = [q.row(s)];
            assert!(
                q.value(&r, 1) > q.value(&r, 0),
                "cell {s}: {:?}",
                [q.value(&r, 0), q.value(&r, 1)]
            );
        }
        let v0 = q.value(&[q.row(0)], 1);
        let want = 0.9f32.powi(n as i32 - 2);
        assert!(
            (v0 - want).abs() < 0.1,
            "start value {v0}, want about {want}"
        );
    }

    #[test]
    fn traces_decay_and_drop_below_the_floor() {
        let p = SarsaParams {
            alpha: 1.0,
            gamma: 0.5,
            lambda: 0.5,
        };
        let mut q = QFunction::new(3, 4);
        let mut tr = Traces::default();
        tr.visit(&q, &[1, 2], 2);
        tr.update(&mut q, &p, 1.0, 2, 1);
        // Each of the two rows got α/2 · δ · 1.
        assert_eq!(q.value(&[1], 2), 0.5);
        assert_eq!(q.value(&[1, 2], 2), 1.0);
        assert_eq!(q.value(&[1, 2], 0), 0.0);
        // (γλ)^5 = 1/1024 < FLOOR after one more 5-frame step: the traces are gone.
        tr.update(&mut q, &p, 1.0, 2, 5);
        assert!(tr.is_empty());
        assert_eq!(q.value(&[1], 2), 0.5 + 0.5 * 0.25);
    }
}
