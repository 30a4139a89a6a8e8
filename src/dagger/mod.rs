//! `qsrmicro dagger`: DAgger (Ross, Gordon & Bagnell 2011) on top of learning by
//! observation. Plain LbO trains on the states the expert visits; the learner then drifts
//! into states the expert never showed it. DAgger lets the learner play, asks the expert
//! in every visited state what it would do ([`record`]), aggregates those
//! labelled states with all earlier data and refits; a few iterations.
//!
//! By default the model's representations (the components the representation search
//! chose, their hyper-parameters, the class → component map and the combination) stay
//! those of the base model and each iteration refits the classifiers on the aggregated
//! data ([`BehaviourModel::refit_on`]; labels outside the base model's vocabulary are
//! skipped). With `research_iterations > 0` each iteration instead runs a short
//! representation search on the aggregated data (the representation that predicts the
//! expert best on the *learner's* states may differ from the one on the expert's).
//! Like plain training (`train --decision-rows`, docs/experiments/label-rules.md), the refit fits on the
//! stride plus every sample where the expert's label of the learner's state turns to or
//! from idle, or between moving and attacking ([`refit_rows`]; `decision_rows`, default
//! on): the few frames where the expert would stop to wait, walk on, turn to fire or walk
//! away after a shot, which a stride thins away.
//!
//! Every iterate is measured: model i by the learner's mean score while it played
//! iteration i + 1's episodes, the last one by `episodes` more evaluation episodes
//! (`STEM.dagger-eval.trace.gz`). With `select_best` the output is the best-scoring iterate
//! (DAgger's guarantee is for the best policy of the sequence, not the last; Ross et al.
//! 2011, Theorem 3.2), else the last. With `select_episodes` > 0 the iterates are instead
//! compared on the same `select_episodes` extra episodes each ([`measure_iterates`]): the
//! in-play scores are means over different episodes per iterate, and the maximum of
//! several such noisy means is biased up. Every iteration's trace (`STEM.dagger-I.trace.gz`) and
//! model (`STEM.dagger-I.json`) are kept next to `--model-out`; a rerun skips iterations
//! whose model exists, so an interruption loses nothing finished.
//!
//! Memory: a learner that stalls plays to the 40,000-frame guard, and one such iteration of
//! The Fall of the Empire holds millions of labelled states (13.7 M after 5 iterations,
//! 14.5 GB). Each learner iteration therefore keeps at most `max_iteration_samples`
//! labelled samples ([`aggregate_trace`]), drawn uniformly with a seeded stream, the expert
//! traces whole, and the refit weights each kept sample by seen / kept ([`weighted_rows`]).
//! A uniform draw rather than cutting stalled episodes short: the learner's play, its
//! measured score and the trace stay what they were (a cut would change the score an
//! iterate is chosen by), and no rule about what "nothing happens" means is needed. The
//! refit reads at most `final_rows` rows anyway (50,000 by default, a stride of 1 in 230
//! over the 11.5 M), so with the weights it draws from the same distribution as without
//! the cap. Unweighted, the capped stalled corridor was 22 % of the rows instead of 69 %,
//! and FotE's iterates scored lower (docs/experiments/dagger.md). A research run
//! (`research_iterations`) searches the capped samples unweighted.
//!
//! β-mixing (`beta`, Ross et al.'s π_i = β_i π* + (1 − β_i) π̂_i): iteration i plays the
//! expert's command with probability β_i = β^i (iteration 0, plain LbO on the expert's
//! episodes, is Ross et al.'s β_1 = 1), per unit and frame or per episode
//! ([`MixUnit`]). β = 0 (the default) is the learner alone, as before, bit for bit. A
//! mixed iteration's score is the mixture's, not the previous iterate's, so such an iterate
//! is not measured and not chosen (the last iterate always is measured, unmixed).

use crate::learn::lbo::observed::{NONE, Observed, Sample};
use crate::learn::lbo::train::TrainOptions;
use crate::learn::lbo::{BehaviourModel, ReprKind};
use crate::learn::lbo::{LearnerParams, build_model};
pub mod record;
pub mod shard;

