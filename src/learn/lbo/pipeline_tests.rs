//! The pipeline on toy traces: data set shapes, search, model round trip.

use super::*;
use crate::trace::read_trace;

fn toy(episodes: u32) -> Observed {
    // One file per call: tests asking for the same number of episodes run in parallel, and
    // one writing the file while another reads it tore it (a dropped episode).
    static CALLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "qsrmicro-lbo-{}-{episodes}-{call}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("toy.jsonl.gz");
    toy_world::write_trace(&p, episodes, 100, 300).unwrap();
    let o = Observed::from_traces(&[&p]).unwrap();
    assert_eq!(o.sources.len(), 1);
    assert_eq!(o.sources[0].episodes, episodes);
    assert_eq!(read_trace(&p).unwrap().episodes.len(), episodes as usize);
    // Provenance: the file's FNV-1a (streamed) equals the hash of its bytes.
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(
        o.sources[0].fnv1a64,
        format!("{:016x}", observed::fnv1a64(&bytes))
    );
    assert_eq!(observed::fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c); // the published test vector
    o
}

#[test]
fn data_sets_have_one_row_per_unit_and_labelled_frame_grouped_by_episode() {
    let o = toy(6);
    assert_eq!(o.episodes, 6);
    let vocab = o.vocab(&ActionSpec::default());
    let kinds: std::collections::HashSet<_> = vocab.labels.iter().map(|l| l.kind).collect();
    assert!(kinds.contains(&ActionKind::Attack) && kinds.contains(&ActionKind::Move));
    assert!(kinds.contains(&ActionKind::Idle));
    let rows = o.rows(0);
    // Every episode's last frame has no label; all others do (one unit per frame).
    assert_eq!(rows.len(), o.samples.len() - 6);
    let spec = StateSpec {
        window: 3,
        ..StateSpec::default()
    };
    let t = o.table(&spec, &vocab, &rows);
    assert_eq!(t.width(), spec.width());
    assert_eq!(t.x.len(), rows.len() * spec.width());
    assert_eq!(t.len(), rows.len());
    assert!(t.y.iter().all(|&y| (y as usize) < vocab.len()));
    let mut g = t.groups.clone();
    g.dedup();
    assert_eq!(g, (0..6).collect::<Vec<_>>());
    // The window: frame t-1's features are the previous sample's current features.
    let fw = spec.frame_width();
    let r = 10;
    let prev = o.samples[rows[r] as usize].prev;
    assert_eq!(prev, rows[r - 1]);
    assert_eq!(&t.row(r)[fw..2 * fw], &t.row(r - 1)[..fw]);
    // The same rows as a learn::Dataset, for the reference learners.
    let d = t.to_dataset(vocab.names()).unwrap();
    assert_eq!(
        (d.num_rows(), d.num_attributes(), d.num_classes()),
        (t.len(), t.width(), vocab.len())
    );
    assert_eq!(d.labels(), &t.y[..]);
    assert_eq!(d.groups().unwrap(), &t.groups[..]);
    // Thinning keeps a regular stride.
    let few = o.rows(100);
    assert!(few.len() <= 100 && few.len() >= 90);
}

#[test]
fn tables_from_shared_frame_encodings_equal_the_encoded_tables() {
    let o = toy(3);
    let vocab = o.vocab(&ActionSpec::default());
    let rows: Vec<u32> = o.rows(0).into_iter().step_by(3).collect();
    let mut state = StateSpec::default();
    state.qsr.calculi.set("reach", true);
    let frames = o.frames(&state, &rows, 5);
    for window in 0..=5 {
        let s = StateSpec {
            window,
            ..state.clone()
        };
        assert_eq!(
            o.table_from(&frames, &s, &vocab, &rows),
            o.table(&s, &vocab, &rows),
            "window {window}"
        );
    }
}

#[test]
fn candidates_pruned_from_one_growth_score_as_each_scored_alone() {
    // Candidates of one table and minimum leaf size that differ in the pruning factor
    // share each fold's grown tree in the search: their scores must be the ones each
    // gets on its own.
    let o = toy(6);
    let vocab = o.vocab(&ActionSpec::default());
    let names = vocab.names();
    let rows = o.rows(0);
    let labels = o.table(&StateSpec::default(), &vocab, &rows);
    let folds = search_cv::Folds::new(&labels, names.clone(), 3, 1);
    let cs: Vec<search::Candidate> = [0.05f32, 0.25, 0.5]
        .iter()
        .map(|&cf| search::Candidate {
            state: StateSpec::default(),
            learner: LearnerParams::C45 { cf, min_obj: 2 },
        })
        .collect();
    let e = search::Encoded::new(&o, &vocab, &names, &rows, &cs[0], None).unwrap();
    let refs: Vec<&search::Candidate> = cs.iter().collect();
    let together =
        search::evaluate_encoded_cfs(&e, &vocab, &refs, &folds, 0.02, &[4, 5, 6]).unwrap();
    let alone: Vec<search::Evaluated> = cs
        .iter()
        .enumerate()
        .map(|(i, c)| search::evaluate(&o, &vocab, &names, &rows, c, &folds, 0.02, 4 + i).unwrap())
        .collect();
    assert_eq!(together, alone);
}

