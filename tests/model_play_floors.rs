//! Play floors of the shipped models: each model in `models/` plays a few seeded episodes
//! as `learned:PATH` (an RL policy, `NAME-rl.json.gz`, as `rl:PATH`) on its map and must reach a floor on its mean kills. The episodes are
//! seeded, so the scores are exact; the floors sit somewhat below what each model scores
//! with the code of the commit that set them, so that a refactor that changes how the
//! shipped models play for the worse fails here (the exact play is pinned in
//! tests/sim_fingerprint.rs). They are floors, not results: raise one when a model gets
//! better, and lower one only with a reason in the commit message.
//!
//! Kills are the measure on every map: the map's score on the kiting arena and Fall of the
//! Empire, and on the 2v3 arena (a win/loss map) a finer one over a few episodes.

use qsrmicro::agents::{Agent, by_name};
use qsrmicro::game::{Command, Observation};
use qsrmicro::run::run_episode;
use qsrmicro::sim::{Scenario, episode_seed};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Episode i of every row plays `episode_seed(SEED, i)` (as `bench --seed 1001`).
const SEED: u64 = 1001;

/// (model file in `models/`, map file in `maps/`, episodes, floor on the mean kills,
/// whether the floor is above what an idle team scores). One row per shipped model: a
/// renamed model is a one-line edit here (one row a line: rustfmt leaves the table alone).
#[rustfmt::skip]
const FLOORS: &[(&str, &str, u64, f64, bool)] = &[
    ("kiting-qsr.json.gz", "kiting.json", 4, 21.0, true),
    ("kiting-metric.json.gz", "kiting.json", 4, 22.75, true),
    ("kiting-qsr-dagger.json.gz", "kiting.json", 4, 26.25, true),
    ("kiting-metric-dagger.json.gz", "kiting.json", 4, 30.25, true),
    ("kiting-enemy.json.gz", "kiting.json", 4, 28.25, true),
    ("kiting.json.gz", "kiting.json", 4, 42.75, true),
    // Learned from recorded play alone (DART traces, no expert queries).
    ("kiting-passive.json.gz", "kiting.json", 4, 35.75, true),
    // An RL policy (`qsrmicro rl`), played as `rl:PATH`.
    ("kiting-rl.json.gz", "kiting.json", 4, 42.75, true),
    ("dragoons_vs_hydralisks-qsr.json.gz", "dragoons_vs_hydralisks.json", 4, 2.5, true),
    ("dragoons_vs_hydralisks-metric.json.gz", "dragoons_vs_hydralisks.json", 4, 2.0, false),
    ("dragoons_vs_hydralisks-qsr-dagger.json.gz", "dragoons_vs_hydralisks.json", 4, 2.5, true),
    ("dragoons_vs_hydralisks-metric-dagger.json.gz", "dragoons_vs_hydralisks.json", 4, 2.5, true),
    ("dragoons_vs_hydralisks-enemy.json.gz", "dragoons_vs_hydralisks.json", 4, 2.0, false),
    ("dragoons_vs_hydralisks.json.gz", "dragoons_vs_hydralisks.json", 4, 2.5, true),
    ("dragoons_vs_hydralisks-passive.json.gz", "dragoons_vs_hydralisks.json", 4, 2.5, true),
    // One episode each on the corridors: a Fall of the Empire episode is long. An idle team
    // kills 9 there; the metric models (plain and after DAgger) kill no more on this episode.
    ("fall_of_the_empire-qsr.json.gz", "fall_of_the_empire.json", 1, 11.75, true),
    ("fall_of_the_empire-nohealth.json.gz", "fall_of_the_empire.json", 1, 11.0, true),
    ("fall_of_the_empire-metric.json.gz", "fall_of_the_empire.json", 1, 7.5, false),
    ("fall_of_the_empire-qsr-dagger.json.gz", "fall_of_the_empire.json", 1, 13.5, true),
    ("fall_of_the_empire-metric-dagger.json.gz", "fall_of_the_empire.json", 1, 7.5, false),
    ("fall_of_the_empire-handed.json.gz", "fall_of_the_empire.json", 1, 10.0, true),
    ("fall_of_the_empire.json.gz", "fall_of_the_empire.json", 1, 22.75, true),
    ("fall_of_the_empire-passive.json.gz", "fall_of_the_empire.json", 1, 15.25, true),
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn model_path(file: &str) -> PathBuf {
    root().join("models").join(file)
}

/// A team that never commands: its units only do what BW units do by themselves (fire at
/// enemies that come into range).
struct Idle;

impl Agent for Idle {
    fn name(&self) -> String {
        "idle".into()
    }
    fn act(&mut self, _: &Observation, _: &mut Vec<Command>) {}
}

/// Mean kills of player 0 over `episodes` seeded episodes of `map`, with a fresh agent
/// from `make` each episode.
fn mean_kills(map: &str, episodes: u64, make: &dyn Fn() -> Box<dyn Agent>) -> f64 {
    let s = Scenario::load(&root().join("maps").join(map)).expect("shipped map");
    let total: u32 = (0..episodes)
        .map(|i| {
            let (mut a, mut b) = (make(), by_name(s.opponent()).expect("opponent"));
            run_episode(&s, [a.as_mut(), b.as_mut()], episode_seed(SEED, i)).score[0].kills
        })
        .sum();
    total as f64 / episodes as f64
}

#[test]
fn every_shipped_model_has_a_floor() {
    let mut shipped: Vec<String> = std::fs::read_dir(root().join("models"))
        .expect("models/")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".json.gz"))
        .collect();
    shipped.sort();
    let mut listed: Vec<String> = FLOORS.iter().map(|r| r.0.to_string()).collect();
    listed.sort();
    assert_eq!(
        listed, shipped,
        "FLOORS in tests/model_play_floors.rs must list every shipped model once"
    );
}

