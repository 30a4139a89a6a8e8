//! DAgger's rollouts (Ross, Gordon & Bagnell 2011): the learner plays, and in every
//! frame the expert is also asked what it would do in that very state; the trace keeps the
//! learner's observations with the **expert's** commands as the frame's `commands`, and its
//! header says so (`"labels": "commands"`, `"labeller": "expert"`), so training reads the
//! labels from those commands ([`crate::learn::lbo::labels::CommandLabeller`]) instead of
//! the next frame's orders (which are the learner's).
//!
//! The labeller sees every frame of the episode (it keeps per-unit memory between frames:
//! the expert remembers pending shots, its last move points and headings). With β = 0
//! (the default) its commands are never executed. With β > 0 the executed policy is Ross et
//! al.'s mixture π_i = β π* + (1 − β) π̂_i ([`Mixing`]): the expert's commands are played
//! with probability β — per unit and frame, or per episode — so the learner's trajectories
//! reach the later states the expert would reach, and those get labelled too. Both agents
//! still see every frame either way.

use crate::game::{Agent, Command, EpisodeInfo, Observation};
use crate::trace::FrameRecord;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Where the β-mixture of DAgger (Ross, Gordon & Bagnell 2011, Algorithm 3.1) draws who
/// plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MixUnit {
    /// Every own unit in every frame independently: the expert's commands for that unit
    /// replace the actor's with probability β (a unit the expert gives no command that
    /// frame gets none, so its running order goes on).
    #[default]
    Decision,
    /// Whole episodes: the expert plays the episode with probability β.
    Episode,
}

impl std::str::FromStr for MixUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "decision" => Ok(MixUnit::Decision),
            "episode" => Ok(MixUnit::Episode),
            _ => Err(format!(
                "unknown β-mixing unit {s:?}: expected decision or episode"
            )),
        }
    }
}

/// The β-mixture an episode is played with: β = 0 is the learner alone (no random draw is
/// made, so it is today's DAgger bit for bit), β = 1 the expert alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mixing {
    /// Probability of playing the expert's command, 0..=1.
    pub beta: f64,
    pub per: MixUnit,
}

impl Default for Mixing {
    fn default() -> Self {
        Mixing {
            beta: 0.0,
            per: MixUnit::Decision,
        }
    }
}

impl Mixing {
    /// An error naming the option when β is not a probability.
    pub fn check(&self) -> Result<(), String> {
        if (0.0..=1.0).contains(&self.beta) {
            Ok(())
        } else {
            Err(format!("--beta: β = {} is not in 0..=1", self.beta))
        }
    }
}

/// Wraps the acting agent and the labelling one: the actor's commands are played (or,
/// with a [`Mixing`] of β > 0, the labeller's with probability β), the labeller's are
/// recorded.
pub struct DaggerRecorder<'a> {
    actor: &'a mut dyn Agent,
    labeller: &'a mut dyn Agent,
    episode: u32,
    frames: Vec<FrameRecord>,
    labels: Vec<Command>,
    mixing: Mixing,
    /// Draws who plays; seeded per episode ([`DaggerRecorder::set_mixing`]).
    rng: Pcg64Mcg,
    /// [`MixUnit::Episode`]: the expert plays this episode.
    expert_episode: bool,
    /// Own units' commands of the actor, kept aside while mixing.
    actor_commands: Vec<Command>,
    /// Frames and unit-decisions the labeller's commands were played in.
    expert_decisions: u64,
    decisions: u64,
}

impl<'a> DaggerRecorder<'a> {
    pub fn new(actor: &'a mut dyn Agent, labeller: &'a mut dyn Agent) -> Self {
        DaggerRecorder {
            actor,
            labeller,
            episode: 0,
            frames: Vec::new(),
            labels: Vec::with_capacity(16),
            mixing: Mixing::default(),
            rng: Pcg64Mcg::seed_from_u64(0),
            expert_episode: false,
            actor_commands: Vec::with_capacity(16),
            expert_decisions: 0,
            decisions: 0,
        }
    }

