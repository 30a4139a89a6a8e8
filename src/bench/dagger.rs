//! `qsrmicro dagger`: DAgger (Ross, Gordon & Bagnell 2011) on top of learning by
//! observation. Plain LbO trains on the states the expert visits; the learner then drifts
//! into states the expert never showed it. DAgger lets the learner play, asks the expert
//! in every visited state what it would do ([`crate::trace::dagger`]), aggregates those
//! labelled states with all earlier data and refits; a few iterations.
//!
//! By default the model's representations (the components the representation search
//! chose, their hyper-parameters, the class → component map and the combination) stay
//! those of the base model and each iteration refits the classifiers on the aggregated
//! data ([`BehaviourModel::refit_on`]; labels outside the base model's vocabulary are
//! skipped). With `research_iterations > 0` each iteration instead runs a short
//! representation search on the aggregated data (the representation that predicts the
//! expert best on the *learner's* states may differ from the one on the expert's).
//!
//! Every iterate is measured: model i by the learner's mean score while it played
//! iteration i + 1's episodes, the last one by `episodes` more evaluation episodes
//! (`STEM.dagger-eval.trace.gz`). With `select_best` the output is the best-scoring iterate
//! (DAgger's guarantee is for the best policy of the sequence, not the last; Ross et al.
//! 2011, Theorem 3.2), else the last. Every iteration's trace (`STEM.dagger-I.trace.gz`) and
//! model (`STEM.dagger-I.json`) are kept next to `--model-out`; a rerun skips iterations
//! whose model exists, so an interruption loses nothing finished.

use crate::learn::lbo::observed::Observed;
use crate::learn::lbo::train::TrainOptions;
use crate::learn::lbo::{BehaviourModel, ReprKind};
use crate::learn::lbo::{LearnerParams, build_model};
use crate::trace::dagger::{DaggerRecordOptions, record_dagger};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// What to run.
#[derive(Clone, Debug)]
pub struct DaggerOptions {
    pub map: PathBuf,
    /// The expert traces plain LbO learns from (iteration 0's data).
    pub traces: Vec<PathBuf>,
    /// The final model; iterations go next to it.
    pub model_out: PathBuf,
    /// A model already trained on `traces` (skips iteration 0's search).
    pub base_model: Option<PathBuf>,
    pub iterations: u32,
    /// Learner episodes recorded per iteration.
    pub episodes: u32,
    pub seed: u64,
    /// The labelling agent.
    pub labeller: String,
    /// Realisation options of the acting learner (`guard=1&commit=1`, …; empty: defaults).
    pub realise: String,
    /// For iteration 0 without a base model: representation and search iterations.
    pub representation: ReprKind,
    pub search_iterations: usize,
    pub actions: crate::learn::lbo::ActionSpec,
    /// Rows each refit uses (a regular stride over the labelled samples; 0 = all).
    pub final_rows: usize,
    /// Representation-search iterations run on the aggregated data at every iteration
    /// (0: refit the base model's representations).
    pub research_iterations: usize,
    /// Output the best-scoring iterate (by the learner's measured mean score) instead of
    /// the last.
    pub select_best: bool,
    pub progress: bool,
}

impl Default for DaggerOptions {
    fn default() -> Self {
        DaggerOptions {
            map: PathBuf::new(),
            traces: Vec::new(),
            model_out: PathBuf::from("model.json"),
            base_model: None,
            iterations: 3,
            episodes: 50,
            seed: 1,
            labeller: "expert".into(),
            realise: String::new(),
            representation: ReprKind::Qsr,
            search_iterations: 100,
            actions: crate::learn::lbo::ActionSpec {
                health_bins: 3,
                ..Default::default()
            },
            final_rows: 50_000,
            research_iterations: 0,
            select_best: true,
            progress: false,
        }
    }
}