#[test]
fn shipped_models_play_above_their_floors() {
    // The baselines, once per (map, episodes) of the table.
    let mut runs: Vec<(&str, u64)> = FLOORS.iter().map(|r| (r.1, r.2)).collect();
    runs.sort();
    runs.dedup();
    let baselines: Vec<(f64, f64)> = runs
        .par_iter()
        .map(|&(map, episodes)| {
            (
                mean_kills(map, episodes, &|| by_name("random").unwrap()),
                mean_kills(map, episodes, &|| Box::new(Idle)),
            )
        })
        .collect();
    let learned: Vec<f64> = FLOORS
        .par_iter()
        .map(|&(model, map, episodes, _, _)| {
            let kind = if model.ends_with("-rl.json.gz") {
                "rl"
            } else {
                "learned"
            };
            let spec = format!("{kind}:{}", model_path(model).display());
            // Held for the run: the model file is read once, not once per episode.
            let _keep = by_name(&spec).unwrap_or_else(|e| panic!("{model}: {e}"));
            mean_kills(map, episodes, &|| by_name(&spec).unwrap())
        })
        .collect();
    let rows: Vec<(f64, f64, f64)> = FLOORS
        .iter()
        .zip(&learned)
        .map(|(r, &l)| {
            let (random, idle) = baselines[runs.iter().position(|&k| k == (r.1, r.2)).unwrap()];
            (l, random, idle)
        })
        .collect();
    let report: String = FLOORS
        .iter()
        .zip(&rows)
        .map(|(r, m)| {
            format!(
                "{:46} floor {:5.2}: learned {:5.2}, random {:5.2}, idle {:5.2}\n",
                r.0, r.3, m.0, m.1, m.2
            )
        })
        .collect();
    println!("{report}");
    for (&(model, _, _, floor, above_idle), &(learned, random, idle)) in FLOORS.iter().zip(&rows) {
        assert!(
            learned >= floor,
            "{model} plays below its floor ({learned} < {floor}):\n{report}"
        );
        // The floor means something: a random team fails it, and an idle one too unless
        // the row says the model is no better than standing still.
        assert!(
            random < floor,
            "{model}: random passes the floor:\n{report}"
        );
        assert_eq!(
            idle < floor,
            above_idle,
            "{model}: the idle team {} the floor, the table says otherwise:\n{report}",
            if idle < floor { "fails" } else { "passes" }
        );
    }
}