    /// Plays the next episodes with the β-mixture `mixing`, its draws seeded with `seed`
    /// (call before each episode: [`Agent::start_episode`] makes the per-episode draw).
    pub fn set_mixing(&mut self, mixing: Mixing, seed: u64) {
        self.mixing = mixing;
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// (unit-decisions played by the labeller, all unit-decisions) since the recorder was
    /// made: the realised share of expert control.
    pub fn expert_share(&self) -> (u64, u64) {
        (self.expert_decisions, self.decisions)
    }

    /// Sets the episode index written into the next frames.
    pub fn set_episode(&mut self, episode: u32) {
        self.episode = episode;
    }

    /// The frames recorded since the last call (observations with the labeller's commands).
    pub fn take_frames(&mut self) -> Vec<FrameRecord> {
        std::mem::take(&mut self.frames)
    }
}

impl Agent for DaggerRecorder<'_> {
    fn name(&self) -> String {
        self.actor.name()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.frames.clear();
        self.actor.start_episode(info);
        self.labeller.start_episode(info);
        self.expert_episode = self.mixing.per == MixUnit::Episode
            && self.mixing.beta > 0.0
            && self.rng.random_bool(self.mixing.beta);
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.labels.clear();
        self.labeller.act(obs, &mut self.labels);
        self.actor.act(obs, out);
        let alive = obs.own.iter().filter(|u| u.hp > 0);
        if self.expert_episode {
            out.clear();
            out.extend_from_slice(&self.labels);
            let n = alive.count() as u64;
            self.expert_decisions += n;
            self.decisions += n;
        } else if self.mixing.per == MixUnit::Decision && self.mixing.beta > 0.0 {
            // Per unit, in the observation's order: the labeller's commands for the unit
            // with probability β, else the actor's; the actor's order among its own
            // commands is kept, the expert's follow.
            self.actor_commands.clear();
            self.actor_commands.append(out);
            let mut expert_units = Vec::new();
            for u in alive {
                self.decisions += 1;
                if self.rng.random_bool(self.mixing.beta) {
                    expert_units.push(u.id);
                }
            }
            self.expert_decisions += expert_units.len() as u64;
            out.extend(
                self.actor_commands
                    .iter()
                    .filter(|c| !expert_units.contains(&c.unit())),
            );
            out.extend(
                self.labels
                    .iter()
                    .filter(|c| expert_units.contains(&c.unit())),
            );
        } else {
            self.decisions += alive.count() as u64;
        }
        self.frames.push(FrameRecord {
            episode: self.episode,
            obs: obs.clone(),
            commands: self.labels.clone(),
        });
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.actor.counters()
    }
}

/// What [`record_dagger`] records.
#[derive(Clone, Debug)]
pub struct DaggerRecordOptions {
    pub map: std::path::PathBuf,
    /// Spec of the acting agent (the learner, `learned:PATH`).
    pub actor: String,
    /// Spec of the labelling agent (`expert`).
    pub labeller: String,
    pub episodes: u32,
    /// Run seed: episode i is seeded with `sim::episode_seed(seed, i)`.
    pub seed: u64,
    pub out: std::path::PathBuf,
    pub progress: bool,
    /// Who plays: the actor (β = 0, the default), the labeller, or a mixture.
    pub mixing: Mixing,
}

/// What [`record_dagger`] recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct DaggerRecorded {
    pub written: u32,
    /// Mean score over the episodes written (of the mixture when β > 0).
    pub score: f64,
    /// Share of unit-decisions the labeller's commands were played in (0 with β = 0).
    pub expert_share: f64,
}

/// Seed of the β-mixture's draws in the episode of seed `episode_seed` (a stream apart
/// from the episode's own).
pub fn mixing_seed(episode_seed: u64) -> u64 {
    crate::sim::splitmix64(episode_seed ^ 0xb7e1_5162_8aed_2a6b)
}

