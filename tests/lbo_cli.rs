//! The learning-by-observation commands end to end through the CLI: record expert play on
//! a benchmark map, append to the trace, train a model, explain it, export ARFF, and get
//! clear errors for bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn qsrmicro(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run qsrmicro");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qsrmicro-lbo-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn record_train_explain_export() {
    let map = "maps/dragoons_vs_hydralisks.json";
    let trace = tmp("dvh.jsonl.gz");
    let (ok, out, err) = qsrmicro(&[
        "record",
        "--map",
        map,
        "--agent",
        "expert",
        "--episodes",
        "3",
        "--seed",
        "4",
        "--out",
        s(&trace),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("holds 3 episodes"), "{out}");
    // Appending numbers the new episode on; its seed is bench's seed of episode 3.
    let (ok, out, err) = qsrmicro(&[
        "record",
        "--map",
        map,
        "--agent",
        "expert",
        "--episodes",
        "1",
        "--seed",
        "4",
        "--out",
        s(&trace),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("holds 4 episodes"), "{out}");
    let t = qsrmicro::trace::read_trace(&trace).unwrap();
    assert_eq!(t.episodes.len(), 4);
    assert_eq!(t.episodes[3].seed, qsrmicro::sim::episode_seed(4, 3));
    // A trace of another agent cannot be appended to.
    let (ok, _, err) = qsrmicro(&[
        "record",
        "--map",
        map,
        "--agent",
        "random",
        "--episodes",
        "1",
        "--out",
        s(&trace),
    ]);
    assert!(!ok && err.contains("cannot append"), "{err}");

    let model = tmp("models/dvh.json");
    let (ok, out, err) = qsrmicro(&[
        "train",
        "--traces",
        s(&trace),
        "--out",
        s(&model),
        "--search-iterations",
        "4",
        "--folds",
        "2",
        "--max-rows",
        "1500",
        "--final-rows",
        "3000",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("R_K"), "{out}");
    assert!(model.with_extension("search.json").exists());
    let m = qsrmicro::learn::lbo::BehaviourModel::load(&model).unwrap();
    assert_eq!(m.provenance.episodes, 4);
    assert_eq!(m.provenance.traces.len(), 1);
    assert!(
        m.provenance.cv_accuracy > 0.3,
        "{}",
        m.provenance.cv_accuracy
    );

    // The search checkpoint alone rebuilds the model (what an interrupted search keeps).
    let ckpt = model.with_extension("search.json");
    let rebuilt = tmp("models/rebuilt.json");
    let (ok, _, err) = qsrmicro(&[
        "train",
        "--traces",
        s(&trace),
        "--out",
        s(&rebuilt),
        "--from-search",
        s(&ckpt),
        "--final-rows",
        "3000",
    ]);
    assert!(ok, "{err}");
    let r = qsrmicro::learn::lbo::BehaviourModel::load(&rebuilt).unwrap();
    assert_eq!(r.components, m.components);

    let (ok, out, err) = qsrmicro(&["explain", s(&model)]);
    assert!(ok, "{err}");
    assert!(out.contains("answers:") && out.contains(" when "), "{out}");

    let arff = tmp("dvh.arff");
    let (ok, out, err) = qsrmicro(&[
        "export",
        "--traces",
        s(&trace),
        "--format",
        "arff",
        "--out",
        s(&arff),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&arff).unwrap();
    assert!(text.contains("@relation dragoons_vs_hydralisks-expert"));
    assert!(text.contains("@attribute action {"));
    // Weka could read it back: the project's own ARFF reader does, and it holds the
    // trace: one row per labelled own unit per frame (no thinning without --max-rows),
    // the episode, the default representation's features and the action, every episode.
    let ds = qsrmicro::learn::arff::read_arff(&arff).unwrap();
    let data = qsrmicro::learn::lbo::Observed::from_traces(&[&trace]).unwrap();
    let labelled = data.samples.iter().filter(|x| x.action.is_some()).count();
    let unit_frames: usize = t
        .episodes
        .iter()
        .flat_map(|e| &e.frames)
        .map(|f| f.obs.own.len())
        .sum();
    assert!(
        labelled > 100 && labelled <= unit_frames,
        "{labelled} of {unit_frames}"
    );
    assert_eq!(ds.num_rows(), labelled);
    let width = qsrmicro::learn::lbo::StateSpec::default().width();
    // The episode and the features; the action is the class.
    assert_eq!(ds.num_attributes(), width + 1);
    assert_eq!(ds.attribute(0).name, "episode");
    assert_eq!(ds.class_name(), "action");
    // `export` labels as `train` does by default (the shipped models' labels).
    let vocab = data.vocab(&qsrmicro::learn::lbo::train::default_actions());
    assert_eq!(ds.num_classes(), vocab.labels.len());
    let episodes: std::collections::BTreeSet<u64> = (0..ds.num_rows())
        .map(|r| ds.numeric(0, r).unwrap() as u64)
        .collect();
    assert_eq!(episodes.len(), t.episodes.len(), "{episodes:?}");
    assert!(
        out.contains(&format!("wrote {labelled} rows × {} attributes", width + 2)),
        "{out}"
    );

    // A corrupt model is an error naming the file, not a panic.
    std::fs::write(&model, "{\"format\":\"qsrmicro-model\",\"version\":1,").unwrap();
    let (ok, _, err) = qsrmicro(&["explain", s(&model)]);
    assert!(
        !ok && err.contains("dvh.json") && err.contains("corrupt"),
        "{err}"
    );
    let (ok, _, err) = qsrmicro(&[
        "train",
        "--traces",
        "/nonexistent.jsonl",
        "--out",
        s(&model),
    ]);
    assert!(!ok && err.contains("/nonexistent.jsonl"), "{err}");
}

#[test]
fn explain_reads_the_shipped_gzip_models_and_names_a_bad_one() {
    let (ok, out, err) = qsrmicro(&["explain", "models/kiting.json.gz", "--max-rules", "3"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("component 0: qsr representation (enemy frame,") && out.contains(" when "),
        "{out}"
    );
    // Not gzip, though named so: the error names the file and says what is wrong.
    let bad = tmp("bad.json.gz");
    std::fs::write(&bad, b"{\"format\": \"qsrmicro-model\"}").unwrap();
    let (ok, _, err) = qsrmicro(&["explain", s(&bad)]);
    assert!(!ok);
    assert!(
        err.contains(s(&bad)) && err.contains("not a gzip file"),
        "{err}"
    );
}
