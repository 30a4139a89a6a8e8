//! The representation search (the thesis's Algorithm 1): random search with a tabu set
//! over the state representation, the learner's hyper-parameters and the temporal window.
//!
//! The outer loop perturbs the QSR parameters of the best representation so far with
//! Gaussian noise; the inner loop samples, for that representation, hyper-parameters and
//! a window. Every candidate is scored by k-fold cross-validation with folds by episode
//! (the same folds for every candidate): score = R_K − λ·(bits/100)², where bits is the
//! representation's complexity (log2 of its number of possible states), so the search
//! prefers conservative representations. From the one multi-class confusion matrix of a
//! candidate each action class also gets its one-vs-rest Matthews correlation, and the
//! search keeps the best candidate **per action class** (the thesis's per-action
//! representations). The action labels are fixed for the whole search.
//!
//! The candidates of one outer step are evaluated in parallel (rayon) and gathered in
//! order, so a seed gives the same search on any number of threads — or of processes:
//! sharded ([`SearchShards`]), each process scores its block of a step's candidates and
//! gathers the others'. After each outer step
//! the best-so-far is written to a checkpoint file, so an interrupted search keeps it.

use super::classifiers::LearnerParams;
use super::features::{ReprKind, StateSpec};
use super::observed::Table;
use super::observed::{Frames, Observed, Vocab};
use super::search_cv::{Folds, cross_validate_cfs, cross_validate_prepared};
pub use super::search_shard::SearchShards;
use crate::learn::c45::Prepared;
use crate::learn::{Dataset, LearnError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::path::PathBuf;
use std::time::Instant;

/// What a search explores and how.
#[derive(Clone, Debug)]
pub struct SearchConfig {
    /// `c45`, `nb` or `knn`.
    pub learner: String,
    pub kind: ReprKind,
    /// Candidates evaluated in all (the first is the default representation).
    pub iterations: usize,
    /// Cross-validation folds (by episode).
    pub folds: usize,
    pub seed: u64,
    /// Rows the search scores on (a regular stride over the labelled samples; 0 = all).
    pub max_rows: usize,
    /// λ of the complexity penalty.
    pub penalty: f64,
    /// Candidates per outer step (hyper-parameters and windows sampled per perturbed
    /// representation).
    pub inner: usize,
    /// Where the best-so-far is written after each outer step.
    pub checkpoint: Option<PathBuf>,
    /// Whether to draw a progress bar on stderr.
    pub progress: bool,
    /// Whether the search starts from the default representation with the `shields`
    /// calculus on (own and team shields): `None` = when the observed units have shields
    /// (Protoss), so that "the team's shields are back" — what the expert waits for
    /// between the fights of a scripted map — is part of every state the search starts
    /// from; `Some(b)`: always / never. Default `None`
    /// (docs/experiments/the-fall-of-the-empire.md: on Fall of the Empire it and
    /// `decision_rows` together end the stall; kiting has no shields, 2 Dragoons vs 3
    /// Hydralisks measured no worse).
    pub shields: Option<bool>,
    /// Whether the rows also hold every frame where a unit starts or stops acting
    /// ([`super::train::training_rows`]). Default on (docs/experiments/label-rules.md).
    pub decision_rows: bool,
    /// With `decision_rows`, the rows also hold every frame where a unit turns from moving
    /// to firing or back ([`super::train::training_rows_with`]). Default on
    /// (docs/experiments/label-rules.md: Fall of the Empire 7.77 → 14.13 kills, kiting
    /// 12.93 → 13.59 kills, 2 Dragoons vs 3 Hydralisks 89 % → 95 % wins).
    pub attack_decisions: bool,
    /// Calculi switched on in the representation the search starts from, by their
    /// `qsr::Calculi` field names (e.g. `health_cmp`, `reach`); empty by default.
    pub start_calculi: Vec<String>,
    /// As one shard of a search run by concurrent processes: each outer step scores this
    /// shard's block of the candidates and gathers the others' ([`SearchShards`]).
    pub shards: Option<SearchShards>,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            learner: "c45".into(),
            kind: ReprKind::Qsr,
            iterations: 100,
            folds: 10,
            seed: 1,
            max_rows: 12_000,
            penalty: 0.02,
            inner: 8,
            checkpoint: None,
            progress: false,
            shields: None,
            decision_rows: true,
            attack_decisions: true,
            start_calculi: Vec::new(),
            shards: None,
        }
    }
}

