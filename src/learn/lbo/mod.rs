//! Learning by observation, end to end: action labels from traces, data sets of QSR or
//! metric features, the representation search (the thesis's Algorithm 1) and behaviour
//! models (`models/*.json`) with their prediction and their rules in words.
//!
//! Traces → [`Observed`] (raw per-unit views, read once) → [`Observed::table`] under a
//! [`StateSpec`] and a fixed [`Vocab`] of action QSRs → [`search()`] over representations,
//! hyper-parameters and temporal windows, scored by cross-validation by episode →
//! [`build_model`] → [`BehaviourModel`] (saved, loaded, [`BehaviourModel::predict`]).
//!
//! Nothing here is a second copy of the library: states are `qsr::Perspective` under a
//! `qsr::Config` (the search samples and perturbs the config), the learners are `learn::c45`
//! (J48 parity), `learn::naive_bayes` and `learn::knn`, folds and scores `learn::cv` and
//! `learn::metrics`. See `docs/guide/architecture.md` and `docs/experiments/`.

pub mod arff_export;
pub mod classifiers;
pub mod compare;
pub mod explain;
pub mod features;
pub mod files;
pub mod labels;
pub mod model;
pub mod observed;
pub mod search;
pub mod search_cv;
pub mod search_shard;
pub mod toy_world;
pub mod train;

pub use classifiers::{FittedLearner, LearnerParams};
pub use features::{ReprKind, StateSpec, UnitView};
pub use labels::{ActionKind, ActionQsr, ActionSpec, RawAction};
pub use model::{BehaviourModel, ModelError, Scratch, UnitHistory, build_model};
pub use observed::{LabelSource, Observed, Table, Vocab};
pub use search::{SearchConfig, SearchResult, search};

#[cfg(test)]
mod pipeline_tests;