/// One DAgger iteration: the learner of the previous model played `episodes` episodes
/// (scoring `learner_score` on average) and the refit model was written to `model`.
#[derive(Clone, Debug, PartialEq)]
pub struct DaggerIteration {
    pub iteration: u32,
    pub trace: PathBuf,
    pub model: PathBuf,
    pub episodes: u32,
    /// Mean score of the previous model while it played this iteration's episodes.
    pub learner_score: f64,
    /// Labelled samples the refit used (all traces so far).
    pub samples: usize,
    pub seconds: f64,
}

/// What a DAgger run did and which iterate it output.
#[derive(Clone, Debug, PartialEq)]
pub struct DaggerRun {
    pub iterations: Vec<DaggerIteration>,
    /// Mean score of the last iterate on its evaluation episodes (NaN: not measured,
    /// e.g. interrupted).
    pub final_score: f64,
    /// The iterate written to `model_out` (0 = the base model).
    pub chosen: u32,
    /// Its measured mean score.
    pub chosen_score: f64,
}

/// Episode seed base of DAgger iteration `i` (the evaluation of the last iterate is
/// iteration n + 1): S + 100 i, moved off S + 1000, the benchmark's seed.
pub fn iteration_seed(seed: u64, i: u32) -> u64 {
    let off = 100 * i as u64;
    seed.wrapping_add(if off == 1000 { 1050 } else { off })
}

/// The agent spec of the learned agent playing `model` with the realiser options
/// `realise` (`learned:PATH` or `learned:PATH?OPTS`).
fn learned_spec(model: &Path, realise: &str) -> String {
    if realise.is_empty() {
        format!("learned:{}", model.display())
    } else {
        format!("learned:{}?{realise}", model.display())
    }
}

/// `STEM.dagger-I.json` / `STEM.dagger-I.trace.gz` next to `out`.
pub fn iteration_paths(out: &Path, i: u32) -> (PathBuf, PathBuf) {
    let tag = i.to_string();
    (beside(out, &tag, "json"), beside(out, &tag, "trace.gz"))
}

/// `STEM.dagger-TAG.EXT` next to `out` (`STEM`: its name without `.json[.gz]`).
fn beside(out: &Path, tag: &str, ext: &str) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "model.json".into());
    let stem = name
        .strip_suffix(".json.gz")
        .or_else(|| name.strip_suffix(".json"))
        .unwrap_or(&name);
    out.parent()
        .unwrap_or(Path::new(""))
        .join(format!("{stem}.dagger-{tag}.{ext}"))
}

/// Refits every component of `base` (same representation, learner and hyper-parameters)
/// on the labelled samples of `data` (at most `final_rows`, a regular stride); labels
/// outside `base`'s vocabulary are skipped.
pub fn refit(
    base: &BehaviourModel,
    data: &Observed,
    final_rows: usize,
) -> anyhow::Result<BehaviourModel> {
    base.refit_on(data, &data.rows(final_rows))
        .map_err(anyhow::Error::msg)
}

/// A short representation search on the aggregated `data` with `base`'s learner, kind and
/// action labels, and the model built from it.
pub fn research(
    base: &BehaviourModel,
    data: &Observed,
    iterations: usize,
    seed: u64,
    final_rows: usize,
) -> anyhow::Result<BehaviourModel> {
    use crate::learn::lbo::search::{SearchConfig, search};
    let learner = LearnerParams::default_for(&base.provenance.learner)
        .map(|l| l.name().to_string())
        .unwrap_or_else(|| "c45".into());
    let vocab = data.vocab(&base.actions.spec);
    let cfg = SearchConfig {
        learner,
        kind: base.provenance.representation,
        iterations: iterations.max(1),
        folds: base.provenance.folds.max(2),
        seed,
        max_rows: base.provenance.max_rows,
        penalty: base.provenance.penalty,
        checkpoint: None,
        progress: false,
        ..SearchConfig::default()
    };
    let res = search(data, &vocab, &cfg)?;
    build_model(data, &res, &data.rows(final_rows), res.iterations_done).map_err(anyhow::Error::msg)
}