/// One point of the search space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub state: StateSpec,
    pub learner: LearnerParams,
}

/// A scored candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    pub iteration: usize,
    pub candidate: Candidate,
    pub accuracy: f64,
    pub r_k: f64,
    /// One-vs-rest Matthews correlation of each action class.
    pub class_mcc: Vec<f64>,
    pub complexity_bits: f64,
    /// R_K minus the complexity penalty.
    pub score: f64,
}

/// The state of a search: what the checkpoint holds and what a model is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    pub learner: String,
    pub kind: ReprKind,
    pub seed: u64,
    pub folds: usize,
    pub penalty: f64,
    pub max_rows: usize,
    pub rows: usize,
    /// The fixed label vocabulary.
    pub vocab: Vocab,
    pub iterations_done: usize,
    pub seconds: f64,
    /// The first candidate (the default representation), for comparison.
    pub first: Option<Evaluated>,
    /// The best by overall score.
    pub best: Option<Evaluated>,
    /// Per action class, the candidate with the best penalised one-vs-rest MCC.
    pub best_per_class: Vec<Option<Evaluated>>,
}

impl SearchResult {
    /// Writes the result as JSON (to a temporary file renamed into place, so a reader
    /// never sees half a checkpoint).
    pub fn save(&self, path: &std::path::Path) -> std::io::Result<()> {
        let json = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        super::files::write_atomic(path, &json)
    }
}

/// How far an outer step moves the representation: the standard deviation of
/// `qsr::Config::perturb`'s Gaussian steps as a fraction of each parameter's range.
pub const PERTURB_SIGMA: f64 = 0.15;

/// The representation's QSR parameters perturbed with Gaussian noise
/// (`qsr::Config::perturb`: star sectors, ring width and count, QTC variant and threshold,
/// health thresholds, slot counts, which calculi are on).
pub fn perturb<R: Rng + ?Sized>(s: &StateSpec, rng: &mut R) -> StateSpec {
    let mut n = s.clone();
    n.qsr = s.qsr.perturb(rng, PERTURB_SIGMA);
    n
}

/// Hyper-parameters sampled for a learner.
pub fn sample_learner<R: Rng + ?Sized>(name: &str, rng: &mut R) -> LearnerParams {
    let pick = |rng: &mut R, xs: &[f32]| xs[rng.random_range(0..xs.len())];
    match name {
        "nb" => LearnerParams::Nb {
            alpha: pick(rng, &[0.1, 0.25, 0.5, 1.0, 2.0]),
        },
        "knn" => LearnerParams::Knn {
            k: pick(rng, &[1.0, 3.0, 5.0, 7.0, 9.0, 15.0]) as u8,
            weighted: rng.random_bool(0.5),
        },
        _ => LearnerParams::C45 {
            cf: pick(rng, &[0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5]),
            min_obj: pick(rng, &[1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 30.0]) as u32,
        },
    }
}

/// The fields a metric representation ignores set to their defaults, so that the tabu
/// set does not count the same metric representation twice (a metric perspective reads
/// only the slot counts and whether the enemy count is on).
fn canonical(mut s: StateSpec) -> StateSpec {
    if s.kind == ReprKind::Metric {
        let d = crate::qsr::Config::default();
        let (k_enemies, k_allies, count) = (
            s.qsr.k_enemies,
            s.qsr.k_allies,
            s.qsr.calculi.is_on("count"),
        );
        s.qsr = crate::qsr::Config {
            k_enemies,
            k_allies,
            ..d
        };
        s.qsr.calculi.set("count", count);
    }
    s
}

