//! The study's choice of how a model's components combine, made in play.
//!
//! `build_model` keeps the combination (each class by its own component, or the mean of
//! the components' distributions) with the higher cross-validated R_K. On kiting the two
//! differ there by 0.003–0.010, in either direction, and that says nothing of which plays
//! better: the mean played better in 9 of 10 models, by up to 15 kills in 100 episodes
//! (docs/experiments/combination.md). So the study plays a multi-component model both
//! ways on common selection episodes, seeded off the benchmark's, recording's and
//! DAgger's, and keeps the better (the cross-validated choice on a tie).

use crate::bench::BenchOptions;
use crate::learn::lbo::BehaviourModel;
use crate::learn::lbo::model::Combination;
use crate::run::report::{BenchReport, headline};
use crate::sim::Scenario;
use std::path::Path;

/// What the choice measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CombinationChoice {
    /// The combination cross-validation chose.
    pub cv: Combination,
    /// The one kept.
    pub chosen: Combination,
    /// Headline score (kills, or win rate) of each way, per class first.
    pub per_class: f64,
    pub mean: f64,
    /// Selection episodes each way played.
    pub episodes: u32,
}

/// Episode seed base of the selection episodes of run seed `seed`: a stream of its own,
/// not S (recording), S + 1000 (benchmark) or S + 100 i (DAgger iterations and their
/// selection).
pub fn selection_seed(seed: u64) -> u64 {
    crate::sim::splitmix64(seed ^ 0xc0b1_0a7e_0000_0000)
}

/// Plays `model`, saved at `path`, with each combination (`learned:PATH?combination=…`)
/// on `episodes` selection episodes of `scenario` (through `bench`, which runs them
/// sharded or not) and rewrites the file with the better one. `None`: a model of one
/// component (both ways are the same), or an interrupted run (the file is left as it was).
pub fn choose_in_play(
    path: &Path,
    model: &BehaviourModel,
    scenario: &Scenario,
    episodes: u32,
    seed: u64,
    bench: impl FnOnce(&[String], &BenchOptions) -> anyhow::Result<BenchReport>,
) -> anyhow::Result<Option<CombinationChoice>> {
    if model.components.len() < 2 || episodes == 0 {
        return Ok(None);
    }
    let cv = model.combination;
    let ways = [Combination::PerClass, Combination::Mean];
    let specs: Vec<String> = ways
        .iter()
        .map(|c| format!("learned:{}?combination={}", path.display(), c.name()))
        .collect();
    let bopts = BenchOptions {
        episodes,
        seed: selection_seed(seed),
        progress: false,
        parallel: true,
        clock: crate::agents::timed::DecisionClock::Wall,
    };
    let report = bench(&specs, &bopts)?;
    let score = |spec: &str| {
        report
            .results
            .iter()
            .find(|a| a.agent == spec && a.episodes == episodes)
            .map(|a| headline(scenario.scoring(), a))
    };
    let (Some(per_class), Some(mean)) = (score(&specs[0]), score(&specs[1])) else {
        return Ok(None);
    };
    let chosen = if per_class == mean {
        cv
    } else if mean > per_class {
        Combination::Mean
    } else {
        Combination::PerClass
    };
    eprintln!(
        "{}: per class {per_class:.3}, mean {mean:.3} on {episodes} selection episodes; {} kept (cross-validation: {})",
        path.display(),
        chosen.name(),
        cv.name()
    );
    if chosen != cv {
        BehaviourModel {
            combination: chosen,
            ..model.clone()
        }
        .save(path)?;
    }
    Ok(Some(CombinationChoice {
        cv,
        chosen,
        per_class,
        mean,
        episodes,
    }))
}
