//! Behaviour models: the result of learning by observation, as a versioned JSON file
//! (`models/NAME.json`) — the representations, the classifiers, the label vocabulary and
//! where it all came from — and the allocation-free prediction the `learned` agent calls.
//!
//! A model has one component per distinct representation chosen by the search: every
//! action class is answered by the component whose representation predicted that class
//! best (one-vs-rest). At prediction each component reads the unit's state through its own
//! representation and gives its distribution; a class's confidence is its own component's
//! probability, and the most confident class wins ([`Combination::PerClass`], the thesis's).
//! [`build_model`] also cross-validates, on the same folds and fitted components, the best
//! single representation alone and the mean of the components' distributions
//! ([`Combination::Mean`]), and keeps whichever has the highest R_K (recorded in the
//! provenance): the per-action search stays, the combination is decided by measurement.

use super::classifiers::{FittedLearner, LearnerParams};
use super::features::{MAX_WINDOW, ReprKind, StateSpec, UnitView};
use super::files::read_maybe_gz;
use super::labels::ActionQsr;
use super::observed::{Observed, TraceProvenance, Vocab};
use super::search::SearchResult;
use super::search_cv::Folds;
use crate::game::Region;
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
    pub classifier: FittedLearner,
    /// The action classes this component answers.
    pub classes: Vec<u16>,
}

/// How the components' class distributions become one prediction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combination {
    /// Class c's confidence is its own component's probability of c; the most confident
    /// class wins (the thesis's "most confident wins"). With one component this is plain
    /// multi-class prediction.
    #[default]
    PerClass,
    /// The mean of all components' distributions; its most probable class wins (soft
    /// voting of the chosen representations: no comparison of differently calibrated leaf
    /// estimates of different trees for different classes).
    Mean,
}

impl Combination {
    /// The name model files and agent specs use.
    pub fn name(self) -> &'static str {
        match self {
            Combination::PerClass => "per_class",
            Combination::Mean => "mean",
        }
    }
}

impl std::str::FromStr for Combination {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "per_class" => Ok(Combination::PerClass),
            "mean" => Ok(Combination::Mean),
            _ => Err(format!("combination = `{s}`: expected per_class or mean")),
        }
    }
}

/// Cross-validated R_K of one way of combining (measured by [`build_model`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CombinationScore {
    /// `per_class`, `single` (the best overall representation alone), `mean`.
    pub name: String,
    pub accuracy: f64,
    pub r_k: f64,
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
    /// Cross-validated scores of the candidate combinations (same folds, same fitted
    /// components); the model keeps the best. Empty in files written before it existed.
    #[serde(default)]
    pub combinations: Vec<CombinationScore>,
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
    /// How the components combine (files written before it existed: per class).
    #[serde(default)]
    pub combination: Combination,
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

    /// The views newest first, as [`StateSpec::encode_on`] reads a window of them.
    pub fn views(&self) -> [&UnitView; MAX_WINDOW + 1] {
        std::array::from_fn(|i| self.get(i))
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
    /// Per component, the regions its state is computed against: the spec's own until
    /// [`BehaviourModel::bind_map`] binds the live map's.
    regions: Vec<Vec<Region>>,
}

