//! The `oracle` agent: the expert decides, its command becomes the action QSR a model
//! would be trained to predict (the same [`CommandLabeller`] and [`ActionSpec`] as the
//! labels), and that QSR is realised through the same [`Realiser`] as the `learned` agent.
//! It is a perfect model under the label definition: its score against the expert's is
//! what the QSR → command step loses; the learned agent's score against it is what the
//! model loses.
//!
//! Spec: `oracle[?OPTIONS]` (action spec: 8 sectors, move rings 96×2, attack rings 64×2,
//! 3 health bins — the shipped models' labels) or `oracle:MODEL[?OPTIONS]` (the model
//! file's action spec); OPTIONS are the learned agent's realisation options, and
//! `sectors=N` sets the labels' star sectors (2..=16).

use super::expert::Expert;
use super::{Agent, EpisodeInfo};
use crate::act::{RealiseStats, Realiser};
use crate::game::{Command, Decision, Observation};
use crate::learn::lbo::labels::CommandLabeller;
use crate::learn::lbo::{ActionSpec, BehaviourModel};
use std::path::Path;
use std::sync::Arc;

/// One realised decision, kept when logging is on (tests check the round trip).
#[derive(Clone, Debug, PartialEq)]
pub struct OracleDecision {
    pub frame: u32,
    pub want: crate::learn::lbo::ActionQsr,
    pub command: Command,
    /// The CN distance the realisation reported between `command` and `want`.
    pub distance: u32,
}

/// The expert, seen through the action QSRs.
pub struct Oracle {
    name: String,
    expert: Expert,
    spec: ActionSpec,
    labeller: CommandLabeller,
    realiser: Realiser,
    expert_commands: Vec<Command>,
    log: Option<Vec<OracleDecision>>,
    /// The model whose action spec it uses (`oracle:MODEL`), held so that it stays loaded
    /// while the agent lives (`learned::load_model` keeps only models some agent holds).
    _model: Option<Arc<BehaviourModel>>,
}

/// The action spec of `oracle` without a model: the shipped models' labels.
pub fn default_spec() -> ActionSpec {
    ActionSpec {
        health_bins: 3,
        ..ActionSpec::default()
    }
}

impl Oracle {
    pub fn new(name: impl Into<String>, spec: ActionSpec) -> Self {
        Oracle {
            name: name.into(),
            expert: Expert::new(),
            realiser: Realiser::new(&spec),
            spec,
            labeller: CommandLabeller::new(),
            expert_commands: Vec::with_capacity(16),
            log: None,
            _model: None,
        }
    }

    /// Keeps every realised decision (for tests; grows with the episode).
    pub fn with_log(mut self) -> Self {
        self.log = Some(Vec::new());
        self
    }

    pub fn log(&self) -> &[OracleDecision] {
        self.log.as_deref().unwrap_or(&[])
    }

    pub fn realiser_mut(&mut self) -> &mut Realiser {
        &mut self.realiser
    }

    pub fn stats(&self) -> RealiseStats {
        self.realiser.stats()
    }
}

impl Agent for Oracle {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.expert.start_episode(info);
        self.realiser.start_episode(info.seed);
        self.labeller.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.realiser.clear_decisions();
        self.expert_commands.clear();
        self.expert.act(obs, &mut self.expert_commands);
        let map = &*obs.map;
        for me in obs.own.iter().filter(|u| u.hp > 0) {
            let Some(raw) = self.labeller.label(map, obs, me, &self.expert_commands) else {
                continue;
            };
            let want = self.spec.qsr(&raw);
            let before = out.len();
            let d = self.realiser.realise(obs, me, &want, out);
            if let (Some(log), Some(distance)) = (self.log.as_mut(), d)
                && out.len() > before
            {
                log.push(OracleDecision {
                    frame: obs.frame,
                    want,
                    command: out[out.len() - 1],
                    distance,
                });
            }
        }
        self.realiser.end_frame(obs.frame);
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

/// What follows `oracle` in an agent spec (`""`, `"?OPTIONS"`, `"MODEL?OPTIONS"`), or
/// `None` when the spec is not an oracle's.
pub fn spec_rest(spec: &str) -> Option<&str> {
    if spec == "oracle" || spec.starts_with("oracle?") {
        Some(&spec["oracle".len()..])
    } else {
        spec.strip_prefix("oracle:")
    }
}

/// Makes the agent of spec `oracle[:MODEL][?OPTIONS]` (`rest` from [`spec_rest`]).
pub fn from_spec(spec: &str, rest: &str) -> Result<Oracle, String> {
    let (path, query) = rest.split_once('?').unwrap_or((rest, ""));
    let model = if path.is_empty() {
        if spec.starts_with("oracle:") {
            return Err("expected oracle:PATH to a model file (or plain `oracle`)".into());
        }
        None
    } else {
        Some(super::learned::load_model(Path::new(path))?)
    };
    let mut actions = match &model {
        Some(m) => m.actions.spec.clone(),
        None => default_spec(),
    };
    // `sectors=N`: the labels' star sectors, to measure what a finer action vocabulary
    // would express; the other options are the realisation's.
    let rest = super::learned::own_options(query, |k, v| match k {
        "sectors" => {
            actions.sectors = v
                .parse()
                .map_err(|_| format!("sectors = `{v}`: expected a number of star sectors"))?;
            actions.validate()?;
            Ok(true)
        }
        _ => Ok(false),
    })?;
    let mut o = Oracle::new(spec, actions);
    o._model = model;
    super::learned::set_options(o.realiser_mut(), &rest, &["sectors=N"])?;
    Ok(o)
}
