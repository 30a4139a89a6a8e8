//! `qsrmicro dagger`: DAgger (Ross, Gordon & Bagnell 2011) on top of learning by
//! observation. Plain LbO trains on the states the expert visits; the learner then drifts
//! into states the expert never showed it. DAgger lets the learner play, asks the expert
//! in every visited state what it would do ([`crate::trace::dagger`]), aggregates those
//! labelled states with all earlier data and refits; a few iterations.
//!
//! The model's representations (the components the representation search chose, their
//! hyper-parameters and the class → component map) stay those of the base model; each
//! iteration refits the classifiers on the aggregated data (labels outside the base
//! model's vocabulary are skipped). Every iteration's trace (`STEM.dagger-I.trace.gz`) and
//! model (`STEM.dagger-I.json`) are kept next to `--model-out`; a rerun skips iterations
//! whose model exists, so an interruption loses nothing finished.

use crate::learn::lbo::observed::Observed;
use crate::learn::lbo::train::TrainOptions;
use crate::learn::lbo::{BehaviourModel, ReprKind};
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

/// `STEM.dagger-I.json` / `STEM.dagger-I.trace.gz` next to `out`.
pub fn iteration_paths(out: &Path, i: u32) -> (PathBuf, PathBuf) {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "model.json".into());
    let stem = name
        .strip_suffix(".json.gz")
        .or_else(|| name.strip_suffix(".json"))
        .unwrap_or(&name)
        .to_string();
    let dir = out.parent().unwrap_or(Path::new(""));
    (
        dir.join(format!("{stem}.dagger-{i}.json")),
        dir.join(format!("{stem}.dagger-{i}.trace.gz")),
    )
}

/// Refits every component of `base` (same representation, learner and hyper-parameters)
/// on the labelled samples of `data`; labels outside `base`'s vocabulary are skipped.
pub fn refit(
    base: &BehaviourModel,
    data: &Observed,
    final_rows: usize,
) -> anyhow::Result<BehaviourModel> {
    let rows = data.rows(final_rows);
    let index: Vec<u32> = (0..rows.len() as u32).collect();
    let mut m = base.clone();
    let names = m.actions.names();
    for c in &mut m.components {
        let t = data.table(&c.state, &m.actions, &rows);
        let d = t.to_dataset(names.clone())?;
        c.classifier = c.learner.fit(&d, &index)?;
    }
    m.provenance.traces = data.sources.clone();
    m.provenance.episodes = data.episodes;
    Ok(m)
}

/// Runs DAgger; returns one entry per iteration done (those done by an earlier run too).
pub fn dagger(opts: &DaggerOptions, stop: &AtomicBool) -> anyhow::Result<Vec<DaggerIteration>> {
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
            let actor = if opts.realise.is_empty() {
                format!("learned:{}", previous.display())
            } else {
                format!("learned:{}?{}", previous.display(), opts.realise)
            };
            let (written, s) = record_dagger(
                &DaggerRecordOptions {
                    map: opts.map.clone(),
                    actor,
                    labeller: opts.labeller.clone(),
                    episodes: opts.episodes,
                    // Seeds of iteration i: S + 100 i (never the benchmark's S + 1000).
                    seed: opts.seed.wrapping_add(100 * i as u64),
                    out: trace_i.clone(),
                    progress: opts.progress,
                },
                stop,
            )?;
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
            let m = refit(&base, &data, opts.final_rows)?;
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
    if previous.exists() {
        std::fs::copy(&previous, &opts.model_out)
            .with_context(|| opts.model_out.display().to_string())?;
    }
    Ok(done)
}

/// The iterations as a text table (for `qsrmicro dagger`).
pub fn format_iterations(its: &[DaggerIteration], out: &Path) -> String {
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
    s.push_str(&format!("final model: {}\n", out.display()));
    s
}
