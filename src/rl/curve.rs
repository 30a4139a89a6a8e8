//! A training run's learning curve: one row per episode (CSV), and its plot — the score of
//! every episode as a moving mean, the greedy policy's evaluations, and the expert's and
//! the learned model's levels on the same evaluation episodes as lines.

use crate::bench::svg::{Series, line_plot};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// One training episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// The episode's index in the run (0-based).
    pub episode: u32,
    /// The map's score (kills, or 1 for a win).
    pub score: f64,
    pub frames: u32,
    /// The undiscounted reward the learner was paid.
    pub reward: f64,
    /// EXPERT-LbO's φ in the episode (0 for the other learners).
    pub phi: f64,
    /// Shares of decisions that followed the expert, and that explored.
    pub advised: f64,
    pub explored: f64,
    /// The greedy policy's mean score on the evaluation episodes, after this episode (at
    /// checkpoints).
    pub eval: Option<f64>,
}

/// The reference levels on the evaluation episodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Levels {
    pub expert: f64,
    /// The behaviour model the learner started from.
    pub model: f64,
}

/// Episodes in the moving mean of the plot and the CSV.
pub const MOVING: usize = 50;

/// The mean of the last [`MOVING`] scores up to each row.
pub fn moving_mean(rows: &[CurveRow]) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows.len());
    let mut sum = 0.0;
    for (i, r) in rows.iter().enumerate() {
        sum += r.score;
        if i >= MOVING {
            sum -= rows[i - MOVING].score;
        }
        out.push(sum / (i + 1).min(MOVING) as f64);
    }
    out
}

/// The number of the last scores the moving mean covers at the end of `rows`, and their
/// mean (what the moving mean's last point is).
pub fn recent_mean(rows: &[CurveRow]) -> (usize, f64) {
    let n = rows.len().min(MOVING);
    let sum: f64 = rows[rows.len() - n..].iter().map(|r| r.score).sum();
    (n, if n == 0 { 0.0 } else { sum / n as f64 })
}

/// The curve as CSV: `episode,score,moving_mean,frames,reward,phi,advised,explored,eval`.
pub fn csv(rows: &[CurveRow]) -> String {
    let mut s = String::from("episode,score,moving_mean,frames,reward,phi,advised,explored,eval\n");
    for (r, m) in rows.iter().zip(moving_mean(rows)) {
        let _ = writeln!(
            s,
            "{},{},{:.3},{},{:.3},{:.4},{:.4},{:.4},{}",
            r.episode,
            r.score,
            m,
            r.frames,
            r.reward,
            r.phi,
            r.advised,
            r.explored,
            r.eval.map_or(String::new(), |e| format!("{e:.3}"))
        );
    }
    s
}

/// The curve as an SVG line plot.
pub fn svg(title: &str, rows: &[CurveRow], levels: &Levels) -> String {
    let last = rows.last().map_or(1.0, |r| r.episode as f64 + 1.0);
    let flat = |y: f64| vec![(0.0, y), (last, y)];
    let series = [
        Series {
            name: "training score, moving mean of 50",
            colour: "#1f77b4",
            points: rows
                .iter()
                .zip(moving_mean(rows))
                .map(|(r, m)| (r.episode as f64 + 1.0, m))
                .collect(),
        },
        Series {
            name: "greedy policy (evaluation episodes)",
            colour: "#d62728",
            points: rows
                .iter()
                .filter_map(|r| r.eval.map(|e| (r.episode as f64 + 1.0, e)))
                .collect(),
        },
        Series {
            name: "expert",
            colour: "#2ca02c",
            points: flat(levels.expert),
        },
        Series {
            name: "learned model",
            colour: "#ff7f0e",
            points: flat(levels.model),
        },
    ];
    line_plot(title, "training episode", "score", &series)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(episode: u32, score: f64) -> CurveRow {
        CurveRow {
            episode,
            score,
            frames: 10,
            reward: score,
            phi: 0.5,
            advised: 0.5,
            explored: 0.1,
            eval: (episode == 1).then_some(7.0),
        }
    }

    #[test]
    fn the_csv_has_a_row_per_episode_with_its_moving_mean() {
        let rows: Vec<CurveRow> = (0..3).map(|i| row(i, i as f64 * 2.0)).collect();
        let text = csv(&rows);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[2].starts_with("1,2,1.000,"), "{}", lines[2]);
        assert!(lines[2].ends_with(",7.000"), "{}", lines[2]);
        assert!(lines[3].starts_with("2,4,2.000,"), "{}", lines[3]);
        assert!(lines[3].ends_with(','), "no evaluation after episode 2");
    }
}
