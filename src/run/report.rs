//! What a set of episodes scored: one row per agent (score mean ± sd, win rate with its
//! Wilson interval, episode length, decision times) and the tables they print as. The
//! benchmark and the network server both report in these rows, so `serve --json` and
//! `bench --json` are the same object.

use crate::agents::timed::DecisionTimes;
use crate::sim::{EpisodeResult, Scoring};
use serde::{Deserialize, Serialize};

/// The scores of one agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentResult {
    pub agent: String,
    /// Episodes actually played (fewer than asked when interrupted).
    pub episodes: u32,
    pub score_mean: f64,
    /// Sample standard deviation of the score (0 for one episode).
    pub score_sd: f64,
    /// Share of episodes player 0 won, 0..1.
    pub win_rate: f64,
    /// Wilson 95 % interval of the win rate.
    pub win_rate_ci95: [f64; 2],
    /// Mean episode length, frames.
    pub frames_mean: f64,
    pub episodes_per_second: f64,
    pub sim_frames_per_second: f64,
    /// Decision time per frame for the whole team (one `act` call), microseconds:
    /// median, 99th percentile and maximum over every frame of every episode.
    #[serde(default)]
    pub decision_us_p50: f64,
    #[serde(default)]
    pub decision_us_p99: f64,
    #[serde(default)]
    pub decision_us_max: f64,
    /// For a `learned:` agent benchmarked alongside `expert`: its mean score (win rate
    /// on win/loss maps) as a fraction of the expert's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction_of_expert: Option<f64>,
    /// The agent's own counts (`Agent::counters`) summed over the episodes, e.g. the
    /// learned agent's `flips` and `cancelled_shots`.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub counters: std::collections::BTreeMap<String, u64>,
}

/// A benchmark table: one scenario, several agents, the same episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    pub map: String,
    pub episodes: u32,
    pub seed: u64,
    pub scoring: Scoring,
    /// Simulated frames per second of wall time over the whole run (agents included).
    pub sim_frames_per_second: f64,
    pub results: Vec<AgentResult>,
    /// Whether the run was interrupted (Ctrl-C) and the results are partial.
    pub interrupted: bool,
}

/// Mean and sample standard deviation.
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (m, 0.0);
    }
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

/// Wilson score interval (95 %) of `wins` out of `n`.
pub fn wilson95(wins: u32, n: u32) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (z, n, p) = (1.96f64, n as f64, wins as f64 / n as f64);
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

/// The scores of agent `name` over `results` (player 0's episodes), played in `secs`
/// seconds of wall time, with its decision times. Shared by the in-process benchmark and
/// `qsrmicro serve`.
pub fn summarize(
    name: String,
    results: &[EpisodeResult],
    secs: f64,
    dt: DecisionTimes,
) -> AgentResult {
    let secs = secs.max(1e-9);
    let scores: Vec<f64> = results.iter().map(|r| r.score_value).collect();
    let (score_mean, score_sd) = mean_sd(&scores);
    let wins = results.iter().filter(|r| r.winner == Some(0)).count() as u32;
    let n = results.len() as u32;
    let frames: u64 = results.iter().map(|r| r.frames as u64).sum();
    AgentResult {
        agent: name,
        episodes: n,
        score_mean,
        score_sd,
        win_rate: if n == 0 { 0.0 } else { wins as f64 / n as f64 },
        win_rate_ci95: wilson95(wins, n),
        frames_mean: if n == 0 {
            0.0
        } else {
            frames as f64 / n as f64
        },
        episodes_per_second: n as f64 / secs,
        sim_frames_per_second: frames as f64 / secs,
        decision_us_p50: dt.p50_us,
        decision_us_p99: dt.p99_us,
        decision_us_max: dt.max_us,
        fraction_of_expert: None,
        counters: Default::default(),
    }
}

/// The headline figure of a result: mean kills, or the win rate on win/loss maps.
pub fn headline(scoring: Scoring, a: &AgentResult) -> f64 {
    match scoring {
        Scoring::Kills => a.score_mean,
        Scoring::WinLoss => a.win_rate,
    }
}

/// Sets each `learned:`, `oracle` and `handover:` agent's score as a fraction of the
/// `expert`'s (when both ran).
pub fn set_fractions(scoring: Scoring, results: &mut [AgentResult]) {
    let Some(e) = results
        .iter()
        .find(|a| a.agent == "expert")
        .map(|a| headline(scoring, a))
    else {
        return;
    };
    for a in results.iter_mut() {
        let compared = ["learned:", "oracle", "handover:"];
        if compared.iter().any(|p| a.agent.starts_with(p)) && e > 0.0 {
            a.fraction_of_expert = Some(headline(scoring, a) / e);
        }
    }
}

