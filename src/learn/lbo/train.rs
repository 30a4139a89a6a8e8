//! `qsrmicro train`: traces in, a behaviour model out — read the traces, fix the action
//! labels, run the representation search (checkpointing its best-so-far next to the
//! model), build the per-class combined model and save it.

use super::features::ReprKind;
use super::labels::{ActionSpec, RawAction, changes_kind, starts_or_stops};
use super::model::{BehaviourModel, build_model};
use super::observed::{LabelSource, Observed};
use super::search::{SearchConfig, SearchResult, SearchShards, search};
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};

/// Candidates the representation search evaluates unless told otherwise: what `qsrmicro
/// reproduce` gives the shipped QSR models.
pub const DEFAULT_SEARCH_ITERATIONS: usize = 20;
/// Cross-validation folds (by episode) unless told otherwise: the study's.
pub const DEFAULT_FOLDS: usize = 5;
/// The seed unless told otherwise: the shipped models' and the study's.
pub const DEFAULT_SEED: u64 = 1;
/// Qualitative health bins of the attack target in the shipped models' action labels.
pub const DEFAULT_HEALTH_BINS: u8 = 3;

/// The action labels of the shipped models: the default ones with
/// [`DEFAULT_HEALTH_BINS`] health bins of the attack target.
pub fn default_actions() -> ActionSpec {
    ActionSpec {
        health_bins: DEFAULT_HEALTH_BINS,
        ..ActionSpec::default()
    }
}

/// Everything `train` needs; the defaults make the kind of model the project ships.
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
    /// The search's start representation has the `shields` calculus on: `None` = when the
    /// observed units have shields ([`SearchConfig::shields`]).
    pub shields: Option<bool>,
    /// Also fit on every frame where a unit starts or stops acting ([`training_rows`]).
    pub decision_rows: bool,
    /// With `decision_rows`, also every frame where a unit's action changes kind between
    /// moving and firing ([`training_rows_with`]).
    pub attack_decisions: bool,
    /// Calculi on in the search's start representation ([`SearchConfig::start_calculi`]).
    pub start_calculi: Vec<String>,
    /// Build the model from a saved search (an interrupted run's checkpoint) instead of
    /// searching.
    pub from_search: Option<PathBuf>,
    /// As one shard of a search run by concurrent processes ([`SearchShards`]): every
    /// shard searches, shard 1 alone writes the checkpoint and the model.
    pub shards: Option<SearchShards>,
    /// Where the labels are read from ([`LabelSource`]).
    pub labels: LabelSource,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            traces: Vec::new(),
            out: PathBuf::from("models/model.json"),
            learner: "c45".into(),
            representation: ReprKind::Qsr,
            iterations: DEFAULT_SEARCH_ITERATIONS,
            folds: DEFAULT_FOLDS,
            seed: DEFAULT_SEED,
            max_rows: 12_000,
            final_rows: 50_000,
            penalty: 0.02,
            actions: default_actions(),
            progress: false,
            shields: SearchConfig::default().shields,
            decision_rows: SearchConfig::default().decision_rows,
            attack_decisions: SearchConfig::default().attack_decisions,
            start_calculi: Vec::new(),
            from_search: None,
            shards: None,
            labels: LabelSource::AsRecorded,
        }
    }
}

impl TrainOptions {
    /// The representation search these options ask for; `checkpoint`: where its
    /// best-so-far is saved (`None`: nowhere).
    pub fn search_config(&self, checkpoint: Option<PathBuf>) -> SearchConfig {
        SearchConfig {
            learner: self.learner.clone(),
            kind: self.representation,
            iterations: self.iterations.max(1),
            folds: self.folds,
            seed: self.seed,
            max_rows: self.max_rows,
            penalty: self.penalty,
            checkpoint,
            progress: self.progress,
            shields: self.shields,
            decision_rows: self.decision_rows,
            attack_decisions: self.attack_decisions,
            start_calculi: self.start_calculi.clone(),
            shards: self.shards.clone(),
            ..SearchConfig::default()
        }
    }