impl BehaviourModel {
    /// [`crate::shard::config_hash`] of what the model plays (its labels, components and
    /// how they combine), not of its provenance: that names paths and times, which differ
    /// between the shards' machines.
    pub fn played_hash(&self) -> String {
        crate::shard::config_hash(&serde_json::json!([
            self.actions,
            self.components,
            self.class_component,
            self.combination,
        ]))
    }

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
            regions: self
                .components
                .iter()
                .map(|c| c.state.regions.clone())
                .collect(),
        }
    }

    /// Binds `s` to the named regions of the map about to be played
    /// ([`StateSpec::bind_regions`]): once per episode, before the first prediction. On the
    /// training map nothing changes.
    pub fn bind_map(&self, live: &[Region], s: &mut Scratch) {
        for (r, c) in s.regions.iter_mut().zip(&self.components) {
            *r = c.state.bind_regions(live);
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
        self.predict_as(history, s, self.combination)
    }

    /// [`BehaviourModel::predict`] with the components combined by `combination` instead
    /// of the model's own (the same components and class → component map).
    pub fn predict_as(
        &self,
        history: &UnitHistory,
        s: &mut Scratch,
        combination: Combination,
    ) -> (ActionQsr, f32) {
        let views = history.views();
        let regions = std::mem::take(&mut s.regions);
        let c = self.predict_class_as(
            |i, state, buf, out| {
                state.encode_on(&views[..=state.window as usize], &regions[i], buf, out)
            },
            s,
            combination,
        );
        s.regions = regions;
        (self.actions.labels[c.0 as usize], c.1)
    }

    /// The predicted class index, with component `i`'s state encoded by
    /// `encode(i, state, buffer, out)`.
    pub fn predict_class(
        &self,
        encode: impl FnMut(usize, &StateSpec, &mut PerspectiveBuf, &mut [f32]),
        s: &mut Scratch,
    ) -> (u16, f32) {
        self.predict_class_as(encode, s, self.combination)
    }

    fn predict_class_as(
        &self,
        mut encode: impl FnMut(usize, &StateSpec, &mut PerspectiveBuf, &mut [f32]),
        s: &mut Scratch,
        combination: Combination,
    ) -> (u16, f32) {
        for (i, comp) in self.components.iter().enumerate() {
            let x = &mut s.x[..s.widths[i]];
            encode(i, &comp.state, &mut s.bufs[i], x);
            comp.classifier.distribution(x, &mut s.dists[i]);
        }
        combine(combination, &self.class_component, &s.dists)
    }

    /// Refits every component's classifier (same representation, learner and
    /// hyper-parameters, same class → component map and combination) on samples `rows`
    /// of `data`; labels outside the model's vocabulary are skipped. What `build_model`
    /// does after its cross-validation and what a DAgger iteration does on the aggregated
    /// data. The provenance keeps its search figures and names the new data.
    pub fn refit_on(&self, data: &Observed, rows: &[u32]) -> Result<BehaviourModel, String> {
        let names = self.actions.names();
        let datasets: Vec<crate::learn::Dataset> = self
            .components
            .iter()
            .map(|c| {
                data.table(&c.state, &self.actions, rows)
                    .to_dataset(names.clone())
                    .map_err(|e| e.to_string())
            })
            .collect::<Result<_, _>>()?;
        let parts: Vec<(StateSpec, LearnerParams)> = self
            .components
            .iter()
            .map(|c| (c.state.clone(), c.learner.clone()))
            .collect();
        let all: Vec<u32> = (0..rows.len() as u32).collect();
        let comps = fit_components(&parts, &datasets, &all)?;
        let mut prov = self.provenance.clone();
        prov.traces = data.sources.clone();
        prov.episodes = data.episodes;
        let m = assemble(
            &self.actions,
            comps,
            self.class_component.clone(),
            self.combination,
            prov,
        );
        m.check()?;
        Ok(m)
    }

    /// Writes the model as JSON (gzip-compressed when the name ends in `.gz`), whole,
    /// through a temporary file and a rename.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let io = |e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let bytes = serde_json::to_vec(self).map_err(|e| ModelError::Corrupt {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        // Gzip-compressed for `NAME.json.gz`, as `load` reads it.
        super::files::write_atomic(path, &bytes).map_err(io)
    }

    /// Reads a model (`.json`, or gzip-compressed `.json.gz`), checking its format, version
    /// and consistency.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let corrupt = |m: String| ModelError::Corrupt {
            path: path.to_path_buf(),
            message: m,
        };
        // `NAME.json.gz`: the shipped models (the JSON of a large per-class model
        // compresses about tenfold).
        let bytes = read_maybe_gz(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => corrupt(format!("not a gzip file ({e})")),
            _ => ModelError::Io {
                path: path.to_path_buf(),
                source: e,
            },
        })?;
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