#[test]
fn search_improves_on_its_first_sample_and_repeats_for_a_seed() {
    let o = toy(12);
    let vocab = o.vocab(&ActionSpec::default());
    let cfg = SearchConfig {
        iterations: 24,
        folds: 4,
        seed: 5,
        max_rows: 3000,
        inner: 6,
        ..SearchConfig::default()
    };
    let a = search(&o, &vocab, &cfg).unwrap();
    let first = a.first.as_ref().unwrap();
    let best = a.best.as_ref().unwrap();
    assert_eq!(a.iterations_done, 24);
    assert!(best.score >= first.score);
    assert!(best.r_k > 0.3, "best R_K {}", best.r_k);
    // Bit-for-bit the same result for the same seed (timing aside).
    let mut b = search(&o, &vocab, &cfg).unwrap();
    b.seconds = a.seconds;
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let c = search(&o, &vocab, &SearchConfig { seed: 6, ..cfg }).unwrap();
    assert_ne!(
        serde_json::to_string(&c.best).unwrap(),
        serde_json::to_string(&a.best).unwrap()
    );
}

#[test]
fn models_round_trip_predict_and_reject_bad_files() {
    let o = toy(8);
    let vocab = o.vocab(&ActionSpec::default());
    let cfg = SearchConfig {
        iterations: 6,
        folds: 3,
        max_rows: 2000,
        inner: 3,
        ..SearchConfig::default()
    };
    let res = search(&o, &vocab, &cfg).unwrap();
    let rows = o.rows(0);
    let m = build_model(&o, &res, &rows, res.iterations_done).unwrap();
    assert!(
        m.provenance.cv_accuracy > 0.5,
        "{}",
        m.provenance.cv_accuracy
    );
    let dir = std::env::temp_dir().join(format!("qsrmicro-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("m.json");
    m.save(&p).unwrap();
    let back = BehaviourModel::load(&p).unwrap();
    // The classifiers come back equal; the f64 scores within rounding.
    assert_eq!(back.components, m.components);
    assert_eq!(back.class_component, m.class_component);
    assert_eq!(back.actions, m.actions);
    assert!((back.provenance.cv_r_k - m.provenance.cv_r_k).abs() < 1e-12);

    // predict() through a unit history agrees with the table the model was fitted on.
    let mut s = m.scratch();
    let mut agree = 0;
    let mut h = UnitHistory::default();
    let (mut n, mut ep) = (0, u32::MAX);
    for &i in rows.iter().take(500) {
        let smp = &o.samples[i as usize];
        if smp.group != ep {
            h.clear();
            ep = smp.group;
        }
        h.push(smp.view);
        let (a, conf) = m.predict(&h, &mut s);
        assert!((0.0..=1.0).contains(&conf));
        let truth = vocab.spec.qsr(smp.action.as_ref().unwrap());
        agree += (a == truth) as usize;
        n += 1;
    }
    assert!(agree as f64 / n as f64 > 0.6, "{agree}/{n}");
    let text = explain::explain(&m, 10);
    assert!(text.contains("answers:"), "{text}");

    // Wrong version, not a model, truncated, inconsistent.
    let json = std::fs::read_to_string(&p).unwrap();
    std::fs::write(
        &p,
        json.replacen(
            &format!("\"version\":{}", super::model::MODEL_VERSION),
            "\"version\":99",
            1,
        ),
    )
    .unwrap();
    let e = BehaviourModel::load(&p).unwrap_err().to_string();
    assert!(e.contains("version 99") && e.contains("m.json"), "{e}");
    std::fs::write(&p, &json[..json.len() / 2]).unwrap();
    let e = BehaviourModel::load(&p).unwrap_err().to_string();
    assert!(e.contains("corrupt"), "{e}");
    std::fs::write(&p, "{\"format\":\"qsrmicro-trace\"}").unwrap();
    assert!(
        BehaviourModel::load(&p)
            .unwrap_err()
            .to_string()
            .contains("not a qsrmicro model")
    );
    let mut bad = m.clone();
    bad.class_component[0] = 40;
    bad.save(&p).unwrap();
    let e = BehaviourModel::load(&p).unwrap_err().to_string();
    assert!(e.contains("inconsistent"), "{e}");
}

#[test]
fn build_model_measures_the_combinations_and_refit_on_reproduces_its_fit() {
    let o = toy(8);
    let vocab = o.vocab(&ActionSpec::default());
    let cfg = SearchConfig {
        iterations: 8,
        folds: 3,
        max_rows: 2000,
        inner: 3,
        ..SearchConfig::default()
    };
    let res = search(&o, &vocab, &cfg).unwrap();
    let rows = o.rows(1500);
    let m = build_model(&o, &res, &rows, res.iterations_done).unwrap();
    let names: Vec<&str> = m
        .provenance
        .combinations
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["per_class", "single", "mean"]);
    // The model keeps the best-measured combination and reports its scores.
    let best = m
        .provenance
        .combinations
        .iter()
        .map(|c| c.r_k)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(m.provenance.cv_r_k, best);
    assert!(
        m.components.iter().all(|c| !c.classes.is_empty())
            || m.combination == model::Combination::Mean
    );
    // Refitting on the same rows gives the same classifiers (the fit is deterministic).
    let again = m.refit_on(&o, &rows).unwrap();
    assert_eq!(again.components, m.components);
    assert_eq!(again.class_component, m.class_component);
    assert_eq!(again.combination, m.combination);
    // On fewer rows the classifiers change but the representations stay.
    let fewer = m.refit_on(&o, &o.rows(300)).unwrap();
    assert_ne!(fewer.components, m.components);
    for (a, b) in fewer.components.iter().zip(&m.components) {
        assert_eq!((&a.state, &a.learner), (&b.state, &b.learner));
    }
}

#[test]
fn model_files_without_the_combination_fields_load_as_per_class() {
    let o = toy(6);
    let vocab = o.vocab(&ActionSpec::default());
    let cfg = SearchConfig {
        iterations: 4,
        folds: 3,
        max_rows: 1500,
        inner: 2,
        ..SearchConfig::default()
    };
    let res = search(&o, &vocab, &cfg).unwrap();
    let m = build_model(&o, &res, &o.rows(1000), res.iterations_done).unwrap();
    let mut v = serde_json::to_value(&m).unwrap();
    v.as_object_mut().unwrap().remove("combination");
    v["provenance"]
        .as_object_mut()
        .unwrap()
        .remove("combinations");
    let dir = std::env::temp_dir().join(format!("qsrmicro-model-old-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("old.json");
    std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
    let back = BehaviourModel::load(&p).unwrap();
    assert_eq!(back.combination, model::Combination::PerClass);
    assert!(back.provenance.combinations.is_empty());
    assert_eq!(back.components, m.components);
}

#[test]
fn frames_inside_an_attack_animation_have_no_label_but_stay_as_history() {
    let dir = std::env::temp_dir().join(format!("qsrmicro-lbo-anim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("toy.jsonl.gz");
    toy_world::write_trace(&p, 2, 100, 300).unwrap();
    let from_orders = read_trace(&p).unwrap();
    // The same frames labelled from their commands, as a DAgger trace is.
    let mut from_commands = from_orders.clone();
    from_commands.header.labels = Some(labels::LABELS_COMMANDS.into());
    for plain in [from_orders, from_commands] {
        firing_frames_are_unlabelled(&plain);
    }
}

fn firing_frames_are_unlabelled(plain: &crate::trace::Trace) {
    let mut firing = plain.clone();
    let mut marked = std::collections::HashSet::new();
    for f in &mut firing.episodes[0].frames[10..16] {
        for u in &mut f.obs.own {
            u.attacking = true;
            marked.insert((f.obs.frame, u.id));
        }
    }
    assert!(!marked.is_empty());
    let a = Observed::from_loaded(std::slice::from_ref(plain));
    let b = Observed::from_loaded(std::slice::from_ref(&firing));
    assert_eq!(a.samples.len(), b.samples.len());
    let mut dropped = 0;
    for (x, y) in a.samples.iter().zip(&b.samples) {
        // The history links are unchanged: the next frames' windows still see these frames.
        assert_eq!(x.prev, y.prev);
        if y.group == 0 && marked.contains(&(y.frame, y.unit)) {
            assert!(
                y.action.is_none(),
                "frame {}: labelled while firing",
                y.frame
            );
            dropped += x.action.is_some() as usize;
        } else {
            assert_eq!(x.action, y.action, "frame {}", y.frame);
        }
    }
    assert_eq!(dropped, marked.len());
    assert_eq!(a.rows(0).len() - b.rows(0).len(), marked.len());
}