    /// The rows of `data` the final model is fitted on ([`training_rows_with`]).
    pub fn final_rows_of(&self, data: &Observed) -> Vec<u32> {
        training_rows_with(
            data,
            self.final_rows,
            self.decision_rows,
            self.attack_decisions,
        )
    }
}

/// The rows a search scores on or a model is fitted on: a regular stride of at most
/// `max_rows` labelled samples ([`Observed::rows`]) and, with `decisions`, every labelled
/// sample where the unit starts or stops acting ([`starts_or_stops`]: the decision frames
/// the stride thins away), in sample order.
pub fn training_rows(data: &Observed, max_rows: usize, decisions: bool) -> Vec<u32> {
    training_rows_with(data, max_rows, decisions, false)
}

/// How far back, in frames, [`training_rows_with`] looks through a unit's unlabelled
/// frames (its attack animation, about 7 frames for a Dragoon) for its last labelled
/// action.
pub const LOOKBACK_FRAMES: usize = 32;

/// [`training_rows`], and with `decisions && kinds` also every labelled sample whose
/// action changes kind ([`changes_kind`]: it turns to fire, or walks away after the shot)
/// from the unit's last labelled action. The frames of an attack animation have no label
/// (`observed`), so "walks away after the shot" is compared with the attack before the
/// animation, up to [`LOOKBACK_FRAMES`] back.
pub fn training_rows_with(
    data: &Observed,
    max_rows: usize,
    decisions: bool,
    kinds: bool,
) -> Vec<u32> {
    let mut rows = data.rows(max_rows);
    if decisions {
        add_decision_rows(data, &mut rows, kinds);
    }
    rows
}

/// Adds to `rows` (sorted) every labelled sample of `data` whose unit starts or stops
/// acting against its labelled predecessor ([`starts_or_stops`]) and, with `kinds`, every
/// one whose action changes kind ([`changes_kind`]) from the unit's last labelled action;
/// `rows` stays sorted without duplicates. The decision-row rule of
/// [`training_rows_with`], for row sets drawn some other way (DAgger's weighted refit
/// rows).
pub fn add_decision_rows(data: &Observed, rows: &mut Vec<u32>, kinds: bool) {
    let n = rows.len();
    let last_labelled = |mut j: u32| -> Option<&RawAction> {
        for _ in 0..LOOKBACK_FRAMES {
            let p = data.samples.get(j as usize)?;
            match &p.action {
                Some(a) => return Some(a),
                None => j = p.prev,
            }
        }
        None
    };
    for (i, s) in data.samples.iter().enumerate() {
        let Some(a) = s.action.as_ref() else {
            continue;
        };
        // A start or stop is a change of kind, and against a labelled predecessor
        // `last_labelled` is that predecessor: with `kinds` one test covers both.
        let keep = if kinds {
            last_labelled(s.prev).is_some_and(|p| changes_kind(p, a))
        } else {
            data.samples
                .get(s.prev as usize)
                .and_then(|p| p.action.as_ref())
                .is_some_and(|p| starts_or_stops(p, a))
        };
        if keep {
            rows.push(i as u32);
        }
    }
    if rows.len() > n {
        rows.sort_unstable();
        rows.dedup();
    }
}

/// Where the search checkpoint of a model goes: `NAME.search.json` next to `NAME.json`.
pub fn checkpoint_path(model: &Path) -> PathBuf {
    model.with_extension("search.json")
}

/// Whether these options write the model and the checkpoint: unsharded, or shard 1.
pub fn writes_model(opts: &TrainOptions) -> bool {
    opts.shards
        .as_ref()
        .is_none_or(|x| x.exchange.shard.index == 1)
}

