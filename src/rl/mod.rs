//! `qsrmicro rl`: reinforcement learning past the teacher (Young 2015, chapter 7). SARSA(λ)
//! on the metric state (RL-METRIC), on the QSR state of a learned model's representation
//! (RL-QSR), and on the QSR state with EXPERT-LbO's action selection (RL-QSR-EXPERT): the
//! learned model's action with probability φ, annealed by an acceptance rule.
//!
//! A run plays training episodes `0..episodes` of a map (episode i seeded as benchmarks
//! seed it, from the run's seed), the learner as player 0 against the map's opponent. Every
//! `checkpoint_every` episodes it evaluates the greedy policy on the evaluation episodes
//! (a run seed never trained on), and writes the policy so far and its own state through a
//! temporary file and a rename: an interrupted run resumes from its last checkpoint and
//! ends with the same policy, bit for bit, as one never interrupted. Outputs, for
//! `--out P`: the policy `P`, its learning curve `P.csv` (one row per episode) and
//! `P.svg`, and the checkpoint `P.checkpoint.gz` + `P.checkpoint.state.json`.

pub mod anneal;
pub mod curve;
pub mod seeds;

pub use anneal::Anneal;
pub use curve::{CurveRow, Levels};

use crate::agents::rl::{
    Advice, Algo, Explore, Learning, PolicyProvenance, Reward, RlAgent, RlPolicy,
};
use crate::agents::{Agent, by_name, learned};
use crate::bench::{BenchOptions, run_with};
use crate::learn::lbo::files::write_atomic;
use crate::learn::lbo::{BehaviourModel, ReprKind, StateSpec};
use crate::learn::rl::{MetricTiling, QFunction, QsrTiling, SarsaParams, StateCoding};
use crate::run::run_nth_episode;
use crate::sim::{Scenario, Scoring};
use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Everything a training run depends on. Two runs with the same options (the episode
/// count, checkpoint spacing and output path aside) learn the same policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RlOptions {
    pub map: PathBuf,
    pub algo: Algo,
    /// The behaviour model: its representation (RL-QSR), its action vocabulary (all
    /// three) and its advice (EXPERT-LbO).
    pub model: PathBuf,
    pub episodes: u32,
    pub seed: u64,
    pub out: PathBuf,
    pub checkpoint_every: u32,
    pub sarsa: SarsaParams,
    /// Softmax temperature, reward units.
    pub tau: f32,
    /// ε-greedy exploration instead of softmax, when set.
    pub epsilon: Option<f32>,
    pub anneal: Anneal,
    /// EXPERT-LbO: probability that a followed action is perturbed, and the perturbation's
    /// standard deviation (sectors and rings).
    pub rho: f64,
    pub noise: f64,
    /// EXPERT-LbO: the margin by which another action's value must beat the model's
    /// action's for the policy to leave the model (reward units).
    pub advice_margin: f32,
    /// Frames a decision is held.
    pub decide_every: u32,
    /// log2 of the value table's rows.
    pub bits: u8,
    /// Tilings of the metric state.
    pub tilings: u8,
    /// The keys of a QSR state: the whole state (tabular), each relation alone, or both.
    pub qsr_keys: QsrTiling,
    /// The reward; `None`: the map's ([`default_reward`]).
    pub reward: Option<Reward>,
    /// Realisation options of the learner (as `learned:` agents take them).
    pub realise: String,
    /// Greedy evaluation episodes at each checkpoint, and their run seed.
    pub eval_episodes: u32,
    pub eval_seed: u64,
}

