//! An RL policy file (`models/NAME-rl.json.gz`): the state representation it reads, how
//! that state becomes feature rows, the action vocabulary it chooses from (a behaviour
//! model's, so it acts in the learned bot's space), its action values, and where it came
//! from. Versioned JSON, gzip-compressed when the name ends in `.gz`.

use crate::learn::lbo::files::{read_maybe_gz, write_atomic};
use crate::learn::lbo::{StateSpec, Vocab};
use crate::learn::rl::{QFunction, StateCoding};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` field of every RL policy file.
pub const POLICY_FORMAT: &str = "qsrmicro-rl";
/// The policy version this build writes and reads.
pub const POLICY_VERSION: u32 = 1;

/// The three learners of the thesis's chapter 7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algo {
    /// SARSA(λ) on the metric state, tile-coded.
    RlMetric,
    /// SARSA(λ) on the QSR state of the given model's representation.
    RlQsr,
    /// RL-QSR whose action selection is EXPERT-LbO: the learned model's action with
    /// probability φ (perturbed with probability ρ), softmax otherwise.
    RlQsrExpert,
}

impl Algo {
    pub fn name(self) -> &'static str {
        match self {
            Algo::RlMetric => "rl-metric",
            Algo::RlQsr => "rl-qsr",
            Algo::RlQsrExpert => "rl-qsr-expert",
        }
    }
}

/// Where a policy came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolicyProvenance {
    /// The map trained on.
    pub map: String,
    /// The behaviour model whose representation, vocabulary (and, for EXPERT-LbO, advice)
    /// it used.
    pub model: String,
    pub seed: u64,
    /// Training episodes played.
    pub episodes: u32,
    /// The training parameters, as the command line takes them.
    pub parameters: Vec<(String, String)>,
}

/// A learned action-value policy.
#[derive(Clone, Debug, PartialEq)]
pub struct RlPolicy {
    pub algo: Algo,
    /// The representation the values are read through.
    pub state: StateSpec,
    pub coding: StateCoding,
    /// The actions: the values' second index is a label's index.
    pub actions: Vocab,
    /// A decision is made every this many frames and held between them.
    pub decide_every: u32,
    /// The behaviour model whose predicted action is part of the state (RL-QSR-EXPERT):
    /// a feature "the model says a" lets the values keep the model's choice wherever
    /// nothing better was learned. Loaded by this path when the policy plays.
    pub advisor: Option<PathBuf>,
    /// The margin (reward units) by which another action's value must beat the advisor's
    /// action's for the policy to choose it.
    pub advice_margin: f32,
    pub q: QFunction,
    pub provenance: PolicyProvenance,
}

/// The file's shape: the weights as (index, f32 bits) of the non-zero ones.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolicyFile {
    format: String,
    version: u32,
    qsrmicro: String,
    algo: Algo,
    state: StateSpec,
    coding: StateCoding,
    actions: Vocab,
    decide_every: u32,
    #[serde(default)]
    advisor: Option<PathBuf>,
    #[serde(default)]
    advice_margin: f32,
    /// log2 of the number of feature rows.
    bits: u8,
    /// Non-zero weights: `[row × actions + action, f32 bits]`, by index.
    weights: Vec<[u32; 2]>,
    provenance: PolicyProvenance,
}

/// Errors reading or writing a policy; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a qsrmicro RL policy: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
}

impl RlPolicy {
    /// Checks that the parts fit together (the error names the part).
    pub fn check(&self) -> Result<(), String> {
        self.state.validate()?;
        self.coding.validate(self.state.width())?;
        if self.q.actions() != self.actions.labels.len() {
            return Err(format!(
                "{} action values per row for {} actions",
                self.q.actions(),
                self.actions.labels.len()
            ));
        }
        if self.actions.labels.is_empty() {
            return Err("no actions".into());
        }
        if !self.actions.labels.windows(2).all(|w| w[0] < w[1]) {
            return Err("actions.labels are not sorted and distinct".into());
        }
        if !self.advice_margin.is_finite() {
            return Err(format!(
                "advice_margin = {}: not a number",
                self.advice_margin
            ));
        }
        if self.decide_every == 0 {
            return Err("decide_every = 0: must be at least 1 frame".into());
        }
        Ok(())
    }

    /// Writes the policy (through a temporary file and a rename, so a reader never sees
    /// half a file).
    pub fn save(&self, path: &Path) -> Result<(), PolicyError> {
        let io = |e| PolicyError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let weights = self
            .q
            .weights()
            .iter()
            .enumerate()
            .filter(|(_, w)| **w != 0.0)
            .map(|(i, w)| [i as u32, w.to_bits()])
            .collect();
        let file = PolicyFile {
            format: POLICY_FORMAT.into(),
            version: POLICY_VERSION,
            qsrmicro: env!("CARGO_PKG_VERSION").into(),
            algo: self.algo,
            state: self.state.clone(),
            coding: self.coding.clone(),
            actions: self.actions.clone(),
            decide_every: self.decide_every,
            advisor: self.advisor.clone(),
            advice_margin: self.advice_margin,
            bits: self.q.bits(),
            weights,
            provenance: self.provenance.clone(),
        };
        let json = serde_json::to_vec(&file).map_err(|e| PolicyError::Corrupt {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        write_atomic(path, &json).map_err(io)
    }

    /// Reads a policy, checking its format, version and consistency.
    pub fn load(path: &Path) -> Result<Self, PolicyError> {
        let corrupt = |m: String| PolicyError::Corrupt {
            path: path.to_path_buf(),
            message: m,
        };
        let bytes = read_maybe_gz(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => corrupt(format!("not a gzip file ({e})")),
            _ => PolicyError::Io {
                path: path.to_path_buf(),
                source: e,
            },
        })?;
        let v: serde_json::Value =
            serde_json::from_slice(&bytes).map_err(|e| corrupt(e.to_string()))?;
        if v.get("format").and_then(|f| f.as_str()) != Some(POLICY_FORMAT) {
            return Err(corrupt(format!("no \"format\": \"{POLICY_FORMAT}\" field")));
        }
        match v.get("version").and_then(|x| x.as_u64()) {
            Some(n) if n == POLICY_VERSION as u64 => {}
            other => {
                return Err(corrupt(format!(
                    "policy version {other:?}, this qsrmicro reads version {POLICY_VERSION}"
                )));
            }
        }
        let f: PolicyFile = serde_path_to_error::deserialize(v)
            .map_err(|e| corrupt(format!("field `{}`: {}", e.path(), e.inner())))?;
        let actions = f.actions.labels.len();
        if f.bits > 24 {
            return Err(corrupt(format!("bits = {}: at most 24", f.bits)));
        }
        let mut w = vec![0.0f32; actions << f.bits];
        for (k, &[i, bits]) in f.weights.iter().enumerate() {
            let slot = w.get_mut(i as usize).ok_or_else(|| {
                corrupt(format!(
                    "weights[{k}]: index {i} outside {actions} actions × 2^{} rows",
                    f.bits
                ))
            })?;
            *slot = f32::from_bits(bits);
        }
        let q = QFunction::from_weights(actions, f.bits, w)
            .ok_or_else(|| corrupt("weights do not fit bits and actions".into()))?;
        let p = RlPolicy {
            algo: f.algo,
            state: f.state,
            coding: f.coding,
            actions: f.actions,
            decide_every: f.decide_every,
            advisor: f.advisor,
            advice_margin: f.advice_margin,
            q,
            provenance: f.provenance,
        };
        p.check().map_err(corrupt)?;
        Ok(p)
    }
}