/// Trains, saves the model at `opts.out`, and returns it with its search; a shard other
/// than shard 1 of a sharded search ([`writes_model`]) returns the search alone.
pub fn train(opts: &TrainOptions) -> anyhow::Result<(Option<BehaviourModel>, SearchResult)> {
    if opts.traces.is_empty() {
        bail!("no trace files given (--traces FILE...)");
    }
    opts.actions.validate().map_err(anyhow::Error::msg)?;
    let data = Observed::from_traces_labelled(&opts.traces, opts.labels)?;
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
            let writes = writes_model(opts);
            let cfg = opts.search_config(writes.then(|| checkpoint_path(&opts.out)));
            let res = search(&data, &vocab, &cfg)?;
            if !writes {
                return Ok((None, res));
            }
            res
        }
    };
    let rows = opts.final_rows_of(&data);
    tracing::info!("{} rows for the final model", rows.len());
    let iterations = res.iterations_done;
    let model = build_model(&data, &res, &rows, iterations).map_err(anyhow::Error::msg)?;
    model.save(&opts.out)?;
    Ok((Some(model), res))
}

/// Trains a model from samples already in memory (the library form of `qsrmicro train`,
/// without re-reading traces) and saves it at `opts.out`.
pub fn train_observed(
    data: &Observed,
    opts: &TrainOptions,
) -> anyhow::Result<super::model::BehaviourModel> {
    opts.actions.validate().map_err(anyhow::Error::msg)?;
    let vocab = data.vocab(&opts.actions);
    let res = super::search::search(data, &vocab, &opts.search_config(None))?;
    let rows = opts.final_rows_of(data);
    let model = super::model::build_model(data, &res, &rows, res.iterations_done)
        .map_err(anyhow::Error::msg)?;
    model.save(&opts.out)?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_rows_keep_the_stride_and_every_start_and_stop() {
        let dir = std::env::temp_dir().join(format!("qsrmicro-train-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("toy.jsonl.gz");
        super::super::toy_world::write_trace(&p, 4, 100, 300).unwrap();
        let data = Observed::from_traces(&[&p]).unwrap();
        let stride = data.rows(60);
        assert_eq!(training_rows(&data, 60, false), stride);
        let rows = training_rows(&data, 60, true);
        assert!(
            rows.windows(2).all(|w| w[0] < w[1]),
            "sorted, no duplicates"
        );
        assert!(stride.iter().all(|r| rows.binary_search(r).is_ok()));
        let mut decisions = 0;
        for (i, s) in data.samples.iter().enumerate() {
            let prev = data
                .samples
                .get(s.prev as usize)
                .and_then(|p| p.action.as_ref());
            if let (Some(a), Some(p)) = (s.action.as_ref(), prev)
                && starts_or_stops(p, a)
            {
                decisions += 1;
                assert!(
                    rows.binary_search(&(i as u32)).is_ok(),
                    "sample {i} starts or stops"
                );
            }
        }
        assert!(decisions > 0, "the toy expert stands and runs");
        assert!(rows.len() > stride.len());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn attack_decision_rows_keep_every_turn_to_fire_and_away() {
        let dir = std::env::temp_dir().join(format!("qsrmicro-train-kinds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("toy.jsonl.gz");
        super::super::toy_world::write_trace(&p, 4, 100, 300).unwrap();
        let data = Observed::from_traces(&[&p]).unwrap();
        let idle_only = training_rows(&data, 60, true);
        assert_eq!(training_rows_with(&data, 60, true, false), idle_only);
        assert_eq!(
            training_rows_with(&data, 60, false, true),
            data.rows(60),
            "no decision rows at all without `decisions`"
        );
        let rows = training_rows_with(&data, 60, true, true);
        assert!(rows.windows(2).all(|w| w[0] < w[1]));
        assert!(idle_only.iter().all(|r| rows.binary_search(r).is_ok()));
        let (mut to_fire, mut away) = (0, 0);
        for (i, s) in data.samples.iter().enumerate() {
            let prev = data
                .samples
                .get(s.prev as usize)
                .and_then(|p| p.action.as_ref());
            let (Some(a), Some(p)) = (s.action.as_ref(), prev) else {
                continue;
            };
            use super::super::labels::ActionKind::{Attack, Move};
            match (p.kind, a.kind) {
                (Move, Attack) => to_fire += 1,
                (Attack, Move) => away += 1,
                _ => continue,
            }
            assert!(rows.binary_search(&(i as u32)).is_ok(), "sample {i}");
        }
        assert!(to_fire > 0 && away > 0, "the toy expert fires and runs");
        assert!(rows.len() > idle_only.len());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