/// Builds the combined model from a search: one component per distinct representation
/// chosen for some class (classes no candidate predicted better than chance go to the best
/// overall), fitted on `rows`; the combination (per class, the best representation alone,
/// or the mean) with the best cross-validated R_K on the search's folds, and its scores.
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
    // The best overall representation stays a component while the combinations are
    // measured (`single` needs it), even if no class chose it.
    let best_index = 0usize;
    let tables: Vec<_> = cands
        .iter()
        .map(|c| data.table(&c.state, vocab, rows))
        .collect();
    let parts: Vec<(StateSpec, LearnerParams)> = cands
        .iter()
        .map(|c| (c.state.clone(), c.learner.clone()))
        .collect();

    // Cross-validate the combinations (stratified folds by episode, the search's seed) on
    // the same fitted components of each fold.
    let names = vocab.names();
    let datasets: Vec<_> = tables
        .iter()
        .map(|t| t.to_dataset(names.clone()))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let folds = Folds::new(&tables[0], names.clone(), res.folds, res.seed);
    let single_map = vec![best_index as u16; vocab.len()];
    let rules: [(&str, Combination, &[u16]); 3] = [
        ("per_class", Combination::PerClass, &class_component),
        ("single", Combination::PerClass, &single_map),
        ("mean", Combination::Mean, &class_component),
    ];
    let mut confs: Vec<Confusion> = rules.iter().map(|_| Confusion::new(vocab.len())).collect();
    let mut dists: Vec<Vec<f64>> = cands.iter().map(|_| vec![0.0; vocab.len()]).collect();
    for (test, train) in folds.test.iter().zip(&folds.train) {
        let comps = fit_components(&parts, &datasets, train)?;
        for &r in test {
            let r = r as usize;
            let y = tables[0].y[r] as usize;
            if y >= vocab.len() {
                continue;
            }
            for (i, c) in comps.iter().enumerate() {
                c.classifier.distribution(tables[i].row(r), &mut dists[i]);
            }
            for ((_, comb, map), conf) in rules.iter().zip(&mut confs) {
                let (p, _) = combine(*comb, map, &dists);
                conf.add(y, p as usize, 1.0);
            }
        }
    }
    let scores: Vec<CombinationScore> = rules
        .iter()
        .zip(&confs)
        .map(|((name, _, _), c)| CombinationScore {
            name: name.to_string(),
            accuracy: c.accuracy(),
            r_k: c.r_k(),
        })
        .collect();
    // The best by R_K; ties keep the earlier (the thesis's per-class first).
    let mut pick = 0;
    for (i, sc) in scores.iter().enumerate() {
        if sc.r_k > scores[pick].r_k + 1e-12 {
            pick = i;
        }
    }
    let (_, combination, map) = rules[pick];
    let map = map.to_vec();
    let conf = &confs[pick];

    // Keep the components the chosen combination reads.
    let used: Vec<usize> = (0..cands.len())
        .filter(|i| combination == Combination::Mean || map.contains(&(*i as u16)))
        .collect();
    let class_component: Vec<u16> = map
        .iter()
        .map(|&c| used.iter().position(|&u| u == c as usize).unwrap_or(0) as u16)
        .collect();
    let parts: Vec<_> = used.iter().map(|&i| parts[i].clone()).collect();
    let datasets: Vec<_> = used.iter().map(|&i| datasets[i].clone()).collect();
    let all: Vec<u32> = (0..rows.len() as u32).collect();
    let comps = fit_components(&parts, &datasets, &all)?;
    let mut prov = empty_provenance(res);
    prov.traces = data.sources.clone();
    prov.episodes = data.episodes;
    prov.iterations = iterations;
    prov.cv_accuracy = conf.accuracy();
    prov.cv_r_k = conf.r_k();
    prov.combinations = scores;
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
    let m = assemble(vocab, comps, class_component, combination, prov);
    m.check()?;
    Ok(m)
}

/// The predicted class and its confidence from the components' distributions `dists`.
fn combine(combination: Combination, class_component: &[u16], dists: &[Vec<f64>]) -> (u16, f32) {
    let mut best = (0u16, f32::NEG_INFINITY);
    match combination {
        Combination::PerClass => {
            for (c, &comp) in class_component.iter().enumerate() {
                let p = dists[comp as usize][c] as f32;
                if p > best.1 {
                    best = (c as u16, p);
                }
            }
        }
        Combination::Mean => {
            let n = dists.len().max(1) as f64;
            for c in 0..class_component.len() {
                let p = (dists.iter().map(|d| d[c]).sum::<f64>() / n) as f32;
                if p > best.1 {
                    best = (c as u16, p);
                }
            }
        }
    }
    best
}

/// Fits one classifier per (representation, learner) on rows `train` of its data set.
fn fit_components(
    parts: &[(StateSpec, LearnerParams)],
    datasets: &[crate::learn::Dataset],
    train: &[u32],
) -> Result<Vec<Component>, String> {
    parts
        .iter()
        .zip(datasets)
        .map(|((state, learner), d)| {
            Ok(Component {
                state: state.clone(),
                learner: learner.clone(),
                classifier: learner.fit(d, train).map_err(|e| e.to_string())?,
                classes: Vec::new(),
            })
        })
        .collect()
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
        combinations: Vec::new(),
    }
}

fn assemble(
    vocab: &Vocab,
    mut comps: Vec<Component>,
    class_component: Vec<u16>,
    combination: Combination,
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
        combination,
        provenance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_class_reads_each_class_from_its_component_and_mean_averages() {
        // Component 0 answers class 0, component 1 classes 1 and 2.
        let map = [0u16, 1, 1];
        let dists = vec![vec![0.5, 0.1, 0.4], vec![0.2, 0.45, 0.35]];
        // Per class: 0.5 (c0 from comp 0) vs 0.45 (c1 from comp 1) vs 0.35.
        assert_eq!(combine(Combination::PerClass, &map, &dists), (0, 0.5));
        // Mean: c0 0.35, c1 0.275, c2 0.375.
        let (c, p) = combine(Combination::Mean, &map, &dists);
        assert_eq!(c, 2);
        assert!((p - 0.375).abs() < 1e-6);
        // One component answering everything is plain multi-class prediction.
        assert_eq!(combine(Combination::PerClass, &[1, 1, 1], &dists).0, 1);
    }
}
