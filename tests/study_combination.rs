//! The study's choice of a model's combination in play (`study::combination`): the
//! better-playing way is kept in the model file, a tie keeps cross-validation's, and the
//! scores are those of the two ways playing the same selection episodes.

use qsrmicro::bench::{BenchOptions, run_bench_episodes};
use qsrmicro::learn::lbo::BehaviourModel;
use qsrmicro::learn::lbo::model::Combination;
use qsrmicro::run::report::{AgentResult, BenchReport};
use qsrmicro::sim::{Scenario, Scoring};
use qsrmicro::study::combination::{choose_in_play, selection_seed};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of the shipped kiting enemy-frame model (7 components, cross-validation chose
/// per class) in a scratch directory of its own.
fn scratch_model(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "qsrmicro-combination-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let m = BehaviourModel::load(&root().join("models/kiting-enemy.json.gz")).unwrap();
    assert!(m.components.len() >= 2);
    assert_eq!(m.combination, Combination::PerClass);
    let path = dir.join("kiting-enemy.json");
    m.save(&path).unwrap();
    path
}

fn kiting() -> Scenario {
    Scenario::load(&root().join("maps/kiting.json")).unwrap()
}

/// A report in which `specs[0]` (per class) scored `a` and `specs[1]` (mean) `b` kills.
fn report(specs: &[String], episodes: u32, a: f64, b: f64) -> BenchReport {
    let result = |agent: &String, score: f64| AgentResult {
        agent: agent.clone(),
        episodes,
        score_mean: score,
        score_sd: 0.0,
        win_rate: 0.0,
        win_rate_ci95: [0.0, 0.0],
        frames_mean: 0.0,
        episodes_per_second: 0.0,
        sim_frames_per_second: 0.0,
        decision_us_p50: 0.0,
        decision_us_p99: 0.0,
        decision_us_max: 0.0,
        fraction_of_expert: None,
        counters: Default::default(),
    };
    BenchReport {
        map: "kiting".into(),
        episodes,
        seed: 0,
        scoring: Scoring::Kills,
        sim_frames_per_second: 0.0,
        results: vec![result(&specs[0], a), result(&specs[1], b)],
        interrupted: false,
    }
}

#[test]
fn the_combination_that_scores_more_in_play_is_kept_in_the_model_file() {
    let path = scratch_model("kept");
    let mut asked = Vec::new();
    let c = choose_in_play(
        &path,
        &BehaviourModel::load(&path).unwrap(),
        &kiting(),
        30,
        1,
        |specs, b| {
            asked = specs.to_vec();
            assert_eq!((b.episodes, b.seed), (30, selection_seed(1)));
            Ok(report(specs, 30, 32.0, 43.5))
        },
    )
    .unwrap()
    .expect("a model of several components is measured");
    assert_eq!((c.cv, c.chosen), (Combination::PerClass, Combination::Mean));
    assert_eq!((c.per_class, c.mean, c.episodes), (32.0, 43.5, 30));
    assert_eq!(
        BehaviourModel::load(&path).unwrap().combination,
        Combination::Mean
    );
    // The two ways played are the model file itself, combined each way.
    let file = path.display().to_string();
    assert_eq!(
        asked,
        [
            format!("learned:{file}?combination=per_class"),
            format!("learned:{file}?combination=mean")
        ]
    );
}

#[test]
fn a_tie_or_an_interrupted_run_leaves_the_cross_validated_choice() {
    let path = scratch_model("tie");
    let before = std::fs::read(&path).unwrap();
    let c = choose_in_play(
        &path,
        &BehaviourModel::load(&path).unwrap(),
        &kiting(),
        10,
        1,
        |specs, _| Ok(report(specs, 10, 40.0, 40.0)),
    )
    .unwrap()
    .unwrap();
    assert_eq!(c.chosen, Combination::PerClass);
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "the file is left as it was"
    );
    // Interrupted: fewer episodes than asked are not a measurement.
    let c = choose_in_play(
        &path,
        &BehaviourModel::load(&path).unwrap(),
        &kiting(),
        10,
        1,
        |specs, _| Ok(report(specs, 4, 10.0, 50.0)),
    )
    .unwrap();
    assert!(c.is_none());
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn the_scores_are_the_two_ways_playing_the_selection_episodes() {
    let path = scratch_model("play");
    let s = kiting();
    let stop = AtomicBool::new(false);
    let bench = |specs: &[String], b: &BenchOptions| Ok(run_bench_episodes(&s, specs, b, &stop)?.0);
    let c = choose_in_play(
        &path,
        &BehaviourModel::load(&path).unwrap(),
        &s,
        3,
        7,
        bench,
    )
    .unwrap()
    .unwrap();
    // The shipped file, per class as cross-validation chose, on the same episodes.
    let shipped = format!(
        "learned:{}",
        root().join("models/kiting-enemy.json.gz").display()
    );
    let b = BenchOptions {
        episodes: 3,
        seed: selection_seed(7),
        progress: false,
        parallel: true,
        clock: qsrmicro::agents::timed::DecisionClock::Wall,
    };
    // And a file whose own combination is the mean plays as `?combination=mean` did.
    let mean_file = path.with_file_name("as-mean.json");
    BehaviourModel {
        combination: Combination::Mean,
        ..BehaviourModel::load(&path).unwrap()
    }
    .save(&mean_file)
    .unwrap();
    let mean = format!("learned:{}", mean_file.display());
    let (r, _) = run_bench_episodes(&s, &[shipped, mean], &b, &stop).unwrap();
    assert_eq!(c.per_class, r.results[0].score_mean);
    assert_eq!(c.mean, r.results[1].score_mean);
    assert!(c.per_class > 0.0 && c.mean > 0.0, "both ways kill: {c:?}");
    let kept = BehaviourModel::load(&path).unwrap().combination;
    assert_eq!(
        kept,
        if c.mean > c.per_class {
            Combination::Mean
        } else {
            Combination::PerClass
        }
    );
}

#[test]
fn an_unknown_combination_in_an_agent_spec_is_refused_by_name() {
    let spec = format!(
        "learned:{}?combination=max",
        root().join("models/kiting-enemy.json.gz").display()
    );
    let e = qsrmicro::agents::by_name(&spec).err().expect("refused");
    assert!(
        e.to_string()
            .contains("combination = `max`: expected per_class or mean"),
        "{e}"
    );
    let spec = spec.replace("combination=max", "combinaton=mean");
    let e = qsrmicro::agents::by_name(&spec).err().expect("refused");
    assert!(e.to_string().contains("combination=per_class|mean"), "{e}");
}