/// Runs DAgger; returns one entry per iteration done (those done by an earlier run too)
/// and the iterate it wrote to `model_out`.
pub fn dagger(opts: &DaggerOptions, stop: &AtomicBool) -> anyhow::Result<DaggerRun> {
    if opts.traces.is_empty() {
        anyhow::bail!("no expert trace files given (--traces FILE...)");
    }
    if let Some(dir) = opts
        .model_out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
    {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    // Iteration 0: plain LbO.
    let (m0, _) = iteration_paths(&opts.model_out, 0);
    let base: BehaviourModel = match &opts.base_model {
        Some(p) => (*crate::agents::learned::load_model(p).map_err(anyhow::Error::msg)?).clone(),
        None if m0.exists() => BehaviourModel::load(&m0)?,
        None => {
            let data = Observed::from_traces(&opts.traces)?;
            super::study::train_observed(
                &data,
                &TrainOptions {
                    traces: opts.traces.clone(),
                    out: m0.clone(),
                    representation: opts.representation,
                    iterations: opts.search_iterations,
                    folds: 5,
                    seed: opts.seed,
                    actions: opts.actions.clone(),
                    progress: opts.progress,
                    ..TrainOptions::default()
                },
            )?
        }
    };
    if !m0.exists() {
        base.save(&m0)?;
    }
    // The learner `model` plays iteration `i`'s episodes, the expert labelling them.
    let play = |model: &Path, i: u32, out: PathBuf| {
        record_dagger(
            &DaggerRecordOptions {
                map: opts.map.clone(),
                actor: learned_spec(model, &opts.realise),
                labeller: opts.labeller.clone(),
                episodes: opts.episodes,
                seed: iteration_seed(opts.seed, i),
                out,
                progress: opts.progress,
            },
            stop,
        )
    };
    let mut done = Vec::new();
    let mut traces = opts.traces.clone();
    let mut previous = m0.clone();
    for i in 1..=opts.iterations {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let t0 = std::time::Instant::now();
        let (model_i, trace_i) = iteration_paths(&opts.model_out, i);
        let mut score = f64::NAN;
        let mut episodes = opts.episodes;
        if !model_i.exists() {
            // A torn or partial trace of an interrupted run is started again.
            if trace_i.exists() {
                std::fs::remove_file(&trace_i).with_context(|| trace_i.display().to_string())?;
            }
            let (written, s) = play(&previous, i, trace_i.clone())?;
            if written < opts.episodes {
                // Interrupted: the partial trace is not trained on.
                break;
            }
            episodes = written;
            score = s;
        }
        traces.push(trace_i.clone());
        let data = Observed::from_traces(&traces)?;
        let samples = data.samples.iter().filter(|s| s.action.is_some()).count();
        if !model_i.exists() {
            let m = if opts.research_iterations > 0 {
                research(
                    &base,
                    &data,
                    opts.research_iterations,
                    opts.seed.wrapping_add(i as u64),
                    opts.final_rows,
                )?
            } else {
                refit(&base, &data, opts.final_rows)?
            };
            m.save(&model_i)?;
        }
        // Always on stderr: an iteration takes minutes, and this is what it found.
        eprintln!(
            "dagger iteration {i}/{}: learner scored {score:.2} on {episodes} episodes; refit on {samples} labelled samples -> {}",
            opts.iterations,
            model_i.display()
        );
        done.push(DaggerIteration {
            iteration: i,
            trace: trace_i,
            model: model_i.clone(),
            episodes,
            learner_score: score,
            samples,
            seconds: t0.elapsed().as_secs_f64(),
        });
        previous = model_i;
    }
    // Measure the last iterate on fresh episodes (the others were measured while they
    // played the next iteration).
    let n = done.len() as u32;
    let mut final_score = f64::NAN;
    if n > 0 && !stop.load(Ordering::Relaxed) {
        let eval_trace = beside(&opts.model_out, "eval", "trace.gz");
        if eval_trace.exists() {
            std::fs::remove_file(&eval_trace).with_context(|| eval_trace.display().to_string())?;
        }
        let (written, s) = play(&previous, n + 1, eval_trace)?;
        if written == opts.episodes {
            final_score = s;
        }
        eprintln!(
            "dagger: the last iterate ({n}) scored {final_score:.2} on {written} evaluation episodes"
        );
    }
    // Model i's score: measured while it played iteration i + 1 (the last: its evaluation).
    let scores: Vec<f64> = done
        .iter()
        .map(|d| d.learner_score)
        .chain(std::iter::once(final_score))
        .collect();
    let chosen = if opts.select_best {
        best_iterate(&scores)
    } else {
        n
    };
    // Iterations 1..=n are contiguous (the loop stops at the first unfinished one), so
    // iterate `chosen`'s model is the file of that number (0: the base model, saved above).
    let chosen_path = iteration_paths(&opts.model_out, chosen).0;
    if chosen_path.exists() {
        std::fs::copy(&chosen_path, &opts.model_out)
            .with_context(|| opts.model_out.display().to_string())?;
    }
    Ok(DaggerRun {
        iterations: done,
        final_score,
        chosen,
        chosen_score: scores.get(chosen as usize).copied().unwrap_or(f64::NAN),
    })
}

/// The iterate with the highest measured score (`scores[i]`: iterate i's); NaN (an
/// earlier run's iteration, or unmeasured) never wins, ties go to the later iterate (it
/// has seen more data); all NaN: the last.
pub fn best_iterate(scores: &[f64]) -> u32 {
    let mut chosen = scores.len().saturating_sub(1);
    for (i, &s) in scores.iter().enumerate() {
        let cur = scores[chosen];
        let better = cur.is_nan() || s > cur || (s == cur && i > chosen);
        if !s.is_nan() && better {
            chosen = i;
        }
    }
    chosen as u32
}

/// The iterations as a text table (for `qsrmicro dagger`).
pub fn format_iterations(run: &DaggerRun, out: &Path) -> String {
    let its = &run.iterations;
    let mut s =
        String::from("iteration  episodes  learner score  labelled samples  seconds  model\n");
    for d in its {
        s.push_str(&format!(
            "{:>9}  {:>8}  {:>13}  {:>16}  {:>7.1}  {}\n",
            d.iteration,
            d.episodes,
            if d.learner_score.is_nan() {
                "(earlier run)".to_string()
            } else {
                format!("{:.2}", d.learner_score)
            },
            d.samples,
            d.seconds,
            d.model.display()
        ));
    }
    s.push_str(&format!(
        "last iterate scored {:.2} on its evaluation episodes\nfinal model: {} (iterate {}, measured {:.2})\n",
        run.final_score,
        out.display(),
        run.chosen,
        run.chosen_score
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iteration_seeds_are_distinct_and_never_the_benchmark_seed() {
        let seeds: Vec<u64> = (0..=20).map(|i| iteration_seed(1, i)).collect();
        assert!(!seeds.contains(&1001));
        let mut d = seeds.clone();
        d.sort_unstable();
        d.dedup();
        assert_eq!(d.len(), seeds.len());
        assert_eq!(iteration_seed(1, 3), 301);
    }

    #[test]
    fn the_best_measured_iterate_is_chosen_later_on_ties_never_unmeasured() {
        assert_eq!(best_iterate(&[0.3, 0.8, 0.5, 0.6]), 1);
        assert_eq!(best_iterate(&[0.3, 0.8, 0.8, 0.6]), 2);
        assert_eq!(best_iterate(&[f64::NAN, 0.2, 0.4, f64::NAN]), 2);
        assert_eq!(best_iterate(&[f64::NAN, f64::NAN]), 1);
        assert_eq!(best_iterate(&[0.5]), 0);
    }
}