use anyhow::Context;
pub use record::{
    DaggerRecordOptions, DaggerRecorded, DaggerRecorder, MixUnit, Mixing, mixing_seed,
    record_dagger,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Default labelled samples kept per learner iteration: above what 30 episodes of kiting
/// (≈ 100,000) or 2 Dragoons vs 3 Hydralisks (≈ 30,000) produce, so those runs are
/// unchanged, 4× the rows a refit reads.
pub const DEFAULT_MAX_ITERATION_SAMPLES: usize = 200_000;

/// β of `qsrmicro reproduce`'s DAgger step (0: the learner alone; docs/experiments/dagger.md).
pub const REPRODUCE_BETA: f64 = 0.0;
/// Where `qsrmicro reproduce`'s β-mixture draws.
pub const REPRODUCE_BETA_PER: MixUnit = MixUnit::Decision;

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
    /// Labelled samples kept per learner iteration's trace (a seeded uniform draw; the
    /// expert traces are kept whole); 0 = all.
    pub max_iteration_samples: usize,
    /// β of the mixture: iteration i plays the expert with probability `beta`^i (0: never).
    pub beta: f64,
    /// Where the mixture draws: per unit and frame, or per episode.
    pub beta_per: MixUnit,
    /// The refit also fits on every labelled sample where the expert's label of the
    /// learner's state turns to or from idle or between moving and attacking, as plain
    /// training does ([`refit_rows`]); false: the (weighted) stride alone.
    pub decision_rows: bool,
    /// With `select_best`: every iterate (0..=n) plays the same this many evaluation
    /// episodes ([`selection_seed_base`]) and the best there is output; 0: each iterate is
    /// judged by the learner's score while it played the next iteration (different
    /// episodes per iterate, `episodes` of them).
    pub select_episodes: u32,
    /// As one shard of a DAgger run by concurrent processes ([`shard`]): each iteration's
    /// rollouts, each search step and each iterate's selection episodes are split between
    /// the shards, which all refit the same models and choose the same iterate.
    pub shards: Option<crate::shard::Exchange>,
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
            seed: crate::learn::lbo::train::DEFAULT_SEED,
            labeller: "expert".into(),
            realise: String::new(),
            representation: ReprKind::Qsr,
            search_iterations: crate::learn::lbo::train::DEFAULT_SEARCH_ITERATIONS,
            actions: crate::learn::lbo::train::default_actions(),
            final_rows: 50_000,
            research_iterations: 0,
            select_best: true,
            progress: false,
            max_iteration_samples: DEFAULT_MAX_ITERATION_SAMPLES,
            beta: 0.0,
            beta_per: MixUnit::Decision,
            decision_rows: true,
            select_episodes: 0,
            shards: None,
        }
    }
}

