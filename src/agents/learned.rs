//! The `learned:PATH` agent: a behaviour model learned by observation plays.
//!
//! Per own unit per frame: the unit's view ([`UnitView`], kept for the model's temporal
//! window in a per-unit [`UnitHistory`]), the policy's predicted action QSR, and the
//! command that realises it — a Monte-Carlo point for a move ([`MoveSampler`]), the
//! best-matching visible enemy for an attack ([`TargetMatcher`]), a stop for idle. A
//! unit whose current order already has the predicted QSRs keeps it (no command), as the
//! expert's labels are read from the order being carried out. Buffers are reused: no
//! allocation in the frame loop once the first frames have sized them.
//!
//! Spec: `learned:PATH[?select=closest|furthest|max_x|…&n=CANDIDATES&guard=0|1&commit=0|1&hold=FRAMES&path=0|1&raw=1&combination=per_class|mean]`
//! (the realisation options of [`crate::act::realise`]; `raw=1`: none of the guards;
//! `combination`: how the model's components combine, instead of the model's own).

use super::shared::FileCache;
use super::{Agent, EpisodeInfo};
use crate::act::{RealiseOptions, RealiseStats, Realiser, Selection};
use crate::game::{Command, Decision, MapInfo, Observation, UnitId};
use crate::learn::lbo::model::Combination;
use crate::learn::lbo::{ActionQsr, ActionSpec, BehaviourModel, Scratch, UnitHistory, UnitView};
use std::path::Path;
use std::sync::Arc;

/// What the learned agent needs from a model: the action granularity and, for one unit's
/// recent views, a predicted action QSR with a confidence in 0..=1.
pub trait Policy: Send {
    fn actions(&self) -> &ActionSpec;
    fn predict(&mut self, history: &UnitHistory) -> (ActionQsr, f32);
    /// Called when an episode starts on `map`: a model binds its named regions to it.
    fn start_episode(&mut self, _map: &MapInfo) {}
}

/// A [`BehaviourModel`] as a policy (with its own prediction scratch space).
pub struct ModelPolicy {
    model: Arc<BehaviourModel>,
    scratch: Scratch,
    /// How the components combine: the model's own unless the spec says otherwise.
    combination: Combination,
}

impl ModelPolicy {
    pub fn new(model: Arc<BehaviourModel>) -> Self {
        let scratch = model.scratch();
        let combination = model.combination;
        ModelPolicy {
            model,
            scratch,
            combination,
        }
    }
}

impl Policy for ModelPolicy {
    fn actions(&self) -> &ActionSpec {
        &self.model.actions.spec
    }
    fn predict(&mut self, history: &UnitHistory) -> (ActionQsr, f32) {
        self.model
            .predict_as(history, &mut self.scratch, self.combination)
    }
    fn start_episode(&mut self, map: &MapInfo) {
        self.model.bind_map(&map.regions, &mut self.scratch);
    }
}

/// Counts of what the agent did, for reports (the realisation step's).
pub type LearnedStats = RealiseStats;

/// A learned agent driven by a [`Policy`].
pub struct Learned<P: Policy> {
    name: String,
    policy: P,
    realiser: Realiser,
    /// (unit, last frame seen, its recent views).
    units: Vec<(UnitId, u32, UnitHistory)>,
}

impl<P: Policy> Learned<P> {
    pub fn new(name: impl Into<String>, policy: P) -> Self {
        let spec = policy.actions().clone();
        Learned {
            name: name.into(),
            realiser: Realiser::new(&spec),
            policy,
            units: Vec::with_capacity(16),
        }
    }

    /// Sets the selection function of move points.
    pub fn with_selection(mut self, s: Selection) -> Self {
        self.realiser.sampler.selection = s;
        self
    }

    /// Sets the number of candidate points per move decision.
    pub fn with_candidates(mut self, n: usize) -> Self {
        self.realiser.sampler.candidates = n.max(1);
        self
    }

    /// Sets the realisation guards.
    pub fn with_options(mut self, o: RealiseOptions) -> Self {
        self.realiser.options = o;
        self
    }

