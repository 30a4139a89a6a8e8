//! `human:PROFILE`: the expert's play through a person's limits — it acts late, within an
//! action budget, improves over a run's episodes, plays the same for the same seed, and
//! scores below the expert it is built on.

use qsrmicro::agents::human::{Human, Profile, from_spec};
use qsrmicro::agents::{Agent, EpisodeInfo, by_name};
use qsrmicro::game::{Command, Observation};
use qsrmicro::run::{run_episode, run_nth_episode};
use qsrmicro::sim::{EpisodeResult, Scenario};
use std::path::Path;

fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("maps")
            .join(name),
    )
    .unwrap()
}

/// An agent that keeps the frame of every command its inner agent gives.
struct Logged {
    inner: Box<dyn Agent>,
    log: Vec<(u32, Command)>,
}

impl Agent for Logged {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.inner.start_episode(info)
    }
    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.inner.act(obs, out);
        self.log.extend(out.iter().map(|c| (obs.frame, *c)));
    }
    fn counters(&self) -> Vec<(&'static str, u64)> {
        self.inner.counters()
    }
}

fn logged(spec: &str, s: &Scenario, seed: u64, index: u32) -> (EpisodeResult, Logged) {
    let mut a = Logged {
        inner: by_name(spec).unwrap(),
        log: Vec::new(),
    };
    let mut o = by_name(s.opponent()).unwrap();
    let r = run_nth_episode(s, [&mut a, o.as_mut()], seed, index);
    (r, a)
}

#[test]
fn it_acts_no_sooner_than_a_person_can_see_and_within_its_actions_per_minute() {
    let s = scenario("dragoons_vs_hydralisks.json");
    for name in ["novice", "average", "skilled"] {
        let p = Profile::by_name(name).unwrap();
        let l = p.at_episode(0);
        let (r, a) = logged(&format!("human:{name}"), &s, 3, 0);
        assert!(!a.log.is_empty(), "{name} gave no orders");
        // The first glimpse is perceived after the delay, drawn within half and twice
        // the reaction time.
        let first = a.log[0].0 as f64;
        assert!(
            first >= (l.reaction_frames / 2.0).round().max(1.0),
            "{name}: first order at frame {first}, reaction {:.1} frames",
            l.reaction_frames
        );
        // Every action (an order to a selection, or a selection) is paid for: the budget
        // starts at one action and refills at the APM rate, so over the episode the
        // actions stay within 1 + rate × frames.
        let actions = a
            .counters()
            .iter()
            .find(|c| c.0 == "human_actions")
            .unwrap()
            .1 as f64;
        let allowed = 1.0 + l.actions_per_frame * r.frames as f64;
        assert!(
            actions <= allowed + 1e-9,
            "{name}: {actions} actions in {} frames, {allowed:.1} allowed",
            r.frames
        );
        // Orders given together go to one selection: no more ordered frames than actions.
        let mut frames: Vec<u32> = a.log.iter().map(|c| c.0).collect();
        frames.dedup();
        assert!(frames.len() as f64 <= actions, "{name}");
    }
}

#[test]
fn the_same_seed_plays_the_same_and_another_seed_differently() {
    let s = scenario("kiting.json");
    let (r1, a1) = logged("human:average", &s, 11, 0);
    let (r2, a2) = logged("human:average", &s, 11, 0);
    assert_eq!(r1, r2);
    assert_eq!(a1.log, a2.log);
    let (_, a3) = logged("human:average", &s, 12, 0);
    assert_ne!(a1.log, a3.log);
}

#[test]
fn it_improves_over_the_episodes_of_a_run() {
    let s = scenario("kiting.json");
    let mut h = Human::new(Profile::average());
    let info = |index| EpisodeInfo {
        map: s.map(),
        player: 0,
        seed: 5,
        index,
    };
    h.start_episode(&info(0));
    let first = *h.limits();
    h.start_episode(&info(30));
    let practised = *h.limits();
    assert!(first.reaction_frames > practised.reaction_frames);
    assert!(first.scatter_px > practised.scatter_px);
    assert!(first.actions_per_frame < practised.actions_per_frame);
    // The runner tells the agent the index: a practised episode plays differently.
    let (_, early) = logged("human:average", &s, 5, 0);
    let (_, late) = logged("human:average", &s, 5, 30);
    assert_ne!(early.log, late.log);
}

#[test]
fn every_profile_scores_below_the_expert() {
    let s = scenario("kiting.json");
    let kills = |spec: &str| -> f64 {
        (0..4)
            .map(|i| {
                let mut a = by_name(spec).unwrap();
                let mut o = by_name(s.opponent()).unwrap();
                run_nth_episode(&s, [a.as_mut(), o.as_mut()], 21, i).score[0].kills as f64
            })
            .sum::<f64>()
            / 4.0
    };
    let expert = kills("expert");
    for name in ["novice", "average"] {
        let k = kills(&format!("human:{name}"));
        assert!(k < expert, "human:{name} {k} kills, expert {expert}");
    }
    // A run's episode index is the only difference between these two calls.
    let mut a = by_name("expert").unwrap();
    let mut o = by_name(s.opponent()).unwrap();
    let plain = run_episode(
        &s,
        [a.as_mut(), o.as_mut()],
        qsrmicro::sim::episode_seed(21, 0),
    );
    let mut a = by_name("expert").unwrap();
    let mut o = by_name(s.opponent()).unwrap();
    assert_eq!(plain, run_nth_episode(&s, [a.as_mut(), o.as_mut()], 21, 0));
}

#[test]
fn profiles_and_their_figures_are_named_in_errors() {
    let e = by_name("human:wizard").err().unwrap().to_string();
    assert!(
        e.contains("unknown profile `wizard`") && e.contains("novice"),
        "{e}"
    );
    let e = by_name("human:average?apm=fast").err().unwrap().to_string();
    assert!(e.contains("`apm`") && e.contains("number"), "{e}");
    let e = by_name("human:average?speed=3").err().unwrap().to_string();
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = by_name("human:average?misclick=2")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("misclick"), "{e}");
    let h = from_spec("subject3?apm=150").unwrap();
    assert_eq!(h.profile().apm, 150.0);
    // Its name says what was changed: variants of a profile in one table differ.
    assert_eq!(h.name(), "human:subject3?apm=150");
    assert_eq!(from_spec("subject3").unwrap().name(), "human:subject3");
}