impl Default for RlOptions {
    /// The thesis's learners as this project runs them: α 0.1, γ 0.99 and λ 0.95 per
    /// frame, softmax at τ 0.05, decisions held 8 frames (a third of a second: a deviation
    /// from the model lasts long enough to matter), φ from 0.9 annealed to 0.15, ρ 0.25
    /// with one sector/ring of noise, a margin of 0.5 to leave the model, a tabular QSR
    /// state (the whole state as one key), 2^20 value rows, 4 metric tilings.
    fn default() -> Self {
        RlOptions {
            map: PathBuf::from("maps/kiting.json"),
            algo: Algo::RlQsrExpert,
            model: PathBuf::from("models/kiting.json.gz"),
            episodes: 1000,
            seed: 1,
            out: PathBuf::from("kiting-rl.json.gz"),
            checkpoint_every: 100,
            sarsa: SarsaParams::default(),
            tau: 0.05,
            epsilon: None,
            anneal: Anneal::default(),
            rho: 0.25,
            noise: 1.0,
            advice_margin: 0.5,
            decide_every: 8,
            bits: 20,
            tilings: 4,
            qsr_keys: QsrTiling {
                joint: true,
                single: false,
            },
            reward: None,
            realise: String::new(),
            eval_episodes: 20,
            eval_seed: 1001,
        }
    }
}

impl RlOptions {
    /// The options that decide what is learned, as text: a checkpoint is resumed only
    /// under the same ones.
    fn identity(&self) -> String {
        let mut o = self.clone();
        o.episodes = 0;
        o.checkpoint_every = 0;
        o.out = PathBuf::new();
        serde_json::to_string(&o).unwrap_or_default()
    }

    fn parameters(&self) -> Vec<(String, String)> {
        let v = serde_json::to_value(self).unwrap_or_default();
        v.as_object()
            .map(|m| {
                m.iter()
                    .filter(|(k, _)| !matches!(k.as_str(), "out" | "episodes" | "checkpoint_every"))
                    .map(|(k, v)| (k.clone(), v.to_string()))
                    .collect()
            })
            .unwrap_or_default()
    }

    fn side(&self, suffix: &str) -> PathBuf {
        let mut p = self.out.as_os_str().to_owned();
        p.push(suffix);
        PathBuf::from(p)
    }

    /// The learning curve's CSV.
    pub fn csv_path(&self) -> PathBuf {
        self.side(".csv")
    }
    /// The learning curve's plot.
    pub fn svg_path(&self) -> PathBuf {
        self.side(".svg")
    }
    fn checkpoint_path(&self) -> PathBuf {
        self.side(".checkpoint.gz")
    }
    fn state_path(&self) -> PathBuf {
        self.side(".checkpoint.state.json")
    }
}

/// The reward of a map by its scoring: kills and staying alive ([`Reward::KILLS`]) on
/// kiting, damage and the win ([`Reward::FIGHT`]) on a win/loss fight, kills, losses and
/// progress ([`Reward::CORRIDORS`]) on a map whose player 0 has a `p0_goal` to reach and
/// more than one unit.
pub fn default_reward(s: &Scenario) -> Reward {
    match s.scoring() {
        Scoring::WinLoss => Reward::FIGHT,
        Scoring::Kills if s.map().region("p0_goal").is_some() && s.initial_units(0) > 1 => {
            Reward::CORRIDORS
        }
        Scoring::Kills => Reward::KILLS,
    }
}

/// The trainer's state between episodes, saved with each checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TrainState {
    identity: String,
    next_episode: u32,
    anneal: anneal::AnnealState,
    rows: Vec<CurveRow>,
    levels: Levels,
    seconds: f64,
}

/// What a finished (or interrupted) run reports.
#[derive(Clone, Debug)]
pub struct RlSummary {
    pub episodes: u32,
    pub seconds: f64,
    pub levels: Levels,
    /// The greedy policy's mean score on the evaluation episodes, at the end.
    pub final_eval: Option<f64>,
    pub interrupted: bool,
}

