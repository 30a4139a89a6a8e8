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
//! Spec: `learned:PATH[?select=closest|furthest|max_x|…&n=CANDIDATES]`.

use super::{Agent, EpisodeInfo};
use crate::act::{MoveSampler, SamplerStats, Selection, TargetMatcher};
use crate::game::{Command, Observation, Order, UnitId};
use crate::learn::lbo::{
    ActionKind, ActionQsr, ActionSpec, BehaviourModel, Scratch, UnitHistory, UnitView,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// What the learned agent needs from a model: the action granularity and, for one unit's
/// recent views, a predicted action QSR with a confidence in 0..=1.
pub trait Policy: Send {
    fn actions(&self) -> &ActionSpec;
    fn predict(&mut self, history: &UnitHistory) -> (ActionQsr, f32);
}

/// A [`BehaviourModel`] as a policy (with its own prediction scratch space).
pub struct ModelPolicy {
    model: Arc<BehaviourModel>,
    scratch: Scratch,
}

impl ModelPolicy {
    pub fn new(model: Arc<BehaviourModel>) -> Self {
        let scratch = model.scratch();
        ModelPolicy { model, scratch }
    }
}

impl Policy for ModelPolicy {
    fn actions(&self) -> &ActionSpec {
        &self.model.actions.spec
    }
    fn predict(&mut self, history: &UnitHistory) -> (ActionQsr, f32) {
        self.model.predict(history, &mut self.scratch)
    }
}

/// Counts of what the agent did, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LearnedStats {
    pub decisions: u64,
    pub kept: u64,
    pub moves: u64,
    pub attacks: u64,
    pub stops: u64,
    /// Predicted attacks with no visible enemy, moves with no walkable candidate.
    pub unrealised: u64,
    pub sampler: SamplerStats,
}

/// A learned agent driven by a [`Policy`].
pub struct Learned<P: Policy> {
    name: String,
    policy: P,
    sampler: MoveSampler,
    matcher: TargetMatcher,
    rng: Pcg64Mcg,
    /// (unit, last frame seen, its recent views).
    units: Vec<(UnitId, u32, UnitHistory)>,
    stats: LearnedStats,
}

impl<P: Policy> Learned<P> {
    pub fn new(name: impl Into<String>, policy: P) -> Self {
        let spec = policy.actions().clone();
        Learned {
            name: name.into(),
            sampler: MoveSampler::new(&spec),
            matcher: TargetMatcher::new(&spec),
            policy,
            rng: Pcg64Mcg::seed_from_u64(0),
            units: Vec::with_capacity(16),
            stats: LearnedStats::default(),
        }
    }

    /// Sets the selection function of move points.
    pub fn with_selection(mut self, s: Selection) -> Self {
        self.sampler.selection = s;
        self
    }

    /// Sets the number of candidate points per move decision.
    pub fn with_candidates(mut self, n: usize) -> Self {
        self.sampler.candidates = n.max(1);
        self
    }

    pub fn stats(&self) -> LearnedStats {
        let mut s = self.stats;
        s.sampler = self.sampler.stats;
        s
    }
}

impl<P: Policy> Agent for Learned<P> {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.rng = Pcg64Mcg::seed_from_u64(info.seed);
        self.units.clear();
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let map = &*obs.map;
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
            let (want, _confidence) = self.policy.predict(&slot.2);
            self.stats.decisions += 1;
            match want.kind {
                ActionKind::Idle => {
                    // Stop only a walk: an idle unit that acquired a target in range
                    // attacks by itself (the expert's labels call that an attack).
                    if matches!(me.order, Order::Move | Order::AttackMove) {
                        out.push(Command::Stop { unit: me.id });
                        self.stats.stops += 1;
                    } else {
                        self.stats.kept += 1;
                    }
                }
                ActionKind::Move | ActionKind::AttackMove => {
                    let order = if want.kind == ActionKind::Move {
                        Order::Move
                    } else {
                        Order::AttackMove
                    };
                    if me.order == order
                        && me
                            .order_position
                            .is_some_and(|p| self.sampler.describe(map, me, want.kind, p) == want)
                    {
                        self.stats.kept += 1;
                        continue;
                    }
                    match self.sampler.pick(&mut self.rng, map, me, &want) {
                        Some(p) => {
                            let (unit, x, y) = (me.id, p.point.x, p.point.y);
                            out.push(if want.kind == ActionKind::Move {
                                Command::Move { unit, x, y }
                            } else {
                                Command::AttackMove { unit, x, y }
                            });
                            self.stats.moves += 1;
                        }
                        None => self.stats.unrealised += 1,
                    }
                }
                ActionKind::Attack => match self.matcher.pick(me, &obs.enemies, &want) {
                    Some(t)
                        if me.order == Order::AttackUnit && me.order_target == Some(t.target) =>
                    {
                        self.stats.kept += 1;
                    }
                    Some(t) => {
                        out.push(Command::Attack {
                            unit: me.id,
                            target: t.target,
                        });
                        self.stats.attacks += 1;
                    }
                    None => self.stats.unrealised += 1,
                },
            }
        }
        let frame = obs.frame;
        self.units.retain(|u| u.1 == frame);
    }
}

