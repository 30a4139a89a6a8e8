//! EXPERT-LbO's schedule of φ, the probability of following the learned model: it starts
//! high and is annealed by an acceptance rule. After every window of episodes the window's
//! mean score is compared with the first window's (the level the model-led learner starts
//! at): while the learner's own choices keep at least `accept` of it, φ is multiplied by
//! `decay` (the learner is trusted with more decisions), down to `phi_min`; when they do
//! not, φ is divided by `decay` again, up to the start. The thesis's learner settled at
//! σ / φ = 0.85 / 0.15, `phi_min`'s default.

use serde::{Deserialize, Serialize};

/// The schedule's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Anneal {
    /// φ at the first episode.
    pub phi: f64,
    pub phi_min: f64,
    /// Factor per accepted window (0 < decay ≤ 1).
    pub decay: f64,
    /// Episodes per window.
    pub window: u32,
    /// Share of the first window's mean score a window must keep to be accepted.
    pub accept: f64,
}

impl Default for Anneal {
    fn default() -> Self {
        Anneal {
            phi: 0.9,
            phi_min: 0.15,
            decay: 0.85,
            window: 20,
            accept: 0.95,
        }
    }
}

/// Where the schedule stands.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnnealState {
    pub phi: f64,
    /// The first window's mean score, once it is complete.
    pub reference: Option<f64>,
    /// Scores of the current window.
    pub scores: Vec<f64>,
    /// Windows accepted and refused so far.
    pub accepted: u32,
    pub refused: u32,
}

impl Anneal {
    pub fn start(&self) -> AnnealState {
        AnnealState {
            phi: self.phi,
            reference: None,
            scores: Vec::new(),
            accepted: 0,
            refused: 0,
        }
    }

    /// The state after an episode that scored `score`.
    pub fn after_episode(&self, s: &AnnealState, score: f64) -> AnnealState {
        let mut n = s.clone();
        n.scores.push(score);
        if n.scores.len() < self.window.max(1) as usize {
            return n;
        }
        let mean = n.scores.iter().sum::<f64>() / n.scores.len() as f64;
        n.scores.clear();
        match n.reference {
            None => {
                n.reference = Some(mean);
                n.phi = (n.phi * self.decay).max(self.phi_min);
            }
            Some(r) if mean >= self.accept * r => {
                n.accepted += 1;
                n.phi = (n.phi * self.decay).max(self.phi_min);
            }
            Some(_) => {
                n.refused += 1;
                n.phi = (n.phi / self.decay).min(self.phi);
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_falls_while_the_score_holds_and_rises_when_it_drops() {
        let a = Anneal {
            phi: 0.8,
            phi_min: 0.2,
            decay: 0.5,
            window: 2,
            accept: 0.9,
        };
        let mut s = a.start();
        for score in [10.0, 10.0] {
            s = a.after_episode(&s, score);
        }
        assert_eq!(s.reference, Some(10.0));
        assert_eq!(s.phi, 0.4);
        for score in [9.5, 9.5] {
            s = a.after_episode(&s, score);
        }
        assert_eq!((s.phi, s.accepted), (0.2, 1));
        // At the floor it stays.
        for score in [12.0, 12.0] {
            s = a.after_episode(&s, score);
        }
        assert_eq!(s.phi, 0.2);
        // A window below 90 % of the first: the expert is followed more again.
        s = a.after_episode(&s, 5.0);
        assert_eq!(s.phi, 0.2, "mid-window nothing changes");
        s = a.after_episode(&s, 5.0);
        assert_eq!((s.phi, s.refused), (0.4, 1));
    }
}