/// The first policy: the model's vocabulary, its main representation (the one answering
/// most action classes; as metric numbers for RL-METRIC), zero values.
pub fn initial_policy(
    model: &BehaviourModel,
    o: &RlOptions,
    map: &str,
) -> Result<RlPolicy, String> {
    let mut comps = model.components.iter();
    let mut main = comps.next().ok_or("the model has no components")?;
    for c in comps {
        if c.classes.len() > main.classes.len() {
            main = c;
        }
    }
    let qsr = StateSpec {
        kind: ReprKind::Qsr,
        ..main.state.clone()
    };
    let (state, coding) = match o.algo {
        Algo::RlMetric => {
            let state = StateSpec {
                kind: ReprKind::Metric,
                ..qsr
            };
            let names: Vec<String> = state.features().into_iter().map(|f| f.name).collect();
            let coding = StateCoding::Metric(MetricTiling::for_names(&names, o.tilings));
            (state, coding)
        }
        Algo::RlQsr | Algo::RlQsrExpert => (qsr, StateCoding::Qsr(o.qsr_keys)),
    };
    let p = RlPolicy {
        algo: o.algo,
        state,
        coding,
        actions: model.actions.clone(),
        decide_every: o.decide_every.max(1),
        advisor: (o.algo == Algo::RlQsrExpert).then(|| o.model.clone()),
        advice_margin: o.advice_margin,
        q: QFunction::new(model.actions.labels.len(), o.bits.min(24)),
        provenance: PolicyProvenance {
            map: map.to_string(),
            model: o.model.display().to_string(),
            seed: o.seed,
            episodes: 0,
            parameters: o.parameters(),
        },
    };
    p.check()?;
    Ok(p)
}

/// The mean score of agents made by `make` on the evaluation episodes.
fn evaluate(
    s: &Scenario,
    o: &RlOptions,
    make: &(dyn Fn() -> Option<Box<dyn Agent>> + Sync),
) -> anyhow::Result<f64> {
    let bo = BenchOptions {
        episodes: o.eval_episodes,
        seed: o.eval_seed,
        progress: false,
        parallel: true,
        clock: crate::agents::timed::DecisionClock::Wall,
    };
    let never = AtomicBool::new(false);
    let (r, _) = run_with(s, make, &bo, &never).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(r.score_mean)
}