/// Loaded models by (path, length, modification time): benchmarks make a fresh agent per
/// episode, and a model file is read once.
type ModelKey = (PathBuf, u64, Option<std::time::SystemTime>);
fn cache() -> &'static Mutex<HashMap<ModelKey, Arc<BehaviourModel>>> {
    static CACHE: OnceLock<Mutex<HashMap<ModelKey, Arc<BehaviourModel>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Loads a model (once per file version).
pub fn load_model(path: &Path) -> Result<Arc<BehaviourModel>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let key = (path.to_path_buf(), meta.len(), meta.modified().ok());
    if let Some(m) = cache().lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(m);
    }
    let m = Arc::new(if path.extension().is_some_and(|e| e == "gz") {
        load_gz(path)?
    } else {
        BehaviourModel::load(path).map_err(|e| e.to_string())?
    });
    if let Ok(mut c) = cache().lock() {
        c.insert(key, m.clone());
    }
    Ok(m)
}

/// Reads a gzip-compressed model (`NAME.json.gz`: the shipped models, as the JSON of a
/// large per-class model compresses about tenfold), with the same format, version and
/// consistency checks as [`BehaviourModel::load`].
fn load_gz(path: &Path) -> Result<BehaviourModel, String> {
    use crate::learn::lbo::model::{MODEL_FORMAT, MODEL_VERSION};
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    flate2::read::GzDecoder::new(file)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: not a gzip file ({e})", path.display()))?;
    let corrupt = |m: String| {
        format!(
            "{}: not a qsrmicro model (corrupt or wrong file): {m}",
            path.display()
        )
    };
    let v: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| corrupt(e.to_string()))?;
    if v.get("format").and_then(|f| f.as_str()) != Some(MODEL_FORMAT) {
        return Err(corrupt(format!("no \"format\": \"{MODEL_FORMAT}\" field")));
    }
    match v.get("version").and_then(|x| x.as_u64()) {
        Some(n) if n == MODEL_VERSION as u64 => {}
        Some(n) => {
            return Err(format!(
                "{}: model format version {n}, this qsrmicro reads version {MODEL_VERSION}",
                path.display()
            ));
        }
        None => return Err(corrupt("no \"version\" field".into())),
    }
    let m: BehaviourModel = serde_json::from_value(v).map_err(|e| corrupt(e.to_string()))?;
    m.check()
        .map_err(|e| format!("{}: inconsistent model: {e}", path.display()))?;
    Ok(m)
}

/// Makes the agent of spec `learned:PATH[?select=S&n=N]` (`rest` is what follows `learned:`).
pub fn from_spec(spec: &str, rest: &str) -> Result<Learned<ModelPolicy>, String> {
    let (path, query) = rest.split_once('?').unwrap_or((rest, ""));
    if path.is_empty() {
        return Err("expected learned:PATH to a model file".into());
    }
    let model = load_model(Path::new(path))?;
    let mut agent = Learned::new(spec, ModelPolicy::new(model));
    for kv in query.split('&').filter(|s| !s.is_empty()) {
        match kv.split_once('=') {
            Some(("select", v)) => agent = agent.with_selection(v.parse()?),
            Some(("n", v)) => {
                let n: usize = v
                    .parse()
                    .map_err(|_| format!("n = `{v}`: expected a number of candidate points"))?;
                agent = agent.with_candidates(n);
            }
            _ => return Err(format!("unknown option `{kv}` (known: select=…, n=…)")),
        }
    }
    Ok(agent)
}