/// Penalised score of a correlation under a representation of `bits` bits.
pub fn penalised(r: f64, bits: f64, lambda: f64) -> f64 {
    r - lambda * (bits / 100.0).powi(2)
}

/// Scores one candidate on the rows `rows` of `data` with the search's `folds` (over those
/// rows) and the vocabulary's class names.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    data: &Observed,
    vocab: &Vocab,
    names: &[String],
    rows: &[u32],
    c: &Candidate,
    folds: &Folds,
    lambda: f64,
    iteration: usize,
) -> Result<Evaluated, SearchError> {
    evaluate_with(data, vocab, names, rows, c, folds, lambda, iteration, None)
}

/// [`evaluate`] with the candidate's table assembled from `frames` when given (frame
/// encodings of its representation over `rows`, [`Observed::frames`]): the same table.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_with(
    data: &Observed,
    vocab: &Vocab,
    names: &[String],
    rows: &[u32],
    c: &Candidate,
    folds: &Folds,
    lambda: f64,
    iteration: usize,
    frames: Option<&Frames>,
) -> Result<Evaluated, SearchError> {
    let e = Encoded::new(data, vocab, names, rows, c, frames)?;
    evaluate_encoded(&e, vocab, c, folds, lambda, iteration)
}

/// A candidate's table, its data set and the learner's split-selection data on it: what
/// every candidate of one representation and window learns from ([`evaluate_encoded`]).
pub struct Encoded {
    table: Table,
    dataset: Dataset,
    prepared: Option<Prepared>,
}

impl Encoded {
    /// `c`'s table over `rows` (from `frames` when given, as [`evaluate_with`]) for the
    /// learner of `c`.
    pub fn new(
        data: &Observed,
        vocab: &Vocab,
        names: &[String],
        rows: &[u32],
        c: &Candidate,
        frames: Option<&Frames>,
    ) -> Result<Self, SearchError> {
        let table = match frames {
            Some(f) => data.table_from(f, &c.state, vocab, rows),
            None => data.table(&c.state, vocab, rows),
        };
        let dataset = table.to_dataset(names.to_vec()).map_err(LearnError::from)?;
        let prepared = c.learner.prepare(&dataset);
        Ok(Encoded {
            table,
            dataset,
            prepared,
        })
    }
}

/// [`evaluate_with`] on `c`'s encoding `e` (made for `c`'s representation, window and
/// kind of learner): the same result.
pub fn evaluate_encoded(
    e: &Encoded,
    vocab: &Vocab,
    c: &Candidate,
    folds: &Folds,
    lambda: f64,
    iteration: usize,
) -> Result<Evaluated, SearchError> {
    let cv = cross_validate_prepared(&e.table, &e.dataset, &c.learner, folds, e.prepared.as_ref())?;
    Ok(scored(&cv, vocab, c, lambda, iteration))
}

/// [`evaluate_encoded`] of C4.5 candidates `cs` of one encoding `e` and one minimum leaf
/// size, differing in their pruning factor: each fold's tree is grown once for all of them
/// ([`cross_validate_cfs`]), the same results. `iterations` are the candidates' numbers.
pub fn evaluate_encoded_cfs(
    e: &Encoded,
    vocab: &Vocab,
    cs: &[&Candidate],
    folds: &Folds,
    lambda: f64,
    iterations: &[usize],
) -> Result<Vec<Evaluated>, SearchError> {
    let (min_obj, cfs) = same_min_obj(cs).expect("C4.5 candidates of one minimum leaf size");
    let cvs = cross_validate_cfs(
        &e.table,
        &e.dataset,
        min_obj,
        &cfs,
        folds,
        e.prepared.as_ref(),
    )?;
    Ok(cvs
        .iter()
        .zip(cs)
        .zip(iterations)
        .map(|((cv, c), &at)| scored(cv, vocab, c, lambda, at))
        .collect())
}