/// The report as a text table: score mean ± sd (kills maps) or win rate with its 95 %
/// interval (win/loss maps), mean episode length, the learned agents' fraction of the
/// expert, and decision time per frame.
pub fn format_report(r: &BenchReport) -> String {
    let mut out = format!(
        "map {} — {} episodes, seed {}{}\n",
        r.map,
        r.episodes,
        r.seed,
        if r.interrupted {
            " (interrupted: partial results)"
        } else {
            ""
        }
    );
    let head = match r.scoring {
        Scoring::Kills => "kills (mean ± sd)",
        Scoring::WinLoss => "win rate [95 % interval]",
    };
    out.push_str(&format!(
        "{:<40} {:>5} {:>26} {:>9} {:>10} {:>13} {:>13} {:>13}\n",
        "agent",
        "eps",
        head,
        "frames",
        "× expert",
        "decide p50 µs",
        "decide p99 µs",
        "decide max µs"
    ));
    for a in &r.results {
        let score = score_cell(r.scoring, a);
        let frac = a
            .fraction_of_expert
            .map_or("".to_string(), |f| format!("{:.1} %", 100.0 * f));
        out.push_str(&format!(
            "{:<40} {:>5} {:>26} {:>9.1} {:>10} {:>13.1} {:>13.1} {:>13.1}\n",
            a.agent,
            a.episodes,
            score,
            a.frames_mean,
            frac,
            a.decision_us_p50,
            a.decision_us_p99,
            a.decision_us_max
        ));
    }
    for a in r.results.iter().filter(|a| !a.counters.is_empty()) {
        let words = if a.counters.contains_key("decisions") {
            format_realisation(&a.counters)
        } else {
            // Other agents' counts (a human-like agent's actions, say), per episode.
            let per = a.episodes.max(1) as f64;
            a.counters
                .iter()
                .map(|(k, v)| format!("{k} {:.1}", *v as f64 / per))
                .collect::<Vec<_>>()
                .join(", ")
                + " per episode"
        };
        out.push_str(&format!("  {}: {}\n", a.agent, words));
    }
    out
}

/// The realisation counts of a learned or oracle agent in words: attack/move flips per
/// decision, shots cancelled inside the attack animation and pending shots interrupted
/// (per episode), and how often the realised command missed the predicted QSR.
pub fn format_realisation(c: &std::collections::BTreeMap<String, u64>) -> String {
    let g = |k: &str| c.get(k).copied().unwrap_or(0);
    let decisions = g("decisions").max(1) as f64;
    let commands =
        (g("moves") + g("attacks") + g("stops") + g("nudged") + g("steered")).max(1) as f64;
    format!(
        "flips {:.2} % of decisions, cancelled shots {}, interrupted pending shots {}, commands {:.1} % of decisions, inexact {:.1} % of commands (mean CN distance {:.2}), guarded {}, nudged {}, steered {}",
        100.0 * g("flips") as f64 / decisions,
        g("cancelled_shots"),
        g("interrupted_shots"),
        100.0 * commands / decisions,
        100.0 * g("inexact") as f64 / commands,
        g("distance_sum") as f64 / g("inexact").max(1) as f64,
        g("guarded"),
        g("nudged"),
        g("steered"),
    )
}

/// The report as CSV, one row per agent, with a header row.
pub fn format_csv(r: &BenchReport) -> String {
    let mut out = String::from(
        "map,agent,episodes,seed,score_mean,score_sd,win_rate,win_rate_lo,win_rate_hi,frames_mean,fraction_of_expert,decision_us_p50,decision_us_p99,decision_us_max\n",
    );
    for a in &r.results {
        let agent = if a.agent.contains([',', '"']) {
            format!("\"{}\"", a.agent.replace('"', "\"\""))
        } else {
            a.agent.clone()
        };
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.map,
            agent,
            a.episodes,
            r.seed,
            a.score_mean,
            a.score_sd,
            a.win_rate,
            a.win_rate_ci95[0],
            a.win_rate_ci95[1],
            a.frames_mean,
            a.fraction_of_expert
                .map_or(String::new(), |f| f.to_string()),
            a.decision_us_p50,
            a.decision_us_p99,
            a.decision_us_max
        ));
    }
    out
}

/// The result of one episode as text.
pub fn format_episode(map: &str, agent: &str, r: &EpisodeResult) -> String {
    format!(
        "map {map}, agent {agent}, seed {}: {} frames ({:.1} s of game time), score {}, kills {} / losses {}, winner {}",
        r.seed,
        r.frames,
        r.frames as f64 / crate::game::FRAMES_PER_SECOND,
        r.score_value,
        r.score[0].kills,
        r.score[0].losses,
        match r.winner {
            Some(0) => "player 0 (agent)".to_string(),
            Some(p) => format!("player {p} (opponent)"),
            None => "none".to_string(),
        }
    )
}

/// An agent's score as a table cell: mean ± sd of the kills, or the win rate with its
/// Wilson 95 % interval, in per cent.
pub fn score_cell(scoring: Scoring, a: &AgentResult) -> String {
    match scoring {
        Scoring::Kills => format!("{:.2} ± {:.2}", a.score_mean, a.score_sd),
        Scoring::WinLoss => format!(
            "{:.1} % [{:.1}, {:.1}]",
            100.0 * a.win_rate,
            100.0 * a.win_rate_ci95[0],
            100.0 * a.win_rate_ci95[1]
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics() {
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-12 && (sd - 1.0).abs() < 1e-12);
        let [lo, hi] = wilson95(0, 100);
        assert!(lo == 0.0 && (hi - 0.037).abs() < 0.001, "{hi}");
        let [lo, hi] = wilson95(50, 100);
        assert!((lo - 0.404).abs() < 0.001 && (hi - 0.596).abs() < 0.001);
    }
}
