//! The `rl:PATH` agent: an action-value policy learned by SARSA(λ) plays — greedily, or
//! while it learns (the training runs of `crate::rl`, which this module knows nothing of).
//!
//! Per own unit: every `decide_every` frames the unit's state (the policy's representation
//! of its recent views, as feature rows) chooses an action label of the behaviour model's
//! vocabulary, held until the next decision and realised every frame by the same sampler
//! and matcher as the `learned` agent's. With an advisor model (RL-QSR-EXPERT), choosing
//! the advisor's action means following the advisor until the next decision: its action
//! of every frame is played, so a policy that always follows it plays as the model. A learning agent is paid the team's [`Reward`]
//! each frame, updates the shared values at each decision (SARSA(λ), one trace per unit),
//! and explores by softmax, ε-greedy or EXPERT-LbO: the learned model's action with
//! probability φ (its sector and ring perturbed by Gaussian noise with probability ρ),
//! softmax otherwise (Young 2015, chapter 7).
//!
//! Spec: `rl:PATH[?REALISE_OPTIONS]` (the options of [`crate::act::realise`]).

pub mod policy;
pub mod reward;

pub use policy::{Algo, POLICY_FORMAT, PolicyError, PolicyProvenance, RlPolicy};
pub use reward::{Reward, RewardMemo};

use super::shared::FileCache;
use super::{Agent, EpisodeInfo};
use crate::act::Realiser;
use crate::game::{Command, Observation, PlayerId, Region, UnitId, splitmix64};
use crate::learn::lbo::{ActionKind, ActionQsr, BehaviourModel, Scratch, UnitHistory, UnitView};
use crate::learn::rl::{QFunction, SarsaParams, Traces, argmax, q::td_error, softmax_pick};
use crate::qsr::PerspectiveBuf;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// How a learning agent explores when it does not follow the expert.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Explore {
    /// Softmax over the action values at temperature `tau` (reward units).
    Softmax { tau: f32 },
    /// The greedy action, a uniformly drawn one with probability `epsilon`.
    EpsilonGreedy { epsilon: f32 },
}

/// EXPERT-LbO's advice: how often the advisor (the policy's behaviour model) is followed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Advice {
    /// Probability of taking the model's action (σ = 1 − φ is the learner's own share).
    pub phi: f64,
    /// Probability that a followed action is perturbed.
    pub rho: f64,
    /// Standard deviation of the perturbation, in sectors and rings.
    pub noise: f64,
}

/// What a learning agent does besides playing.
#[derive(Clone, Debug)]
pub struct Learning {
    pub sarsa: SarsaParams,
    pub explore: Explore,
    pub advice: Option<Advice>,
    pub reward: Reward,
}

/// Counts of one episode's decisions, and its return.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RlStats {
    pub decisions: u64,
    /// Decisions that took the expert's action (perturbed ones included).
    pub advised: u64,
    /// Decisions that explored (a non-greedy action by the learner's own choice).
    pub explored: u64,
    /// The episode's undiscounted reward.
    pub reward: f64,
}

/// One own unit's decision state.
#[derive(Clone, Debug, Default)]
struct Slot {
    id: UnitId,
    seen: u32,
    history: UnitHistory,
    /// The held action (a label index) and the rows of the state it was chosen in.
    action: u16,
    rows: Vec<u32>,
    decided: bool,
    /// The decision was to follow the advisor: until the next one, the advisor's action of
    /// every frame is played (the held action is its choice at the decision).
    follow: bool,
    /// Frames since the decision.
    since: u32,
    /// Reward since the decision, discounted to it.
    reward: f32,
    traces: Traces,
}

/// An agent playing (and possibly learning) an [`RlPolicy`].
pub struct RlAgent {
    name: String,
    policy: Arc<RlPolicy>,
    realiser: Realiser,
    learning: Option<Learning>,
    /// The policy's advisor and its prediction scratch space.
    advisor: Option<(Arc<BehaviourModel>, Scratch)>,
    /// The advisor's action this decision (a label index), if it has one in the vocabulary.
    advised: Option<u16>,
    regions: Vec<Region>,
    buf: PerspectiveBuf,
    x: Vec<f32>,
    rows: Vec<u32>,
    values: Vec<f32>,
    units: Vec<Slot>,
    memo: RewardMemo,
    rng: Pcg64Mcg,
    player: PlayerId,
    stats: RlStats,
}

impl RlAgent {
    /// A greedy player of `policy`, with its advisor model if it has one (`advisor`).
    pub fn new(
        name: impl Into<String>,
        policy: Arc<RlPolicy>,
        advisor: Option<Arc<BehaviourModel>>,
    ) -> Self {
        let realiser = Realiser::new(&policy.actions.spec);
        RlAgent {
            name: name.into(),
            buf: policy.state.buffer(),
            x: vec![0.0; policy.state.width()],
            regions: policy.state.regions.clone(),
            values: vec![0.0; policy.actions.labels.len()],
            rows: Vec::new(),
            policy,
            realiser,
            learning: None,
            advisor: advisor.map(|m| {
                let s = m.scratch();
                (m, s)
            }),
            advised: None,
            units: Vec::new(),
            memo: RewardMemo::default(),
            rng: Pcg64Mcg::seed_from_u64(0),
            player: 0,
            stats: RlStats::default(),
        }
    }