/// The minimum leaf size that the C4.5 candidates `cs` share and their pruning factors;
/// `None` when one is not C4.5 or the sizes differ.
fn same_min_obj(cs: &[&Candidate]) -> Option<(u32, Vec<f32>)> {
    let mut min_obj = None;
    let mut cfs = Vec::with_capacity(cs.len());
    for c in cs {
        let LearnerParams::C45 { cf, min_obj: m } = c.learner else {
            return None;
        };
        if *min_obj.get_or_insert(m) != m {
            return None;
        }
        cfs.push(cf);
    }
    Some((min_obj?, cfs))
}

/// A candidate's result from its pooled confusion matrix `cv`.
fn scored(
    cv: &crate::learn::metrics::Confusion,
    vocab: &Vocab,
    c: &Candidate,
    lambda: f64,
    iteration: usize,
) -> Evaluated {
    let bits = c.state.complexity_bits();
    let r_k = cv.r_k();
    Evaluated {
        iteration,
        candidate: c.clone(),
        accuracy: cv.accuracy(),
        r_k,
        class_mcc: (0..vocab.len()).map(|k| cv.mcc(k)).collect(),
        complexity_bits: bits,
        score: penalised(r_k, bits, lambda),
    }
}

/// The candidates of a block in groups evaluated together: candidates that share an
/// encoding (`shared`) and are C4.5 of one minimum leaf size grow each fold's tree once
/// ([`evaluate_encoded_cfs`]); every other candidate is a group of its own. Groups in the
/// order of their first candidates.
fn cf_groups(own: &[Candidate], shared: &[Option<std::sync::Arc<Encoded>>]) -> Vec<Vec<usize>> {
    let key = |i: usize| {
        let LearnerParams::C45 { min_obj, .. } = own[i].learner else {
            return None;
        };
        shared[i]
            .as_ref()
            .map(|e| (std::sync::Arc::as_ptr(e), min_obj))
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for i in 0..own.len() {
        match key(i).and_then(|k| groups.iter_mut().find(|g| key(g[0]) == Some(k))) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// A candidate state's representation apart from its window: candidates with the same
/// key encode every frame the same.
fn frame_key(s: &StateSpec) -> String {
    serde_json::to_string(&StateSpec {
        window: 0,
        ..s.clone()
    })
    .unwrap_or_default()
}

/// The frame encodings of every representation that two or more candidates of `batch`
/// share (over `rows`, for the longest of their windows), by [`frame_key`]: a search step
/// samples windows and learners for one representation, so its candidates encode each
/// frame once instead of once per candidate and window position. `keys` are the batch's
/// [`frame_key`]s, in order.
fn shared_frames(
    data: &Observed,
    batch: &[Candidate],
    keys: &[String],
    rows: &[u32],
) -> Vec<(String, Frames)> {
    let mut groups: Vec<(String, &StateSpec, u8, usize)> = Vec::new();
    for (c, k) in batch.iter().zip(keys) {
        match groups.iter_mut().find(|g| g.0 == *k) {
            Some(g) => {
                g.2 = g.2.max(c.state.window);
                g.3 += 1;
            }
            None => groups.push((k.clone(), &c.state, c.state.window, 1)),
        }
    }
    groups
        .into_iter()
        .filter(|g| g.3 >= 2)
        .map(|(k, s, w, _)| (k, data.frames(s, rows, w)))
        .collect()
}

/// The encodings ([`Encoded`]) that two or more candidates of `batch` share: those with the
/// same representation (`keys`, [`frame_key`]) and window learn on the same table (a step
/// samples windows and learners for one representation), so it is encoded, turned into a
/// data set and prepared once. Per candidate, its shared encoding or `None`. Built in
/// parallel; each is dropped with its last candidate's.
fn shared_encodings(
    data: &Observed,
    vocab: &Vocab,
    names: &[String],
    rows: &[u32],
    batch: &[Candidate],
    keys: &[String],
    frames: &[(String, Frames)],
) -> Result<Vec<Option<std::sync::Arc<Encoded>>>, SearchError> {
    let group = |i: usize| (&keys[i], batch[i].state.window, batch[i].learner.name());
    let firsts: Vec<usize> = (0..batch.len())
        .filter(|&i| (0..i).all(|j| group(j) != group(i)))
        .filter(|&i| (i + 1..batch.len()).any(|j| group(j) == group(i)))
        .collect();
    let built: Vec<std::sync::Arc<Encoded>> = firsts
        .par_iter()
        .map(|&i| {
            let f = frames.iter().find(|(k, _)| *k == keys[i]).map(|(_, f)| f);
            Encoded::new(data, vocab, names, rows, &batch[i], f).map(std::sync::Arc::new)
        })
        .collect::<Result<_, _>>()?;
    Ok((0..batch.len())
        .map(|i| {
            firsts
                .iter()
                .position(|&f| group(f) == group(i))
                .map(|p| built[p].clone())
        })
        .collect())
}

/// Errors of a search.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    #[error("no labelled samples: the traces hold no frame with a next frame")]
    NoData,
    #[error("unknown learner `{0}` (expected c45, nb or knn)")]
    UnknownLearner(String),
    #[error("start calculi: {0}")]
    Calculus(String),
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error(transparent)]
    Shard(#[from] crate::shard::ShardError),
    #[error("cannot write the checkpoint {}: {source}", path.display())]
    Checkpoint {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// The default QSR representation with the domain-specific calculi switched on, alone
/// and together, most promising first (none for a metric representation, which does not
/// read them).
fn seeded_variants(default: &StateSpec) -> Vec<StateSpec> {
    if default.kind != ReprKind::Qsr {
        return Vec::new();
    }
    let with = |f: &dyn Fn(&mut crate::qsr::Calculi)| {
        let mut s = default.clone();
        f(&mut s.qsr.calculi);
        s
    };
    // In a frame that turns with the unit the map's walls are known only by clearance:
    // try it first there (a map-frame search is seeded as before).
    let turning: Vec<StateSpec> = if default.qsr.frame == crate::qsr::Frame::Map {
        Vec::new()
    } else {
        vec![with(&|c| {
            c.set("reach", true);
            c.set("clearance", true);
        })]
    };
    turning
        .into_iter()
        .chain([
            with(&|c| c.set("reach", true)),
            with(&|c| {
                c.set("reach", true);
                c.set("landmarks", true);
            }),
            with(&|c| {
                c.set("reach", true);
                c.set("timing", true);
                c.set("landmarks", true);
            }),
            with(&|c| c.set("landmarks", true)),
            with(&|c| c.set("shields", true)),
        ])
        // The nearest enemy's frame for a map-frame search. A search whose labels turn
        // (`train --frame enemy`) keeps every state in the labels' frame (see `pin_frame`).
        .chain((default.qsr.frame == crate::qsr::Frame::Map).then(|| {
            let mut s = default.clone();
            s.qsr.frame = crate::qsr::Frame::Enemy;
            s
        }))
        .collect()
}

/// Keeps a candidate state in the labels' frame when that frame turns with the unit: a
/// model whose actions say "away from the nearest enemy" but whose states say "east"
/// cannot carry over to a rotated map, and cross-validation on one orientation cannot see
/// the difference (on the rotated 2v3 arena, 3 of 9 components drifted to the map frame).
/// Map-frame labels leave the state's frame free.
fn pin_frame(mut s: StateSpec, labels: crate::qsr::Frame) -> StateSpec {
    if labels != crate::qsr::Frame::Map {
        s.qsr.frame = labels;
    }
    s
}

/// `calculi` with the named ones switched on; an unknown name is an error listing the known.
pub fn with_calculi(
    calculi: &crate::qsr::Calculi,
    names: &[String],
) -> Result<crate::qsr::Calculi, SearchError> {
    calculi.switch_on(names).map_err(SearchError::Calculus)
}

/// Whether any observed own unit has shields (a Protoss unit: its shields regenerate).
pub fn has_shields(data: &Observed) -> bool {
    data.samples
        .iter()
        .any(|s| s.view.me.unit_type.data().shields > 0)
}

/// Runs the search on `data` with the fixed labels `vocab`.
pub fn search(
    data: &Observed,
    vocab: &Vocab,
    cfg: &SearchConfig,
) -> Result<SearchResult, SearchError> {
    if LearnerParams::default_for(&cfg.learner).is_none() {
        return Err(SearchError::UnknownLearner(cfg.learner.clone()));
    }
    let rows = super::train::training_rows_with(
        data,
        cfg.max_rows,
        cfg.decision_rows,
        cfg.attack_decisions,
    );
    tracing::info!("{} rows for the search", rows.len());
    if rows.is_empty() || vocab.is_empty() {
        return Err(SearchError::NoData);
    }
    let start = Instant::now();
    let names = vocab.names();
    // The folds depend only on the labels and episodes: the same for every candidate.
    let labels = data.table(
        &StateSpec {
            window: 0,
            ..StateSpec::default()
        },
        vocab,
        &rows,
    );
    let folds = Folds::new(&labels, names.clone(), cfg.folds, cfg.seed);
    drop(labels);
    let mut rng = Pcg64Mcg::seed_from_u64(cfg.seed ^ 0x5eed_5ea2_c400_0001);
    let mut res = SearchResult {
        learner: cfg.learner.clone(),
        kind: cfg.kind,
        seed: cfg.seed,
        folds: cfg.folds,
        penalty: cfg.penalty,
        max_rows: cfg.max_rows,
        rows: rows.len(),
        vocab: vocab.clone(),
        iterations_done: 0,
        seconds: 0.0,
        first: None,
        best: None,
        best_per_class: vec![None; vocab.len()],
    };
    let bar = if cfg.progress {
        ProgressBar::with_draw_target(Some(cfg.iterations as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(format!("search {} {}", cfg.learner, cfg.kind));
    let mut tabu: HashSet<String> = HashSet::new();
    let mut default_state = StateSpec {
        kind: cfg.kind,
        regions: data.regions().to_vec(),
        ..StateSpec::default()
    };
    default_state
        .qsr
        .calculi
        .set("shields", cfg.shields.unwrap_or_else(|| has_shields(data)));
    default_state.qsr.calculi = with_calculi(&default_state.qsr.calculi, &cfg.start_calculi)?;
    // The state starts in the labels' frame, so that state and action agree.
    default_state.qsr.frame = vocab.spec.frame;
    let default_learner = LearnerParams::default_for(&cfg.learner).expect("checked above");
    while res.iterations_done < cfg.iterations {
        // Outer step: perturb the best representation so far (the default at first).
        let centre = res
            .best
            .as_ref()
            .map_or(default_state.clone(), |b| b.candidate.state.clone());
        let want = cfg.inner.max(1).min(cfg.iterations - res.iterations_done);
        let mut batch = Vec::with_capacity(want);
        if res.iterations_done == 0 {
            let c = Candidate {
                state: canonical(default_state.clone()),
                learner: default_learner.clone(),
            };
            tabu.insert(serde_json::to_string(&c).unwrap_or_default());
            batch.push(c);
            // The domain-specific calculi (weapon reach, cooldown timing, landmarks,
            // shields) are off in the default and a perturbation flips a switch rarely:
            // try them on the default once, so a short search sees what they add (in at
            // most half of the first batch: the rest stays random).
            for s in seeded_variants(&default_state) {
                let c = Candidate {
                    state: canonical(s),
                    learner: default_learner.clone(),
                };
                if batch.len() < want.div_ceil(2)
                    && tabu.insert(serde_json::to_string(&c).unwrap_or_default())
                {
                    batch.push(c);
                }
            }
        }
        let state = if res.iterations_done == 0 {
            centre.clone()
        } else {
            perturb(&centre, &mut rng)
        };
        let mut tries = 0;
        while batch.len() < want && tries < 64 * want {
            tries += 1;
            let mut s = if tries > 8 * want {
                // This representation's neighbourhood is used up: move on.
                perturb(&state, &mut rng)
            } else {
                state.clone()
            };
            s.kind = cfg.kind;
            s.window = rng.random_range(0..=super::features::MAX_WINDOW as u8);
            let c = Candidate {
                state: canonical(pin_frame(s, vocab.spec.frame)),
                learner: sample_learner(&cfg.learner, &mut rng),
            };
            if tabu.insert(serde_json::to_string(&c).unwrap_or_default()) {
                batch.push(c);
            }
        }
        if batch.is_empty() {
            break; // the whole neighbourhood is tabu
        }
        let base = res.iterations_done;
        // The candidates `block` of the batch, scored in parallel and gathered in order;
        // candidates of the block with the same table share its encoding.
        let evaluate_block = |block: std::ops::Range<usize>| {
            let own = &batch[block.clone()];
            let keys: Vec<String> = own.iter().map(|c| frame_key(&c.state)).collect();
            let frames = shared_frames(data, own, &keys, &rows);
            let shared = shared_encodings(data, vocab, &names, &rows, own, &keys, &frames)?;
            let groups = cf_groups(own, &shared);
            let done = groups
                .par_iter()
                .map(|g| {
                    let at = |i: usize| base + block.start + i;
                    let e = match (&shared[g[0]], g.len()) {
                        (Some(enc), 1) => {
                            let c = &own[g[0]];
                            evaluate_encoded(enc, vocab, c, &folds, cfg.penalty, at(g[0]))
                                .map(|e| vec![e])
                        }
                        (Some(enc), _) => {
                            let cs: Vec<&Candidate> = g.iter().map(|&i| &own[i]).collect();
                            let ats: Vec<usize> = g.iter().map(|&i| at(i)).collect();
                            evaluate_encoded_cfs(enc, vocab, &cs, &folds, cfg.penalty, &ats)
                        }
                        (None, _) => {
                            let (i, c) = (g[0], &own[g[0]]);
                            let f = frames.iter().find(|(k, _)| *k == keys[i]).map(|(_, f)| f);
                            evaluate_with(
                                data,
                                vocab,
                                &names,
                                &rows,
                                c,
                                &folds,
                                cfg.penalty,
                                at(i),
                                f,
                            )
                            .map(|e| vec![e])
                        }
                    };
                    bar.inc(g.len() as u64);
                    e
                })
                .collect::<Result<Vec<Vec<Evaluated>>, _>>()?;
            // Back in candidate order.
            let mut out: Vec<Option<Evaluated>> = vec![None; own.len()];
            for (g, es) in groups.iter().zip(done) {
                for (&i, e) in g.iter().zip(es) {
                    out[i] = Some(e);
                }
            }
            Ok::<_, SearchError>(out.into_iter().flatten().collect::<Vec<Evaluated>>())
        };
        let done = match &cfg.shards {
            None => evaluate_block(0..batch.len())?,
            Some(x) => x.step(cfg, data, rows.len(), &batch, base, evaluate_block)?,
        };
        for e in done {
            if res.first.is_none() {
                res.first = Some(e.clone());
            }
            if res.best.as_ref().is_none_or(|b| e.score > b.score) {
                res.best = Some(e.clone());
            }
            for (k, slot) in res.best_per_class.iter_mut().enumerate() {
                let s = penalised(e.class_mcc[k], e.complexity_bits, cfg.penalty);
                let better = slot
                    .as_ref()
                    .is_none_or(|b| s > penalised(b.class_mcc[k], b.complexity_bits, cfg.penalty));
                if better {
                    *slot = Some(e.clone());
                }
            }
            res.iterations_done += 1;
        }
        res.seconds = start.elapsed().as_secs_f64();
        if let Some(b) = &res.best {
            bar.set_message(format!("best R_K {:.3} (score {:.3})", b.r_k, b.score));
        }
        if let Some(p) = &cfg.checkpoint {
            res.save(p).map_err(|e| SearchError::Checkpoint {
                path: p.clone(),
                source: e,
            })?;
        }
    }
    bar.finish_and_clear();
    res.seconds = start.elapsed().as_secs_f64();
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qsr_searches_seed_the_domain_calculi_and_metric_searches_do_not() {
        let qsr = StateSpec::default();
        assert_eq!(qsr.kind, ReprKind::Qsr);
        let v = seeded_variants(&qsr);
        assert!(v[0].qsr.calculi.is_on("reach") && !v[0].qsr.calculi.is_on("landmarks"));
        let mut seen: HashSet<String> = HashSet::new();
        seen.insert(serde_json::to_string(&canonical(qsr.clone())).unwrap());
        for s in &v {
            // Each differs from the default only in its calculi, and from the others.
            assert_eq!((s.window, s.qsr.k_enemies), (qsr.window, qsr.qsr.k_enemies));
            assert!(seen.insert(serde_json::to_string(&canonical(s.clone())).unwrap()));
        }
        let metric = StateSpec {
            kind: ReprKind::Metric,
            ..StateSpec::default()
        };
        assert!(seeded_variants(&metric).is_empty());
        // The enemy frame is seeded last; a search in the enemy frame tries clearance first
        // and stays in it.
        assert_eq!(v.last().unwrap().qsr.frame, crate::qsr::Frame::Enemy);
        let mut enemy = StateSpec::default();
        enemy.qsr.frame = crate::qsr::Frame::Enemy;
        let e = seeded_variants(&enemy);
        assert!(e[0].qsr.calculi.is_on("clearance") && e[0].qsr.calculi.is_on("reach"));
        assert!(e.iter().all(|s| s.qsr.frame == crate::qsr::Frame::Enemy));
        // A perturbed state that drifted to the map frame is put back in the labels'.
        let mut drifted = enemy.clone();
        drifted.qsr.frame = crate::qsr::Frame::Map;
        assert_eq!(
            pin_frame(drifted.clone(), crate::qsr::Frame::Enemy)
                .qsr
                .frame,
            crate::qsr::Frame::Enemy
        );
        assert_eq!(
            pin_frame(drifted, crate::qsr::Frame::Map).qsr.frame,
            crate::qsr::Frame::Map
        );
    }

    #[test]
    fn start_calculi_are_switched_on_by_name() {
        let d = crate::qsr::Calculi::default();
        assert!(!d.is_on("health_cmp") && !d.is_on("reach"));
        let c = with_calculi(&d, &["health_cmp".into(), "reach".into()]).unwrap();
        assert!(c.is_on("health_cmp") && c.is_on("reach"));
        assert_eq!(c.is_on("star"), d.is_on("star"));
        // Calculi a file does not mention while they are off are switched on too.
        let names = ["threat", "clearance", "aim", "danger"].map(String::from);
        let t = with_calculi(&d, &names).unwrap();
        assert!(
            ["threat", "clearance", "aim", "danger"]
                .iter()
                .all(|n| t.is_on(n))
        );
        assert!(!t.is_on("reach"));
        let e = with_calculi(&d, &["nope".into()]).unwrap_err().to_string();
        assert!(
            e.contains("unknown calculus `nope`")
                && e.contains("health_cmp")
                && e.contains("threat")
                && e.contains("danger"),
            "{e}"
        );
    }
}