/// Trains as `o` says, resuming from a checkpoint of the same options if there is one.
/// `progress` is called after every episode with the curve so far; `stop` (checked between episodes) ends the
/// run with the policy so far written to `out`, and the last checkpoint to resume from.
pub fn train(
    o: &RlOptions,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&[CurveRow]),
) -> anyhow::Result<RlSummary> {
    let s = Scenario::load(&o.map).map_err(|e| anyhow::anyhow!("{e}"))?;
    let model = learned::load_model(&o.model).map_err(|e| anyhow::anyhow!("{e}"))?;
    by_name(s.opponent()).map_err(|e| anyhow::anyhow!("{}: opponent: {e}", o.map.display()))?;
    let reward = o.reward.unwrap_or_else(|| default_reward(&s));
    let identity = o.identity();
    let started = Instant::now();

    let (policy, mut st) = match resume(o, &identity)? {
        Some(x) => x,
        None => {
            let policy = initial_policy(&model, o, s.name())
                .map_err(|e| anyhow::anyhow!("{}: {e}", o.model.display()))?;
            let name = format!("learned:{}", o.model.display());
            let ml = evaluate(&s, o, &|| by_name(&name).ok())?;
            let ex = evaluate(&s, o, &|| by_name("expert").ok())?;
            let st = TrainState {
                identity: identity.clone(),
                next_episode: 0,
                anneal: o.anneal.start(),
                rows: Vec::new(),
                levels: Levels {
                    expert: ex,
                    model: ml,
                },
                seconds: 0.0,
            };
            (policy, st)
        }
    };
    let base_seconds = st.seconds;
    let explore = match o.epsilon {
        Some(epsilon) => Explore::EpsilonGreedy { epsilon },
        None => Explore::Softmax { tau: o.tau },
    };
    let learning = Learning {
        sarsa: o.sarsa,
        explore,
        advice: (o.algo == Algo::RlQsrExpert).then_some(Advice {
            phi: st.anneal.phi,
            rho: o.rho,
            noise: o.noise,
        }),
        reward,
    };
    let name = format!("{}:learning", o.algo.name());
    let advisor = policy.advisor.is_some().then(|| Arc::clone(&model));
    let mut agent = RlAgent::learning(&name, Arc::new(policy), advisor.clone(), learning);
    learned::set_options(agent.realiser_mut(), &o.realise, &[])
        .map_err(|e| anyhow::anyhow!("--realise: {e}"))?;
    let mut interrupted = false;
    while st.next_episode < o.episodes {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let i = st.next_episode;
        let phi = if o.algo == Algo::RlQsrExpert {
            st.anneal.phi
        } else {
            0.0
        };
        agent.set_phi(phi);
        let mut opp = by_name(s.opponent()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let r = run_nth_episode(&s, [&mut agent, opp.as_mut()], o.seed, i);
        let me = r.score[0];
        agent.end_episode(me.kills, me.losses, r.winner == Some(0));
        let stats = agent.stats();
        let row = CurveRow {
            episode: i,
            score: r.score_value,
            frames: r.frames,
            reward: stats.reward,
            phi,
            advised: ratio(stats.advised, stats.decisions),
            explored: ratio(stats.explored, stats.decisions),
            eval: None,
        };
        st.anneal = o.anneal.after_episode(&st.anneal, r.score_value);
        st.rows.push(row);
        st.next_episode += 1;
        agent.policy_mut().provenance.episodes = st.next_episode;
        if st.next_episode % o.checkpoint_every.max(1) == 0 || st.next_episode == o.episodes {
            let p = Arc::clone(agent.policy());
            let ev = evaluate(&s, o, &|| {
                Some(
                    Box::new(RlAgent::new("rl", Arc::clone(&p), advisor.clone())) as Box<dyn Agent>,
                )
            })?;
            if let Some(last) = st.rows.last_mut() {
                last.eval = Some(ev);
            }
            st.seconds = base_seconds + started.elapsed().as_secs_f64();
            checkpoint(o, &p, &st)?;
        }
        progress(&st.rows);
    }
    agent.policy().save(&o.out)?;
    write_atomic(&o.csv_path(), curve::csv(&st.rows).as_bytes())
        .with_context(|| o.csv_path().display().to_string())?;
    let title = format!("{} on {}", o.algo.name(), s.name());
    write_atomic(
        &o.svg_path(),
        curve::svg(&title, &st.rows, &st.levels).as_bytes(),
    )
    .with_context(|| o.svg_path().display().to_string())?;
    Ok(RlSummary {
        episodes: st.next_episode,
        seconds: base_seconds + started.elapsed().as_secs_f64(),
        levels: st.levels,
        final_eval: st.rows.iter().rev().find_map(|r| r.eval),
        interrupted,
    })
}

fn ratio(a: u64, b: u64) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// Writes the policy so far (its provenance counts the episodes played) and the trainer's
/// state, each through a rename; the state last, so a state file always has its policy.
fn checkpoint(o: &RlOptions, p: &RlPolicy, st: &TrainState) -> anyhow::Result<()> {
    p.save(&o.checkpoint_path())?;
    let json = serde_json::to_vec(st)?;
    write_atomic(&o.state_path(), &json).with_context(|| o.state_path().display().to_string())
}

/// The checkpoint of a run with the same options, if there is one.
fn resume(o: &RlOptions, identity: &str) -> anyhow::Result<Option<(RlPolicy, TrainState)>> {
    let sp = o.state_path();
    if !sp.exists() {
        return Ok(None);
    }
    let bytes = std::fs::read(&sp).with_context(|| sp.display().to_string())?;
    let st: TrainState = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a training checkpoint's state", sp.display()))?;
    if st.identity != identity {
        bail!(
            "{}: a checkpoint of a run with other options (remove it, or rerun with the options it was made with)",
            sp.display()
        );
    }
    let p = RlPolicy::load(&o.checkpoint_path())?;
    if p.provenance.episodes != st.next_episode {
        bail!(
            "{}: the policy has {} episodes, its state {}: an inconsistent checkpoint (remove both files)",
            o.checkpoint_path().display(),
            p.provenance.episodes,
            st.next_episode
        );
    }
    Ok(Some((p, st)))
}
