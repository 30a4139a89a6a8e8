//! `qsrmicro train`: traces in, a behaviour model out — read the traces, fix the action
//! labels, run the representation search (checkpointing its best-so-far next to the
//! model), build the per-class combined model and save it.

use super::features::ReprKind;
use super::labels::ActionSpec;
use super::model::{BehaviourModel, build_model};
use super::observed::Observed;
use super::search::{SearchConfig, SearchResult, search};
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};

/// Everything `train` needs.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    pub traces: Vec<PathBuf>,
    pub out: PathBuf,
    pub learner: String,
    pub representation: ReprKind,
    pub iterations: usize,
    pub folds: usize,
    pub seed: u64,
    /// Rows the search scores candidates on (0 = all labelled samples).
    pub max_rows: usize,
    /// Rows the final model is fitted on (0 = all labelled samples).
    pub final_rows: usize,
    pub penalty: f64,
    pub actions: ActionSpec,
    pub progress: bool,
    /// Build the model from a saved search (an interrupted run's checkpoint) instead of
    /// searching.
    pub from_search: Option<PathBuf>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            traces: Vec::new(),
            out: PathBuf::from("models/model.json"),
            learner: "c45".into(),
            representation: ReprKind::Qsr,
            iterations: 100,
            folds: 10,
            seed: 1,
            max_rows: 12_000,
            final_rows: 50_000,
            penalty: 0.02,
            actions: ActionSpec::default(),
            progress: false,
            from_search: None,
        }
    }
}

/// Where the search checkpoint of a model goes: `NAME.search.json` next to `NAME.json`.
pub fn checkpoint_path(model: &Path) -> PathBuf {
    model.with_extension("search.json")
}

/// Trains, saves the model at `opts.out`, and returns it with its search.
pub fn train(opts: &TrainOptions) -> anyhow::Result<(BehaviourModel, SearchResult)> {
    if opts.traces.is_empty() {
        bail!("no trace files given (--traces FILE...)");
    }
    opts.actions.validate().map_err(anyhow::Error::msg)?;
    let data = Observed::from_traces(&opts.traces)?;
    tracing::info!(
        "{} samples from {} episodes of {} trace file(s)",
        data.samples.len(),
        data.episodes,
        data.sources.len()
    );
    let res = match &opts.from_search {
        Some(p) => {
            let bytes = std::fs::read(p).with_context(|| format!("{}", p.display()))?;
            serde_json::from_slice::<SearchResult>(&bytes)
                .with_context(|| format!("{}: not a qsrmicro search checkpoint", p.display()))?
        }
        None => {
            let vocab = data.vocab(&opts.actions);
            if let Some(dir) = opts.out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| format!("{}", dir.display()))?;
            }
            let cfg = SearchConfig {
                learner: opts.learner.clone(),
                kind: opts.representation,
                iterations: opts.iterations.max(1),
                folds: opts.folds,
                seed: opts.seed,
                max_rows: opts.max_rows,
                penalty: opts.penalty,
                checkpoint: Some(checkpoint_path(&opts.out)),
                progress: opts.progress,
                ..SearchConfig::default()
            };
            search(&data, &vocab, &cfg)?
        }
    };
    let rows = data.rows(opts.final_rows);
    let iterations = res.iterations_done;
    let model = build_model(&data, &res, &rows, iterations).map_err(anyhow::Error::msg)?;
    model.save(&opts.out)?;
    Ok((model, res))
}
