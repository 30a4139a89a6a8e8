//! Behaviour models: the result of learning by observation, as a versioned JSON file
//! (`models/NAME.json`) — the representations, the classifiers, the label vocabulary and
//! where it all came from — and the allocation-free prediction the `learned` agent calls.
//!
//! A model has one component per distinct representation chosen by the search: every
//! action class is answered by the component whose representation predicted that class
//! best (one-vs-rest). At prediction each component reads the unit's state through its own
//! representation and gives its distribution; a class's confidence is its own component's
//! probability, and the most confident class wins.

use super::classifiers::{Classifier, LearnerParams};
use super::cv::Folds;
use super::features::{MAX_WINDOW, ReprKind, StateSpec, UnitView};
use super::labels::ActionQsr;
use super::observed::{Observed, TraceProvenance, Vocab};
use super::search::SearchResult;
use crate::learn::metrics::Confusion;
use crate::qsr::PerspectiveBuf;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` field of every model file.
pub const MODEL_FORMAT: &str = "qsrmicro-model";
/// The model version this build writes and reads.
/// 2: the learners are `learn::c45` (J48 with subtree raising), `learn::naive_bayes` and
/// `learn::knn`; version-1 files (lbo's own tree) no longer load.
pub const MODEL_VERSION: u32 = 2;

/// One representation and the classifier fitted through it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Component {
    pub state: StateSpec,
    pub learner: LearnerParams,
    pub classifier: Classifier,
    /// The action classes this component answers.
    pub classes: Vec<u16>,
}

/// Cross-validated scores of a class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassScore {
    pub label: String,
    pub support: u64,
    pub precision: f64,
    pub recall: f64,
    pub mcc: f64,
}

/// Where a model came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub traces: Vec<TraceProvenance>,
    pub episodes: u32,
    pub learner: String,
    pub representation: ReprKind,
    pub seed: u64,
    pub iterations: usize,
    pub folds: usize,
    /// Rows the search scored on, and the stride rule that chose them.
    pub search_rows: usize,
    pub max_rows: usize,
    pub penalty: f64,
    pub search_seconds: f64,
    /// Cross-validated scores of the first (default) and best single representation.
    pub first_r_k: f64,
    pub best_r_k: f64,
    pub best_accuracy: f64,
    /// Cross-validated scores of the combined (per-class) model.
    pub cv_accuracy: f64,
    pub cv_r_k: f64,
    pub per_class: Vec<ClassScore>,
}

/// A learned behaviour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourModel {
    pub format: String,
    pub version: u32,
    /// Version of the qsrmicro that wrote it.
    pub qsrmicro: String,
    /// The action labels (their granularity and vocabulary).
    pub actions: Vocab,
    pub components: Vec<Component>,
    /// For each action class, the index of the component that answers it.
    pub class_component: Vec<u16>,
    pub provenance: Provenance,
}

/// Errors loading or saving a model; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a qsrmicro model (corrupt or wrong file): {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
    #[error("{}: model format version {found}, this qsrmicro reads version {MODEL_VERSION}", path.display())]
    Version { path: PathBuf, found: u64 },
    #[error("{}: inconsistent model: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}

/// The last frames of one unit, newest first: what a model's temporal window reads.
#[derive(Clone, Debug, Default)]
pub struct UnitHistory {
    views: [UnitView; MAX_WINDOW + 1],
    len: usize,
    head: usize,
}

impl UnitHistory {
    /// Adds the newest frame's view (the oldest falls out).
    pub fn push(&mut self, v: UnitView) {
        self.head = (self.head + MAX_WINDOW) % (MAX_WINDOW + 1);
        self.views[self.head] = v;
        self.len = (self.len + 1).min(MAX_WINDOW + 1);
    }

    /// The view `ago` frames back (0 = newest); beyond the known frames, the oldest.
    pub fn get(&self, ago: usize) -> &UnitView {
        let a = ago.min(self.len.saturating_sub(1));
        &self.views[(self.head + a) % (MAX_WINDOW + 1)]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// Scratch space for [`BehaviourModel::predict`], made once per agent: per component its
/// feature width, a perspective buffer and a class distribution.
#[derive(Clone, Debug)]
pub struct Scratch {
    x: Vec<f32>,
    widths: Vec<usize>,
    bufs: Vec<PerspectiveBuf>,
    dists: Vec<Vec<f64>>,
}

impl BehaviourModel {
    /// Scratch space sized for this model.
    pub fn scratch(&self) -> Scratch {
        let widths: Vec<usize> = self.components.iter().map(|c| c.state.width()).collect();
        Scratch {
            x: vec![0.0; widths.iter().copied().max().unwrap_or(0)],
            widths,
            bufs: self.components.iter().map(|c| c.state.buffer()).collect(),
            dists: self
                .components
                .iter()
                .map(|c| vec![0.0; c.classifier.classes()])
                .collect(),
        }
    }

    /// The longest temporal window of the model's representations.
    pub fn window(&self) -> u8 {
        self.components
            .iter()
            .map(|c| c.state.window)
            .max()
            .unwrap_or(0)
    }

    /// The predicted action of a unit and its confidence (0..=1). No allocation.
    pub fn predict(&self, history: &UnitHistory, s: &mut Scratch) -> (ActionQsr, f32) {
        let c = self.predict_class(
            |_, state, buf, out| encode_history(state, history, buf, out),
            s,
        );
        (self.actions.labels[c.0 as usize], c.1)
    }

    /// The predicted class index, with component `i`'s state encoded by
    /// `encode(i, state, buffer, out)`.
    pub fn predict_class(
        &self,
        mut encode: impl FnMut(usize, &StateSpec, &mut PerspectiveBuf, &mut [f32]),
        s: &mut Scratch,
    ) -> (u16, f32) {
        for (i, comp) in self.components.iter().enumerate() {
            let x = &mut s.x[..s.widths[i]];
            encode(i, &comp.state, &mut s.bufs[i], x);
            comp.classifier.distribution(x, &mut s.dists[i]);
        }
        let mut best = (0u16, f32::NEG_INFINITY);
        for (c, &comp) in self.class_component.iter().enumerate() {
            let p = s.dists[comp as usize][c] as f32;
            if p > best.1 {
                best = (c as u16, p);
            }
        }
        best
    }

    /// Writes the model as pretty JSON.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let io = |e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let bytes = serde_json::to_vec(self).map_err(|e| ModelError::Corrupt {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        std::fs::write(path, bytes).map_err(io)
    }

    /// Reads a model, checking its format, version and consistency.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let bytes = std::fs::read(path).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let corrupt = |m: String| ModelError::Corrupt {
            path: path.to_path_buf(),
            message: m,
        };
        let v: serde_json::Value =
            serde_json::from_slice(&bytes).map_err(|e| corrupt(e.to_string()))?;
        if v.get("format").and_then(|f| f.as_str()) != Some(MODEL_FORMAT) {
            return Err(corrupt(format!("no \"format\": \"{MODEL_FORMAT}\" field")));
        }
        match v.get("version").and_then(|x| x.as_u64()) {
            Some(n) if n == MODEL_VERSION as u64 => {}
            Some(n) => {
                return Err(ModelError::Version {
                    path: path.to_path_buf(),
                    found: n,
                });
            }
            None => return Err(corrupt("no \"version\" field".into())),
        }
        let m: BehaviourModel = serde_json::from_value(v).map_err(|e| corrupt(e.to_string()))?;
        m.check().map_err(|message| ModelError::Invalid {
            path: path.to_path_buf(),
            message,
        })?;
        Ok(m)
    }

    /// Checks that the parts fit together (so prediction cannot index out of bounds).
    pub fn check(&self) -> Result<(), String> {
        let k = self.actions.labels.len();
        self.actions.spec.validate()?;
        if self.class_component.len() != k {
            return Err(format!(
                "{} class components for {k} action classes",
                self.class_component.len()
            ));
        }
        for (i, c) in self.components.iter().enumerate() {
            c.state
                .validate()
                .map_err(|e| format!("component {i}: {e}"))?;
            if c.classifier.classes() != k {
                return Err(format!(
                    "component {i}: classifier has {} classes, the model {k}",
                    c.classifier.classes()
                ));
            }
            let cards: Vec<usize> = c.state.features().iter().map(|f| f.card as usize).collect();
            c.classifier
                .check(k, &cards)
                .map_err(|e| format!("component {i}: {e}"))?;
        }
        if let Some(&bad) = self
            .class_component
            .iter()
            .find(|&&c| c as usize >= self.components.len())
        {
            return Err(format!("class component {bad} does not exist"));
        }
        Ok(())
    }
}

/// Encodes a unit's history with a representation through `buf` (no allocation once `buf`
/// has grown; [`StateSpec::buffer`] makes one that has).
pub fn encode_history(
    state: &StateSpec,
    h: &UnitHistory,
    buf: &mut PerspectiveBuf,
    out: &mut [f32],
) {
    let views: [&UnitView; MAX_WINDOW + 1] = std::array::from_fn(|i| h.get(i));
    state.encode_with(&views[..=state.window as usize], buf, out);
}

/// Builds the combined model from a search: one component per distinct representation
/// chosen for some class (classes no candidate predicted better than chance go to the best
/// overall), fitted on `rows`; and its cross-validated scores with the search's folds.
pub fn build_model(
    data: &Observed,
    res: &SearchResult,
    rows: &[u32],
    iterations: usize,
) -> Result<BehaviourModel, String> {
    let best = res
        .best
        .as_ref()
        .ok_or("the search evaluated no candidate")?;
    let vocab = &res.vocab;
    let mut cands: Vec<super::search::Candidate> = vec![best.candidate.clone()];
    let mut class_component = Vec::with_capacity(vocab.len());
    for (k, slot) in res.best_per_class.iter().enumerate() {
        let c = match slot {
            Some(e) if e.class_mcc[k] > 0.0 => &e.candidate,
            _ => &best.candidate,
        };
        let i = match cands.iter().position(|x| x == c) {
            Some(i) => i,
            None => {
                cands.push(c.clone());
                cands.len() - 1
            }
        };
        class_component.push(i as u16);
    }
    // Drop candidates no class uses (the best overall may answer none).
    let used: Vec<usize> = (0..cands.len())
        .filter(|i| class_component.contains(&(*i as u16)))
        .collect();
    let cands: Vec<_> = used.iter().map(|&i| cands[i].clone()).collect();
    let class_component: Vec<u16> = class_component
        .iter()
        .map(|&c| used.iter().position(|&u| u == c as usize).unwrap_or(0) as u16)
        .collect();
    let tables: Vec<_> = cands
        .iter()
        .map(|c| data.table(&c.state, vocab, rows))
        .collect();

    // Cross-validate the combined model (stratified folds by episode, the search's seed).
    let names = vocab.names();
    let datasets: Vec<_> = tables
        .iter()
        .map(|t| t.to_dataset(names.clone()))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let folds = Folds::new(&tables[0], names.clone(), res.folds, res.seed);
    let mut conf = Confusion::new(vocab.len());
    for (test, train) in folds.test.iter().zip(&folds.train) {
        let comps: Vec<Component> = cands
            .iter()
            .zip(&datasets)
            .map(|(c, d)| {
                Ok(Component {
                    state: c.state.clone(),
                    learner: c.learner.clone(),
                    classifier: c.learner.fit(d, train).map_err(|e| e.to_string())?,
                    classes: Vec::new(),
                })
            })
            .collect::<Result<_, String>>()?;
        let m = assemble(vocab, comps, class_component.clone(), empty_provenance(res));
        let mut s = m.scratch();
        for &r in test {
            let r = r as usize;
            if tables[0].y[r] as usize >= vocab.len() {
                continue;
            }
            let (p, _) =
                m.predict_class(|i, _, _, out| out.copy_from_slice(tables[i].row(r)), &mut s);
            conf.add(tables[0].y[r] as usize, p as usize, 1.0);
        }
    }
    let all: Vec<u32> = (0..rows.len() as u32).collect();
    let comps: Vec<Component> = cands
        .iter()
        .zip(&datasets)
        .map(|(c, d)| {
            Ok(Component {
                state: c.state.clone(),
                learner: c.learner.clone(),
                classifier: c.learner.fit(d, &all).map_err(|e| e.to_string())?,
                classes: Vec::new(),
            })
        })
        .collect::<Result<_, String>>()?;
    let mut prov = empty_provenance(res);
    prov.traces = data.sources.clone();
    prov.episodes = data.episodes;
    prov.iterations = iterations;
    prov.cv_accuracy = conf.accuracy();
    prov.cv_r_k = conf.r_k();
    prov.per_class = vocab
        .labels
        .iter()
        .enumerate()
        .map(|(c, l)| ClassScore {
            label: vocab.spec.short_name(l),
            support: conf.true_count(c) as u64,
            precision: conf.precision(c),
            recall: conf.recall(c),
            mcc: conf.mcc(c),
        })
        .collect();
    let m = assemble(vocab, comps, class_component, prov);
    m.check()?;
    Ok(m)
}

fn empty_provenance(res: &SearchResult) -> Provenance {
    Provenance {
        traces: Vec::new(),
        episodes: 0,
        learner: res.learner.clone(),
        representation: res.kind,
        seed: res.seed,
        iterations: res.iterations_done,
        folds: res.folds,
        search_rows: res.rows,
        max_rows: res.max_rows,
        penalty: res.penalty,
        search_seconds: res.seconds,
        first_r_k: res.first.as_ref().map_or(0.0, |e| e.r_k),
        best_r_k: res.best.as_ref().map_or(0.0, |e| e.r_k),
        best_accuracy: res.best.as_ref().map_or(0.0, |e| e.accuracy),
        cv_accuracy: 0.0,
        cv_r_k: 0.0,
        per_class: Vec::new(),
    }
}

fn assemble(
    vocab: &Vocab,
    mut comps: Vec<Component>,
    class_component: Vec<u16>,
    provenance: Provenance,
) -> BehaviourModel {
    for (c, &i) in class_component.iter().enumerate() {
        comps[i as usize].classes.push(c as u16);
    }
    BehaviourModel {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        qsrmicro: env!("CARGO_PKG_VERSION").into(),
        actions: vocab.clone(),
        components: comps,
        class_component,
        provenance,
    }
}