    /// The realisation step (its options can be changed).
    pub fn realiser_mut(&mut self) -> &mut Realiser {
        &mut self.realiser
    }

    pub fn stats(&self) -> LearnedStats {
        self.realiser.stats()
    }
}

impl<P: Policy> Agent for Learned<P> {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.realiser.start_episode(info.seed);
        self.policy.start_episode(info.map);
        self.units.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.realiser.clear_decisions();
        for me in obs.own.iter().filter(|u| u.hp > 0) {
            let i = match self.units.iter().position(|u| u.0 == me.id) {
                Some(i) => i,
                None => {
                    self.units.push((me.id, obs.frame, UnitHistory::default()));
                    self.units.len() - 1
                }
            };
            let slot = &mut self.units[i];
            slot.1 = obs.frame;
            slot.2.push(UnitView::from_obs(obs, me));
            let (want, confidence) = self.policy.predict(&slot.2);
            self.realiser.realise(obs, me, &want, out);
            if let Some(d) = self.realiser.last_decision_mut() {
                d.confidence = confidence;
            }
        }
        let frame = obs.frame;
        self.units.retain(|u| u.1 == frame);
        self.realiser.end_frame(frame);
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.stats().counters()
    }

    fn set_explaining(&mut self, on: bool) {
        self.realiser.set_explaining(on);
    }

    fn decisions(&self) -> &[Decision] {
        self.realiser.decisions()
    }
}

/// Loads a model, or shares the one an agent already holds (same file version).
pub fn load_model(path: &Path) -> Result<Arc<BehaviourModel>, String> {
    static MODELS: FileCache<BehaviourModel> = FileCache::new();
    MODELS.load(path, |p| BehaviourModel::load(p).map_err(|e| e.to_string()))
}

/// Makes the agent of spec `learned:PATH[?select=S&n=N]` (`rest` is what follows `learned:`).
pub fn from_spec(spec: &str, rest: &str) -> Result<Learned<ModelPolicy>, String> {
    let (path, query) = rest.split_once('?').unwrap_or((rest, ""));
    if path.is_empty() {
        return Err("expected learned:PATH to a model file".into());
    }
    let model = load_model(Path::new(path))?;
    let mut policy = ModelPolicy::new(model);
    // `combination=` is the policy's; every other option is the realisation's.
    let rest = own_options(query, |k, v| match k {
        "combination" => {
            policy.combination = v.parse()?;
            Ok(true)
        }
        _ => Ok(false),
    })?;
    let mut agent = Learned::new(spec, policy);
    set_options(agent.realiser_mut(), &rest, &["combination=per_class|mean"])?;
    Ok(agent)
}

/// Applies the `k=v` options of an agent spec's `k=v&k=v` query that `own(k, v)` takes
/// (returns true for) — an agent's options that are not the realisation's, read before
/// the agent is made — and returns the others, for [`set_options`].
pub fn own_options(
    query: &str,
    mut own: impl FnMut(&str, &str) -> Result<bool, String>,
) -> Result<String, String> {
    let mut rest = Vec::new();
    for kv in query.split('&').filter(|s| !s.is_empty()) {
        let taken = match kv.split_once('=') {
            Some((k, v)) => own(k, v)?,
            None => false,
        };
        if !taken {
            rest.push(kv);
        }
    }
    Ok(rest.join("&"))
}

/// Applies the `k=v&k=v` realisation options of an agent spec; an unknown one is refused,
/// naming the realisation's keys and the agent's own (`also`, taken by [`own_options`]).
pub fn set_options(r: &mut Realiser, query: &str, also: &[&str]) -> Result<(), String> {
    for kv in query.split('&').filter(|s| !s.is_empty()) {
        let known = match kv.split_once('=') {
            Some((k, v)) => r.set_option(k, v)?,
            None => false,
        };
        if !known {
            let mut keys = crate::act::realise::REALISE_KEYS.to_string();
            for k in also {
                keys += ", ";
                keys += k;
            }
            return Err(format!("unknown option `{kv}` (known: {keys})"));
        }
    }
    Ok(())
}