    /// A player that learns as it plays (the policy is copied if anything else holds it).
    pub fn learning(
        name: impl Into<String>,
        policy: Arc<RlPolicy>,
        advisor: Option<Arc<BehaviourModel>>,
        learning: Learning,
    ) -> Self {
        let mut a = RlAgent::new(name, policy, advisor);
        a.learning = Some(learning);
        a
    }

    /// The realisation step (its options can be changed).
    pub fn realiser_mut(&mut self) -> &mut Realiser {
        &mut self.realiser
    }

    /// The policy as learned so far.
    pub fn policy(&self) -> &Arc<RlPolicy> {
        &self.policy
    }

    /// The policy, to edit (copied first if anything else holds it).
    pub fn policy_mut(&mut self) -> &mut RlPolicy {
        Arc::make_mut(&mut self.policy)
    }

    /// Sets the probability of following the expert (EXPERT-LbO's φ) for the next episodes.
    pub fn set_phi(&mut self, phi: f64) {
        if let Some(ad) = self.learning.as_mut().and_then(|l| l.advice.as_mut()) {
            ad.phi = phi;
        }
    }

    /// The counts of the episode played last.
    pub fn stats(&self) -> RlStats {
        self.stats
    }

    /// Ends the episode of a learning agent: the last rewards (kills and losses since the
    /// last frame seen, the win bonus) and the final update of every unit's values.
    pub fn end_episode(&mut self, kills: u32, losses: u32, won: bool) {
        let Some(l) = self.learning.as_ref() else {
            return;
        };
        let r = self.memo.end(&l.reward, kills, losses, won);
        self.stats.reward += r as f64;
        let sarsa = l.sarsa;
        let q = &mut Arc::make_mut(&mut self.policy).q;
        for s in self.units.iter_mut().filter(|s| s.decided) {
            let reward = s.reward + sarsa.gamma.powi(s.since as i32) * r;
            terminal(q, &sarsa, s, reward);
        }
        self.units.clear();
    }

    /// The action for a unit's current state (`self.values` holds its values,
    /// `self.advised` the advisor's choice): greedy, or the learner's exploring choice.
    /// Returns the label index.
    fn choose(&mut self) -> u16 {
        let greedy = argmax(&self.values) as u16;
        let Some(l) = self.learning.as_ref() else {
            return greedy;
        };
        self.stats.decisions += 1;
        let labels = &self.policy.actions.labels;
        if let (Some(ad), Some(want)) = (l.advice, self.advised)
            && self.rng.random::<f64>() < ad.phi
        {
            let want_q = labels[want as usize];
            let mut pick = want;
            if self.rng.random::<f64>() < ad.rho {
                let spec = &self.policy.actions.spec;
                let d_sector =
                    (crate::qsr::config::normal(&mut self.rng) * ad.noise).round() as i32;
                let d_ring = (crate::qsr::config::normal(&mut self.rng) * ad.noise).round() as i32;
                let rings = match want_q.kind {
                    ActionKind::Attack => spec.attack_rings,
                    _ => spec.move_rings,
                }
                .max(1) as i32;
                let moved = ActionQsr {
                    sector: (want_q.sector as i32 + d_sector).rem_euclid(spec.sectors.max(1) as i32)
                        as u8,
                    ring: (want_q.ring as i32 + d_ring).clamp(0, rings - 1) as u8,
                    ..want_q
                };
                if let Ok(i) = labels.binary_search(&moved) {
                    pick = i as u16;
                }
            }
            self.stats.advised += 1;
            return pick;
        }
        let a = match l.explore {
            Explore::Softmax { tau } => {
                softmax_pick(&self.values, tau, &[], self.rng.random()) as u16
            }
            Explore::EpsilonGreedy { epsilon } => {
                if self.rng.random::<f32>() < epsilon {
                    self.rng.random_range(0..labels.len()) as u16
                } else {
                    greedy
                }
            }
        };
        self.stats.explored += u64::from(a != greedy);
        a
    }
}

/// The key of the feature "the advisor's action is label k" (`ADVICE | k`).
const ADVICE: u64 = 0xAD71CE << 32;

/// The last update of a unit's values: δ = reward − Q(s, a).
fn terminal(q: &mut QFunction, p: &SarsaParams, s: &mut Slot, reward: f32) {
    let q_now = q.value(&s.rows, s.action as usize);
    let delta = td_error(p, reward, s.since, q_now, None);
    s.traces.update(q, p, delta, s.rows.len(), s.since.max(1));
    s.traces.clear();
    s.decided = false;
}