/// Records `opts.episodes` episodes of the actor playing with the labeller's commands as
/// the labels, a few episodes at a time in parallel, each written whole (in episode order)
/// and flushed; stops after whole episodes when `stop` is set. An existing trace of the
/// same map and actor is appended to. Returns the episodes written, the mean score over
/// them and the share of decisions the labeller played.
pub fn record_dagger(
    opts: &DaggerRecordOptions,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<DaggerRecorded> {
    use crate::trace::TraceWriter;
    let (s, header, keep) = scenario_and_header(opts)?;
    let mut w = if opts.out.exists() {
        TraceWriter::append(&opts.out, &header)?
    } else {
        TraceWriter::create(&opts.out, &header)?
    };
    let played = record_into(opts, &s, &mut w, opts.episodes, stop)?;
    drop(keep);
    Ok(recorded(&played))
}

/// What [`record_dagger`] recorded, from each episode's score and (labeller's, all)
/// decisions, in episode order.
pub fn recorded(played: &[(f64, (u64, u64))]) -> DaggerRecorded {
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    let (mut score_sum, mut expert_decisions, mut decisions) = (0.0, 0u64, 0u64);
    for (score, (e, d)) in played {
        score_sum += score;
        expert_decisions += e;
        decisions += d;
    }
    DaggerRecorded {
        written: played.len() as u32,
        score: ratio(score_sum, played.len() as f64),
        expert_share: ratio(expert_decisions as f64, decisions as f64),
    }
}

/// The actor and the labeller of a recording, made once and kept while it plays: they
/// hold their models loaded for the fresh agents of every episode.
pub(super) type Keep = (Box<dyn Agent>, Box<dyn Agent>);

/// The scenario of `opts`, the header of its trace and its agents (checked, to keep).
pub(super) fn scenario_and_header(
    opts: &DaggerRecordOptions,
) -> anyhow::Result<(crate::sim::Scenario, crate::trace::TraceHeader, Keep)> {
    use crate::agents::by_name;
    use crate::trace::{TraceHeader, TraceSource};
    opts.mixing.check().map_err(anyhow::Error::msg)?;
    let s = crate::sim::Scenario::load(&opts.map)?;
    let keep = (by_name(&opts.actor)?, by_name(&opts.labeller)?);
    by_name(s.opponent())?;
    let mut header = TraceHeader::new(
        (**s.map()).clone(),
        &opts.actor,
        0,
        opts.seed,
        TraceSource::Emulator,
    );
    header.set_command_labels(&opts.labeller);
    Ok((s, header, keep))
}

/// Plays `episodes` episodes of `opts` into `w`, numbered (and seeded) on from its next
/// episode; each episode's score and (labeller's, all) decisions, in episode order
/// (fewer when `stop` interrupted it). The caller keeps the agents of
/// [`scenario_and_header`] while it plays.
pub(super) fn record_into(
    opts: &DaggerRecordOptions,
    s: &crate::sim::Scenario,
    w: &mut crate::trace::TraceWriter,
    episodes: u32,
    stop: &std::sync::atomic::AtomicBool,
) -> anyhow::Result<Vec<(f64, (u64, u64))>> {
    use crate::agents::by_name;
    use crate::run::run_nth_episode;
    use crate::sim::episode_seed;
    use crate::trace::EpisodeEnd;
    use rayon::prelude::*;
    use std::sync::atomic::Ordering;
    let bar = if opts.progress {
        indicatif::ProgressBar::with_draw_target(
            Some(episodes as u64),
            indicatif::ProgressDrawTarget::stderr(),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(format!("dagger record {} on {}", opts.actor, s.name()));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} {elapsed}")
    {
        bar.set_style(style);
    }
    let first = w.next_episode();
    let chunk = (2 * rayon::current_num_threads()).max(1) as u32;
    let mut out = Vec::with_capacity(episodes as usize);
    let mut next = 0u32;
    while next < episodes && !stop.load(Ordering::Relaxed) {
        let batch: Vec<u32> = (next..(next + chunk).min(episodes)).collect();
        next += batch.len() as u32;
        type Played = (u64, Vec<FrameRecord>, EpisodeEnd, (u64, u64));
        let played: Vec<anyhow::Result<Played>> = batch
            .par_iter()
            .map(|&k| {
                let index = first + k;
                let seed = episode_seed(opts.seed, index as u64);
                let mut actor = by_name(&opts.actor)?;
                let mut labeller = by_name(&opts.labeller)?;
                let mut opponent = by_name(s.opponent())?;
                let mut rec = DaggerRecorder::new(actor.as_mut(), labeller.as_mut());
                rec.set_episode(index);
                rec.set_mixing(opts.mixing, mixing_seed(seed));
                let r = run_nth_episode(s, [&mut rec, opponent.as_mut()], opts.seed, index);
                let frames = rec.take_frames();
                let share = rec.expert_share();
                bar.inc(1);
                Ok((seed, frames, EpisodeEnd::finished(index, &r), share))
            })
            .collect();
        for p in played {
            let (seed, frames, end, share) = p?;
            w.write_episode(seed, &frames, &end)?;
            out.push((end.score_value, share));
        }
    }
    bar.finish_and_clear();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::by_name;
    use crate::run::run_episode;
    use crate::sim::{EpisodeResult, Scenario};

    fn scenario() -> Scenario {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("maps/dragoons_vs_hydralisks.json");
        Scenario::load(&p).unwrap()
    }

    /// `agent` alone on episode `seed`.
    fn alone(s: &Scenario, agent: &str, seed: u64) -> EpisodeResult {
        let mut a = by_name(agent).unwrap();
        let mut o = by_name(s.opponent()).unwrap();
        run_episode(s, [a.as_mut(), o.as_mut()], seed)
    }

    /// `actor` labelled by the expert under `mixing`: the result, the frames' labels and
    /// the realised expert share.
    fn recorded(
        s: &Scenario,
        actor: &str,
        mixing: Option<Mixing>,
        seed: u64,
    ) -> (EpisodeResult, Vec<FrameRecord>, (u64, u64)) {
        let mut a = by_name(actor).unwrap();
        let mut l = by_name("expert").unwrap();
        let mut o = by_name(s.opponent()).unwrap();
        let mut rec = DaggerRecorder::new(a.as_mut(), l.as_mut());
        if let Some(m) = mixing {
            rec.set_mixing(m, mixing_seed(seed));
        }
        let r = run_episode(s, [&mut rec, o.as_mut()], seed);
        let share = rec.expert_share();
        (r, rec.take_frames(), share)
    }

    #[test]
    fn beta_zero_plays_the_learner_alone_and_draws_nothing() {
        let s = scenario();
        for seed in [3, 4] {
            let want = alone(&s, "random", seed);
            let (plain, plain_frames, share) = recorded(&s, "random", None, seed);
            assert_eq!(plain, want);
            assert_eq!(share.0, 0);
            assert!(share.1 > 0);
            // An explicit β = 0 (per decision or episode) is the same episode, labels and all.
            for per in [MixUnit::Decision, MixUnit::Episode] {
                let (r, frames, share) =
                    recorded(&s, "random", Some(Mixing { beta: 0.0, per }), seed);
                assert_eq!(r, want);
                assert_eq!(frames, plain_frames);
                assert_eq!(share.0, 0);
            }
        }
    }

    #[test]
    fn beta_one_episodes_play_the_expert() {
        let s = scenario();
        for seed in [3, 4] {
            let want = alone(&s, "expert", seed);
            assert_ne!(
                alone(&s, "random", seed),
                want,
                "the test needs a different actor"
            );
            for per in [MixUnit::Decision, MixUnit::Episode] {
                let (r, _, share) = recorded(&s, "random", Some(Mixing { beta: 1.0, per }), seed);
                assert_eq!(r, want, "{per:?}");
                assert_eq!(share.0, share.1);
            }
        }
    }

    #[test]
    fn a_half_mixture_mixes_per_decision_and_is_seeded() {
        let s = scenario();
        let m = Mixing {
            beta: 0.5,
            per: MixUnit::Decision,
        };
        let (r, frames, (e, d)) = recorded(&s, "random", Some(m), 5);
        let share = e as f64 / d as f64;
        assert!((0.4..0.6).contains(&share), "share {share}");
        let (r2, frames2, share2) = recorded(&s, "random", Some(m), 5);
        assert_eq!((r2, frames2, share2), (r.clone(), frames, (e, d)));
        assert_ne!(r, alone(&s, "random", 5));
    }

    #[test]
    fn beta_outside_zero_to_one_is_refused() {
        for beta in [-0.1, 1.5, f64::NAN] {
            let e = Mixing {
                beta,
                per: MixUnit::Decision,
            }
            .check()
            .unwrap_err();
            assert!(e.contains("--beta"), "{e}");
        }
        assert!("sometimes".parse::<MixUnit>().is_err());
        assert_eq!("episode".parse::<MixUnit>(), Ok(MixUnit::Episode));
    }
}