impl DaggerOptions {
    /// β_i of iteration `i` (≥ 1): `beta`^i; exactly 0 when `beta` is 0.
    pub fn beta_of(&self, i: u32) -> f64 {
        if self.beta == 0.0 {
            0.0
        } else {
            self.beta.powi(i as i32)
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
    /// Mean score of the previous model while it played this iteration's episodes (of the
    /// β-mixture when `beta` > 0).
    pub learner_score: f64,
    /// Labelled samples the refit used (all traces so far, after the per-iteration cap).
    pub samples: usize,
    /// Labelled samples all traces so far hold (before the cap).
    pub samples_seen: usize,
    pub seconds: f64,
    /// β of this iteration's mixture (0: the learner alone).
    pub beta: f64,
    /// Share of unit-decisions the expert's commands were played in (NaN: earlier run).
    pub expert_share: f64,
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
    /// Every iterate's mean score on the common selection episodes (empty: not measured,
    /// `select_episodes` = 0).
    pub selection_scores: Vec<f64>,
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
/// on the labelled samples of `data` ([`refit_rows`]); labels outside `base`'s
/// vocabulary are skipped.
pub fn refit(
    base: &BehaviourModel,
    data: &Observed,
    weights: &[(usize, f64)],
    final_rows: usize,
    decisions: bool,
) -> anyhow::Result<BehaviourModel> {
    base.refit_on(data, &refit_rows(data, weights, final_rows, decisions).0)
        .map_err(anyhow::Error::msg)
}

/// The rows a refit fits on: at most `final_rows` labelled samples drawn by their weight
/// ([`weighted_rows`]) and, with `decisions`, every labelled sample where the (expert's)
/// label turns to or from idle, or between moving and attacking, against the unit's last
/// labelled frame — plain training's rule ([`crate::learn::lbo::train::training_rows_with`]
/// with its default attack decisions), so the few frames where the expert would stop to
/// wait, walk on, turn to fire or walk away after a shot, which a stride thins away, are
/// not lost in the refit.
/// The decision rows are not weighted: a capped iteration adds those among its kept
/// samples whose predecessor was kept labelled too. Also returns how many of the rows are
/// the weighted stride's (the rest are decision rows off it).
pub fn refit_rows(
    data: &Observed,
    weights: &[(usize, f64)],
    final_rows: usize,
    decisions: bool,
) -> (Vec<u32>, usize) {
    let mut rows = weighted_rows(data, weights, final_rows);
    let stride = rows.len();
    if decisions {
        // Plain training's default: the move <-> attack changes too.
        let kinds = crate::learn::lbo::SearchConfig::default().attack_decisions;
        crate::learn::lbo::train::add_decision_rows(data, &mut rows, kinds);
    }
    (rows, stride)
}

/// The refit's rows: at most `final_rows` labelled samples of `data` by systematic
/// sampling proportional to their weight, so a capped iteration counts as much as all the
/// states it played (as before the cap) and not only as much as the samples it kept.
/// `weights[k] = (first sample, weight)` holds from that sample to the next entry's (a
/// capped iteration's weight: labelled samples seen / kept). All weights 1 (nothing was
/// capped): [`Observed::rows`], the regular stride, exactly; `final_rows = 0`: all.
pub fn weighted_rows(data: &Observed, weights: &[(usize, f64)], final_rows: usize) -> Vec<u32> {
    if final_rows == 0 || weights.iter().all(|w| w.1 == 1.0) {
        return data.rows(final_rows);
    }
    let weight_of = |i: usize| {
        let k = weights.partition_point(|w| w.0 <= i);
        if k == 0 { 1.0 } else { weights[k - 1].1 }
    };
    let labelled: Vec<(u32, f64)> = (0..data.samples.len())
        .filter(|&i| data.samples[i].action.is_some())
        .map(|i| (i as u32, weight_of(i)))
        .collect();
    let total: f64 = labelled.iter().map(|l| l.1).sum();
    if labelled.len() <= final_rows {
        return labelled.into_iter().map(|l| l.0).collect();
    }
    // Sample i covers [acc, acc + w) of the total; it is taken when a point k · step lies
    // in it (once, even if several do).
    let step = total / final_rows as f64;
    let (mut acc, mut next) = (0.0f64, 0.0f64);
    let mut rows = Vec::with_capacity(final_rows);
    for (i, w) in labelled {
        let end = acc + w;
        // Rounding can put one point more than `final_rows` below the total: stop there.
        if next < end && rows.len() < final_rows {
            rows.push(i);
            while next < end {
                next += step;
            }
        }
        acc = end;
    }
    rows
}

/// A short representation search on the aggregated `data` with `base`'s learner, kind and
/// action labels, and the model built from it.
pub fn research(
    base: &BehaviourModel,
    data: &Observed,
    iterations: usize,
    seed: u64,
    final_rows: usize,
    decisions: bool,
    shards: Option<crate::learn::lbo::search::SearchShards>,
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
        decision_rows: decisions,
        shards,
        ..SearchConfig::default()
    };
    let res = search(data, &vocab, &cfg)?;
    let rows = crate::learn::lbo::train::training_rows_with(
        data,
        final_rows,
        decisions,
        cfg.attack_decisions,
    );
    build_model(data, &res, &rows, res.iterations_done).map_err(anyhow::Error::msg)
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
    // A sharded run's searches: shard the outer steps through the same directory.
    let search_shards = |job: &str| {
        opts.shards
            .as_ref()
            .map(|x| crate::learn::lbo::search::SearchShards {
                exchange: x.clone(),
                job: job.to_string(),
            })
    };
    // Iteration 0: plain LbO.
    let (m0, _) = iteration_paths(&opts.model_out, 0);
    let base: BehaviourModel = match &opts.base_model {
        Some(p) => (*crate::agents::learned::load_model(p).map_err(anyhow::Error::msg)?).clone(),
        None if m0.exists() => BehaviourModel::load(&m0)?,
        None => {
            let data = Observed::from_traces(&opts.traces)?;
            crate::learn::lbo::train::train_observed(
                &data,
                &TrainOptions {
                    traces: opts.traces.clone(),
                    out: m0.clone(),
                    representation: opts.representation,
                    iterations: opts.search_iterations,
                    folds: crate::learn::lbo::train::DEFAULT_FOLDS,
                    seed: opts.seed,
                    actions: opts.actions.clone(),
                    progress: opts.progress,
                    shards: search_shards("dagger-0-search"),
                    ..TrainOptions::default()
                },
            )?
        }
    };
    if !m0.exists() {
        base.save(&m0)?;
    }
    // The learner `model` plays iteration `i`'s episodes, the expert labelling them.
    // (the evaluation: β = 0).
    let play = |model: &Path, i: u32, out: PathBuf, beta: f64| -> anyhow::Result<DaggerRecorded> {
        let o = DaggerRecordOptions {
            map: opts.map.clone(),
            actor: learned_spec(model, &opts.realise),
            labeller: opts.labeller.clone(),
            episodes: opts.episodes,
            seed: iteration_seed(opts.seed, i),
            out,
            progress: opts.progress,
            mixing: Mixing {
                beta,
                per: opts.beta_per,
            },
        };
        match &opts.shards {
            None => record_dagger(&o, stop),
            Some(x) => {
                let played = serde_json::json!({
                    "model": BehaviourModel::load(model)?.played_hash(),
                    "realise": opts.realise,
                });
                shard::record_dagger_sharded(&o, x, &format!("dagger-{i}-rollouts"), played, stop)
            }
        }
    };
    Mixing {
        beta: opts.beta,
        per: opts.beta_per,
    }
    .check()
    .map_err(anyhow::Error::msg)?;
    // Temporal context kept around each drawn sample: what the refit's components read
    // (a representation search may pick any window).
    let window = if opts.research_iterations > 0 {
        crate::learn::lbo::features::MAX_WINDOW as u8
    } else {
        base.components
            .iter()
            .map(|c| c.state.window)
            .max()
            .unwrap_or(0)
    };
    let mut done = Vec::new();
    // The aggregated data: the expert traces, then each iteration's (capped) samples.
    let mut data: Option<Observed> = None;
    // (first sample, weight) of each appended part (the expert's: 1).
    let mut weights: Vec<(usize, f64)> = vec![(0, 1.0)];
    let mut seen = 0usize;
    let mut previous = m0.clone();
    for i in 1..=opts.iterations {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let t0 = std::time::Instant::now();
        let (model_i, trace_i) = iteration_paths(&opts.model_out, i);
        let mut score = f64::NAN;
        let mut expert_share = f64::NAN;
        let mut episodes = opts.episodes;
        let beta = opts.beta_of(i);
        if !model_i.exists() {
            // A torn or partial trace of an interrupted run is started again.
            if trace_i.exists() {
                std::fs::remove_file(&trace_i).with_context(|| trace_i.display().to_string())?;
            }
            let r = play(&previous, i, trace_i.clone(), beta)?;
            if r.written < opts.episodes {
                // Interrupted: the partial trace is not trained on.
                break;
            }
            episodes = r.written;
            score = r.score;
            expert_share = r.expert_share;
        }
        let data = match &mut data {
            Some(d) => d,
            None => {
                let d = Observed::from_traces(&opts.traces)?;
                seen += labelled(&d);
                data.insert(d)
            }
        };
        let (part, part_seen) = aggregate_trace(
            &trace_i,
            opts.max_iteration_samples,
            window,
            selection_seed(opts.seed, i),
        )?;
        let part_kept = labelled(&part);
        weights.push((
            data.samples.len(),
            if part_kept > 0 {
                part_seen as f64 / part_kept as f64
            } else {
                1.0
            },
        ));
        data.append(part);
        seen += part_seen;
        let samples = labelled(data);
        if !model_i.exists() {
            let m = if opts.research_iterations > 0 {
                research(
                    &base,
                    data,
                    opts.research_iterations,
                    opts.seed.wrapping_add(i as u64),
                    opts.final_rows,
                    opts.decision_rows,
                    search_shards(&format!("dagger-{i}-research")),
                )?
            } else {
                let (rows, stride) =
                    refit_rows(data, &weights, opts.final_rows, opts.decision_rows);
                eprintln!(
                    "dagger iteration {i}: the refit fits on {} rows ({} of them decision frames off the stride)",
                    rows.len(),
                    rows.len() - stride
                );
                base.refit_on(data, &rows).map_err(anyhow::Error::msg)?
            };
            m.save(&model_i)?;
        }
        // Always on stderr: an iteration takes minutes, and this is what it found.
        let mixed = if beta > 0.0 {
            format!(
                " (β = {beta:.3}: the expert played {:.1} % of the decisions)",
                100.0 * expert_share
            )
        } else {
            String::new()
        };
        eprintln!(
            "dagger iteration {i}/{}: learner scored {score:.2} on {episodes} episodes{mixed}; refit on {samples} labelled samples (of {seen}) -> {}",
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
            samples_seen: seen,
            seconds: t0.elapsed().as_secs_f64(),
            beta,
            expert_share,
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
        let r = play(&previous, n + 1, eval_trace, 0.0)?;
        if r.written == opts.episodes {
            final_score = r.score;
        }
        eprintln!(
            "dagger: the last iterate ({n}) scored {final_score:.2} on {} evaluation episodes",
            r.written
        );
    }
    let mut scores = iterate_scores(&done, final_score);
    let mut selection_scores = Vec::new();
    if opts.select_best && opts.select_episodes > 0 && !stop.load(Ordering::Relaxed) {
        selection_scores = measure_iterates(opts, n, stop)?;
        if selection_scores.len() == n as usize + 1 {
            scores = selection_scores.clone();
        }
    }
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
        selection_scores,
    })
}

/// Episode seed base of the common selection episodes of a run of `n` iterations: off
/// every iteration's and the last iterate's evaluation (iteration n + 1) seeds, and off
/// the benchmark's (S + 1000).
pub fn selection_seed_base(seed: u64, n: u32) -> u64 {
    iteration_seed(seed, n + 2)
}

/// Each iterate 0..=`n` plays the same `opts.select_episodes` episodes (the learner alone,
/// no labels recorded); their mean scores, in iterate order (shorter when interrupted).
/// Paired on the same episodes, the iterates' differences are not those of the episodes
/// they happened to play.
fn measure_iterates(opts: &DaggerOptions, n: u32, stop: &AtomicBool) -> anyhow::Result<Vec<f64>> {
    let s = crate::sim::Scenario::load(&opts.map)?;
    let bench = crate::bench::BenchOptions {
        episodes: opts.select_episodes,
        seed: selection_seed_base(opts.seed, n),
        progress: false,
        parallel: true,
        clock: crate::agents::timed::DecisionClock::Wall,
    };
    let mut out = Vec::new();
    for i in 0..=n {
        let model = iteration_paths(&opts.model_out, i).0;
        let spec = learned_spec(&model, &opts.realise);
        // Sharded: every shard plays its block of the episodes, and all see every score.
        let r = match &opts.shards {
            None => Some(crate::bench::run_agent(&s, &spec, &bench, stop)?.0),
            Some(x) => {
                let step = format!("dagger-select-{i}");
                let (r, _) =
                    crate::bench::part::run_exchanged(&s, &[spec], &bench, x, &step, stop)?;
                r.results.into_iter().next()
            }
        };
        let Some(r) = r.filter(|r| r.episodes >= opts.select_episodes) else {
            break;
        };
        eprintln!(
            "dagger: iterate {i} scored {:.3} on the {} selection episodes",
            r.score_mean, r.episodes
        );
        out.push(r.score_mean);
    }
    Ok(out)
}

/// Iterate i's measured score: the learner's while it played iteration i + 1, the last
/// iterate's on its evaluation episodes; NaN where iteration i + 1 was a β-mixture (its
/// score is the mixture's, not iterate i's).
pub fn iterate_scores(done: &[DaggerIteration], final_score: f64) -> Vec<f64> {
    done.iter()
        .map(|d| {
            if d.beta > 0.0 {
                f64::NAN
            } else {
                d.learner_score
            }
        })
        .chain(std::iter::once(final_score))
        .collect()
}

/// Labelled samples of `data`.
fn labelled(data: &Observed) -> usize {
    data.samples.iter().filter(|s| s.action.is_some()).count()
}

/// Seed of the draw of iteration `i`'s kept samples.
pub fn selection_seed(seed: u64, i: u32) -> u64 {
    crate::sim::splitmix64(seed ^ 0x5eed_da66_0000_0000 ^ i as u64)
}

/// The samples of one learner trace with at most `cap` labelled ones (0: all), and the
/// number of labelled samples it holds. Under the cap it is [`Observed::from_traces`] of
/// the file, sample for sample. Over it, a second pass keeps exactly `cap` labelled
/// samples drawn uniformly (selection sampling, Knuth's Algorithm S, on a stream seeded
/// with `seed`: same seed, same samples) and, as unlabelled context, the `window`
/// predecessors of each, so that their temporal windows encode as before; everything else
/// is dropped as it is read, so memory holds one episode plus what is kept.
pub fn aggregate_trace(
    p: &Path,
    cap: usize,
    window: u8,
    seed: u64,
) -> anyhow::Result<(Observed, usize)> {
    use rand::{RngExt, SeedableRng};
    let mut kept: Vec<Vec<Sample>> = Vec::new();
    let mut total = 0usize;
    let prov = Observed::for_each_episode(p, |s| {
        total += s.iter().filter(|x| x.action.is_some()).count();
        if cap == 0 || total <= cap {
            kept.push(s);
        } else if !kept.is_empty() {
            kept = Vec::new();
        }
    })?;
    if cap > 0 && total > cap {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let (mut left, mut need) = (total as u64, cap as u64);
        let again = Observed::for_each_episode(p, |s| {
            let mut pick = vec![false; s.len()];
            for (j, x) in s.iter().enumerate() {
                if x.action.is_some() {
                    pick[j] = rng.random_range(0..left) < need;
                    need -= pick[j] as u64;
                    left -= 1;
                }
            }
            kept.push(with_context(s, &pick, window));
        })?;
        if again.fnv1a64 != prov.fnv1a64 {
            anyhow::bail!("{}: the trace changed while it was read", p.display());
        }
    }
    let mut o = Observed {
        samples: Vec::new(),
        episodes: 0,
        sources: vec![prov],
    };
    for ep in kept {
        o.append(Observed {
            samples: ep,
            episodes: 1,
            sources: Vec::new(),
        });
    }
    Ok((o, total))
}

/// The samples of one episode that are `pick`ed, each with its `window` predecessors
/// (unlabelled unless picked themselves), in order, `prev` renumbered (cut where a
/// predecessor was not kept).
fn with_context(s: Vec<Sample>, pick: &[bool], window: u8) -> Vec<Sample> {
    let mut keep = pick.to_vec();
    for (j, _) in pick.iter().enumerate().filter(|(_, p)| **p) {
        let mut k = j;
        for _ in 0..window {
            let prev = s[k].prev;
            if prev == NONE {
                break;
            }
            k = prev as usize;
            keep[k] = true;
        }
    }
    let mut index = vec![NONE; s.len()];
    let mut out = Vec::with_capacity(keep.iter().filter(|k| **k).count());
    for (j, mut x) in s.into_iter().enumerate() {
        if !keep[j] {
            continue;
        }
        index[j] = out.len() as u32;
        if x.prev != NONE {
            // Predecessors come first, so their new index is known (NONE: dropped).
            x.prev = index[x.prev as usize];
        }
        if !pick[j] {
            x.action = None;
        }
        out.push(x);
    }
    out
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
    let mut s = String::from(
        "iteration  episodes  learner score      β  expert share  labelled samples (kept / seen)  seconds  model\n",
    );
    for d in its {
        s.push_str(&format!(
            "{:>9}  {:>8}  {:>13}  {:>5.3}  {:>12}  {:>30}  {:>7.1}  {}\n",
            d.iteration,
            d.episodes,
            if d.learner_score.is_nan() {
                "(earlier run)".to_string()
            } else {
                format!("{:.2}", d.learner_score)
            },
            d.beta,
            if d.expert_share.is_nan() {
                "-".to_string()
            } else {
                format!("{:.1} %", 100.0 * d.expert_share)
            },
            format!("{} / {}", d.samples, d.samples_seen),
            d.seconds,
            d.model.display()
        ));
    }
    if !run.selection_scores.is_empty() {
        let v: Vec<String> = run
            .selection_scores
            .iter()
            .map(|x| format!("{x:.3}"))
            .collect();
        s.push_str(&format!(
            "iterates 0..{} on the common selection episodes: {}\n",
            v.len() - 1,
            v.join(", ")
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
    use crate::learn::lbo::UnitView;

    /// A small DAgger trace of 2 Dragoons vs 3 Hydralisks: `actor` played, the expert
    /// labelled.
    fn small_trace(name: &str, actor: &str, episodes: u32, seed: u64) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("qsrmicro-dagger-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join(format!("{name}.trace.gz"));
        let _ = std::fs::remove_file(&out);
        let r = record_dagger(
            &DaggerRecordOptions {
                map: Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/dragoons_vs_hydralisks.json"),
                actor: actor.into(),
                labeller: "expert".into(),
                episodes,
                seed,
                out: out.clone(),
                progress: false,
                mixing: Mixing::default(),
            },
            &AtomicBool::new(false),
        )
        .unwrap();
        assert_eq!(r.written, episodes);
        out
    }

    /// (episode, frame, unit) → sample index, for comparing a thinned set with the whole.
    fn index(o: &Observed) -> std::collections::HashMap<(u32, u32, u32), usize> {
        o.samples
            .iter()
            .enumerate()
            .map(|(i, s)| ((s.group, s.frame, s.unit), i))
            .collect()
    }

    #[test]
    fn under_the_cap_a_trace_loads_as_before_and_appends_like_from_traces() {
        let a = small_trace("under-a", "builtin", 3, 7);
        let b = small_trace("under-b", "random", 2, 8);
        let whole = Observed::from_traces(&[&a, &b]).unwrap();
        let mut data = Observed::from_traces(&[&a]).unwrap();
        let (part, seen) = aggregate_trace(&b, 0, 5, 1).unwrap();
        let (capped, seen_capped) = aggregate_trace(&b, 1_000_000, 5, 1).unwrap();
        assert_eq!(seen, seen_capped);
        assert_eq!(part.samples, capped.samples);
        assert_eq!(seen, labelled(&Observed::from_traces(&[&b]).unwrap()));
        data.append(part);
        assert_eq!(data.samples, whole.samples);
        assert_eq!(data.episodes, whole.episodes);
        assert_eq!(data.sources, whole.sources);
    }

    #[test]
    fn over_the_cap_exactly_cap_samples_are_kept_seeded_with_their_windows() {
        let p = small_trace("over", "builtin", 4, 9);
        let whole = Observed::from_traces(&[&p]).unwrap();
        let n = labelled(&whole);
        let cap = n / 5;
        let window = 2;
        let (o, seen) = aggregate_trace(&p, cap, window, 11).unwrap();
        assert_eq!(seen, n);
        assert_eq!(labelled(&o), cap);
        assert_eq!(o.episodes, whole.episodes);
        assert_eq!(o.sources, whole.sources);
        assert!(o.samples.len() <= cap * (window as usize + 1));
        // Same seed, same samples; another seed, others.
        assert_eq!(
            aggregate_trace(&p, cap, window, 11).unwrap().0.samples,
            o.samples
        );
        assert_ne!(
            aggregate_trace(&p, cap, window, 12).unwrap().0.samples,
            o.samples
        );
        // Every kept labelled sample is the whole set's, with the same window behind it.
        let at = index(&whole);
        let (mut h, mut hw) = (Vec::new(), Vec::new());
        for (i, s) in o.samples.iter().enumerate() {
            let j = at[&(s.group, s.frame, s.unit)];
            assert_eq!(s.view, whole.samples[j].view);
            if s.action.is_none() {
                continue;
            }
            assert_eq!(s.action, whole.samples[j].action);
            o.history(i as u32, window, &mut h);
            whole.history(j as u32, window, &mut hw);
            let views = |d: &Observed, v: &[u32]| -> Vec<UnitView> {
                v.iter().map(|&k| d.samples[k as usize].view).collect()
            };
            assert_eq!(views(&o, &h), views(&whole, &hw));
        }
        // The draw spreads over the trace, not its first episodes.
        let groups: std::collections::BTreeSet<u32> = o
            .samples
            .iter()
            .filter(|s| s.action.is_some())
            .map(|s| s.group)
            .collect();
        assert_eq!(groups.len(), 4);
    }

    #[test]
    fn the_refit_draws_a_capped_iteration_by_what_it_played() {
        let a = small_trace("weights-a", "builtin", 2, 13);
        let mut data = Observed::from_traces(&[&a]).unwrap();
        let (part, _) = aggregate_trace(&a, 0, 0, 1).unwrap();
        let split = data.samples.len();
        data.append(part);
        let n = labelled(&data);
        let rows = n / 10;
        // Weights all 1: the regular stride, exactly.
        assert_eq!(
            weighted_rows(&data, &[(0, 1.0), (split, 1.0)], rows),
            data.rows(rows)
        );
        // The second half weighs 3: it gets about 3/4 of the rows.
        let r = weighted_rows(&data, &[(0, 1.0), (split, 3.0)], rows);
        let second = r.iter().filter(|&&i| i as usize >= split).count() as f64;
        let share = second / r.len() as f64;
        assert!((0.72..0.78).contains(&share), "share {share}");
        assert!(
            r.len() <= rows && r.len() + 2 >= rows,
            "{} rows of {rows}",
            r.len()
        );
        assert!(r.windows(2).all(|w| w[0] < w[1]));
        assert!(r.iter().all(|&i| data.samples[i as usize].action.is_some()));
    }

    #[test]
    fn the_refit_keeps_every_frame_where_the_label_turns_to_or_from_idle() {
        use crate::learn::lbo::labels::starts_or_stops;
        use crate::learn::lbo::search::{SearchConfig, search};
        use crate::learn::lbo::toy_world;
        use crate::learn::lbo::train::training_rows_with;
        let dir = std::env::temp_dir().join(format!("qsrmicro-dagger-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("toy.jsonl.gz");
        toy_world::write_trace(&p, 6, 100, 300).unwrap();
        let mut data = Observed::from_traces(&[&p]).unwrap();
        // Aggregated as DAgger does: the "expert" part, then a "learner" part weighing 3.
        let split = data.samples.len();
        data.append(aggregate_trace(&p, 0, 0, 1).unwrap().0);
        let final_rows = 200;
        let decisions: Vec<u32> = (0..data.samples.len() as u32)
            .filter(|&i| {
                let s = &data.samples[i as usize];
                let prev = data.samples.get(s.prev as usize);
                matches!((prev.and_then(|p| p.action.as_ref()), s.action.as_ref()),
                    (Some(p), Some(a)) if starts_or_stops(p, a))
            })
            .collect();
        assert!(
            decisions.iter().any(|&i| (i as usize) < split)
                && decisions.iter().any(|&i| i as usize >= split),
            "the toy expert stands and runs in both parts"
        );
        for weights in [vec![(0, 1.0), (split, 1.0)], vec![(0, 1.0), (split, 3.0)]] {
            let stride = weighted_rows(&data, &weights, final_rows);
            assert_eq!(refit_rows(&data, &weights, final_rows, false).0, stride);
            let rows = refit_rows(&data, &weights, final_rows, true).0;
            assert!(
                rows.windows(2).all(|w| w[0] < w[1]),
                "sorted, no duplicates"
            );
            assert!(stride.iter().all(|r| rows.binary_search(r).is_ok()));
            assert!(
                decisions.iter().all(|d| rows.binary_search(d).is_ok()),
                "every start and stop is fitted on"
            );
            assert!(
                decisions.iter().any(|d| stride.binary_search(d).is_err()),
                "the stride alone misses some"
            );
        }
        // Unweighted, the refit fits on plain training's rows, and those change the model.
        let vocab = data.vocab(&crate::learn::lbo::ActionSpec::default());
        let cfg = SearchConfig {
            iterations: 2,
            folds: 3,
            max_rows: 1000,
            inner: 3,
            ..SearchConfig::default()
        };
        let res = search(&data, &vocab, &cfg).unwrap();
        let base = build_model(&data, &res, &data.rows(final_rows), res.iterations_done).unwrap();
        let weights = [(0, 1.0), (split, 1.0)];
        let with = refit(&base, &data, &weights, final_rows, true).unwrap();
        let plain_rows = training_rows_with(&data, final_rows, true, true);
        assert_eq!(
            with.components,
            base.refit_on(&data, &plain_rows).unwrap().components
        );
        let without = refit(&base, &data, &weights, final_rows, false).unwrap();
        assert_ne!(with.components, without.components);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn with_selection_episodes_every_iterate_plays_the_same_episodes_and_the_best_ships() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let expert = small_trace("select-expert", "expert", 2, 21);
        let dir = std::env::temp_dir().join(format!("qsrmicro-dagger-sel-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let opts = DaggerOptions {
            map: root.join("maps/dragoons_vs_hydralisks.json"),
            traces: vec![expert],
            model_out: dir.join("d.json"),
            base_model: Some(root.join("models/dragoons_vs_hydralisks-enemy.json.gz")),
            iterations: 2,
            episodes: 3,
            select_episodes: 6,
            ..Default::default()
        };
        let run = dagger(&opts, &AtomicBool::new(false)).unwrap();
        assert_eq!(run.selection_scores.len(), 3);
        assert_eq!(run.chosen, best_iterate(&run.selection_scores));
        assert_eq!(run.chosen_score, run.selection_scores[run.chosen as usize]);
        // Each score is that iterate's benchmark on the common episodes.
        let s = crate::sim::Scenario::load(&opts.map).unwrap();
        let bench = crate::bench::BenchOptions {
            episodes: 6,
            seed: selection_seed_base(1, 2),
            progress: false,
            parallel: false,
            clock: crate::agents::timed::DecisionClock::Wall,
        };
        for (i, &score) in run.selection_scores.iter().enumerate() {
            let m = iteration_paths(&opts.model_out, i as u32).0;
            let (r, _) =
                crate::bench::run_agent(&s, &learned_spec(&m, ""), &bench, &AtomicBool::new(false))
                    .unwrap();
            assert_eq!(r.score_mean, score, "iterate {i}");
        }
        let chosen = iteration_paths(&opts.model_out, run.chosen).0;
        assert_eq!(
            std::fs::read(&chosen).unwrap(),
            std::fs::read(&opts.model_out).unwrap()
        );
        assert!(format_iterations(&run, &opts.model_out).contains("selection episodes"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_mixed_iteration_does_not_measure_the_iterate_before_it() {
        let it = |beta: f64, score: f64| DaggerIteration {
            iteration: 1,
            trace: PathBuf::new(),
            model: PathBuf::new(),
            episodes: 1,
            learner_score: score,
            samples: 0,
            samples_seen: 0,
            seconds: 0.0,
            beta,
            expert_share: 0.0,
        };
        let s = iterate_scores(&[it(0.0, 3.0), it(0.5, 9.0), it(0.0, 4.0)], 5.0);
        assert_eq!(s[0], 3.0);
        assert!(s[1].is_nan());
        assert_eq!(&s[2..], &[4.0, 5.0]);
        assert_eq!(best_iterate(&s), 3);
        let o = DaggerOptions {
            beta: 0.5,
            ..Default::default()
        };
        assert_eq!((o.beta_of(1), o.beta_of(3)), (0.5, 0.125));
        assert_eq!(DaggerOptions::default().beta_of(1), 0.0);
    }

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