impl Agent for RlAgent {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.realiser.start_episode(info.seed);
        self.rng = Pcg64Mcg::seed_from_u64(splitmix64(info.seed ^ 0x5A25A));
        self.regions = self.policy.state.bind_regions(&info.map.regions);
        if let Some((m, s)) = self.advisor.as_mut() {
            m.bind_map(&info.map.regions, s);
        }
        self.player = info.player;
        self.units.clear();
        self.memo.clear();
        self.stats = RlStats::default();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let frame = obs.frame;
        let learning = self.learning.as_ref().map(|l| (l.sarsa, l.reward));
        if let Some((sarsa, w)) = learning {
            let r = self.memo.step(&w, obs, self.player);
            self.stats.reward += r as f64;
            for s in self.units.iter_mut().filter(|s| s.decided) {
                s.reward += sarsa.gamma.powi(s.since as i32) * r;
            }
        }
        for s in &mut self.units {
            s.since += 1;
        }
        let every = self.policy.decide_every;
        for me in obs.own.iter().filter(|u| u.hp > 0) {
            let i = match self.units.iter().position(|s| s.id == me.id) {
                Some(i) => i,
                None => {
                    self.units.push(Slot {
                        id: me.id,
                        ..Slot::default()
                    });
                    self.units.len() - 1
                }
            };
            self.units[i].seen = frame;
            self.units[i].history.push(UnitView::from_obs(obs, me));
            if !self.units[i].decided || self.units[i].since >= every {
                let p = &*self.policy;
                let h = &self.units[i].history;
                p.state.encode_on(
                    &h.views()[..=p.state.window as usize],
                    &self.regions,
                    &mut self.buf,
                    &mut self.x,
                );
                p.coding.rows(&p.q, &self.x, &mut self.rows);
                self.advised = self.advisor.as_mut().and_then(|(m, scratch)| {
                    let (want, _) = m.predict(h, scratch);
                    p.actions.labels.binary_search(&want).ok().map(|k| k as u16)
                });
                if let Some(k) = self.advised {
                    self.rows.push(p.q.row(ADVICE | k as u64));
                }
                p.q.values(&self.rows, &mut self.values);
                // The choice sees the advisor's action ahead by the margin (the updates
                // below read the learned values alone).
                if let Some(k) = self.advised {
                    self.values[k as usize] += p.advice_margin;
                }
                let a = self.choose();
                if let Some((sarsa, _)) = learning {
                    let q = &mut Arc::make_mut(&mut self.policy).q;
                    let s = &mut self.units[i];
                    if s.decided {
                        let q_now = q.value(&s.rows, s.action as usize);
                        let next = q.value(&self.rows, a as usize);
                        let delta = td_error(&sarsa, s.reward, s.since, q_now, Some(next));
                        s.traces.update(q, &sarsa, delta, s.rows.len(), s.since);
                    }
                    s.traces.visit(q, &self.rows, a as usize);
                }
                let s = &mut self.units[i];
                s.action = a;
                s.rows.clone_from(&self.rows);
                s.decided = true;
                s.follow = self.advised == Some(a);
                s.since = 0;
                s.reward = 0.0;
            } else if self.units[i].follow
                && let Some((m, scratch)) = self.advisor.as_mut()
            {
                let (want, _) = m.predict(&self.units[i].history, scratch);
                self.realiser.realise(obs, me, &want, out);
                continue;
            }
            let want = self.policy.actions.labels[self.units[i].action as usize];
            self.realiser.realise(obs, me, &want, out);
        }
        // Units not seen alive this frame are dead: their last update.
        if let Some((sarsa, _)) = learning
            && self.units.iter().any(|s| s.seen != frame && s.decided)
        {
            let q = &mut Arc::make_mut(&mut self.policy).q;
            for s in self
                .units
                .iter_mut()
                .filter(|s| s.seen != frame && s.decided)
            {
                let reward = s.reward;
                terminal(q, &sarsa, s, reward);
            }
        }
        self.units.retain(|s| s.seen == frame);
        self.realiser.end_frame(frame);
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.realiser.stats().counters()
    }
}

/// Loads a policy, or shares the one an agent already holds (same file version).
pub fn load_policy(path: &Path) -> Result<Arc<RlPolicy>, String> {
    static POLICIES: FileCache<RlPolicy> = FileCache::new();
    POLICIES.load(path, |p| RlPolicy::load(p).map_err(|e| e.to_string()))
}

/// Makes the agent of spec `rl:PATH[?OPTIONS]` (`rest` is what follows `rl:`).
pub fn from_spec(spec: &str, rest: &str) -> Result<RlAgent, String> {
    let (path, query) = rest.split_once('?').unwrap_or((rest, ""));
    if path.is_empty() {
        return Err("expected rl:PATH to an RL policy file".into());
    }
    let policy = load_policy(Path::new(path))?;
    let advisor = match &policy.advisor {
        Some(m) => Some(
            super::learned::load_model(m).map_err(|e| format!("{path}: its advisor model: {e}"))?,
        ),
        None => None,
    };
    let mut agent = RlAgent::new(spec, policy, advisor);
    super::learned::set_options(agent.realiser_mut(), query, &[])?;
    Ok(agent)
}
