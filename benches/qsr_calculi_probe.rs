//! Probe of the QSR calculi on a trace: cross-validated C4.5 (5 folds by episode, the
//! search's 12 000 rows, attack labels with 3 health bins as `reproduce` trains them) of the
//! default QSR representation with each of the reach, timing and landmark calculi added,
//! and of the metric baseline; optionally writes a single-tree model of one of them for
//! `bench`.
//! `cargo bench --bench qsr_calculi_probe -- TRACE [VARIANT OUT.json]` (a measurement
//! program, not a criterion bench).

use qsrmicro::learn::lbo::LearnerParams;
use qsrmicro::learn::lbo::build_model;
use qsrmicro::learn::lbo::features::{ReprKind, StateSpec};
use qsrmicro::learn::lbo::labels::ActionSpec;
use qsrmicro::learn::lbo::observed::Observed;
use qsrmicro::learn::lbo::search::{Candidate, SearchResult, evaluate};
use qsrmicro::learn::lbo::search_cv::Folds;

/// The variants: a name and what it switches on over the default representation.
fn variants(base: &StateSpec) -> Vec<(String, StateSpec)> {
    let with = |f: &dyn Fn(&mut StateSpec)| {
        let mut s = base.clone();
        f(&mut s);
        s
    };
    vec![
        ("default".into(), base.clone()),
        ("metric".into(), with(&|s| s.kind = ReprKind::Metric)),
        ("reach".into(), with(&|s| s.qsr.calculi.set("reach", true))),
        (
            "timing".into(),
            with(&|s| s.qsr.calculi.set("timing", true)),
        ),
        (
            "landmarks".into(),
            with(&|s| s.qsr.calculi.set("landmarks", true)),
        ),
        (
            "shields".into(),
            with(&|s| s.qsr.calculi.set("shields", true)),
        ),
        (
            "health_cmp".into(),
            with(&|s| s.qsr.calculi.set("health_cmp", true)),
        ),
        (
            "health_cmp+landmarks".into(),
            with(&|s| {
                s.qsr.calculi.set("health_cmp", true);
                s.qsr.calculi.set("landmarks", true);
            }),
        ),
        (
            "reach+landmarks".into(),
            with(&|s| {
                s.qsr.calculi.set("reach", true);
                s.qsr.calculi.set("landmarks", true);
            }),
        ),
        (
            "landmarks+shields".into(),
            with(&|s| {
                s.qsr.calculi.set("landmarks", true);
                s.qsr.calculi.set("shields", true);
            }),
        ),
        (
            "all+shields".into(),
            with(&|s| {
                s.qsr.calculi.set("reach", true);
                s.qsr.calculi.set("timing", true);
                s.qsr.calculi.set("landmarks", true);
                s.qsr.calculi.set("shields", true);
            }),
        ),
        (
            "reach+timing".into(),
            with(&|s| {
                s.qsr.calculi.set("reach", true);
                s.qsr.calculi.set("timing", true);
            }),
        ),
        (
            "fine".into(),
            with(&|s| {
                s.qsr.star = qsrmicro::qsr::StarConfig::Sectors(16);
                s.qsr.ring = qsrmicro::qsr::RingConfig {
                    width: 32,
                    count: 8,
                };
            }),
        ),
        (
            "fine+all".into(),
            with(&|s| {
                s.qsr.star = qsrmicro::qsr::StarConfig::Sectors(16);
                s.qsr.ring = qsrmicro::qsr::RingConfig {
                    width: 32,
                    count: 8,
                };
                s.qsr.calculi.set("reach", true);
                s.qsr.calculi.set("timing", true);
                s.qsr.calculi.set("landmarks", true);
            }),
        ),
        (
            "all".into(),
            with(&|s| {
                s.qsr.calculi.set("reach", true);
                s.qsr.calculi.set("timing", true);
                s.qsr.calculi.set("landmarks", true);
            }),
        ),
    ]
}

fn main() -> anyhow::Result<()> {
    // `cargo bench` passes `--bench`; skip it.
    let mut args = std::env::args().skip(1).filter(|a| !a.starts_with("--"));
    let path = args
        .next()
        .expect("usage: qsr_calculi_probe TRACE [VARIANT OUT.json]");
    let only = args.next();
    let out = args.next();
    let data = Observed::from_traces(&[path])?;
    let spec = ActionSpec {
        health_bins: 3,
        ..ActionSpec::default()
    };
    let vocab = data.vocab(&spec);
    let rows = data.rows(12_000);
    let names = vocab.names();
    let base = StateSpec {
        regions: data.regions().to_vec(),
        ..StateSpec::default()
    };
    let labels = data.table(
        &StateSpec {
            window: 0,
            ..StateSpec::default()
        },
        &vocab,
        &rows,
    );
    let folds = Folds::new(&labels, names.clone(), 5, 1);
    let learner = LearnerParams::default_for("c45").expect("c45");
    for (name, state) in variants(&base) {
        if only.as_ref().is_some_and(|o| o != &name) {
            continue;
        }
        let c = Candidate {
            state,
            learner: learner.clone(),
        };
        let e = evaluate(&data, &vocab, &names, &rows, &c, &folds, 0.02, 0)?;
        println!(
            "{name:14} features {:4} accuracy {:.3} R_K {:.3}",
            c.state.frame_features().len(),
            e.accuracy,
            e.r_k
        );
        if let Some(out) = &out {
            let res = SearchResult {
                learner: "c45".into(),
                kind: c.state.kind,
                seed: 1,
                folds: 5,
                penalty: 0.02,
                max_rows: 12_000,
                rows: rows.len(),
                vocab: vocab.clone(),
                iterations_done: 1,
                seconds: 0.0,
                first: Some(e.clone()),
                best: Some(e),
                best_per_class: vec![None; vocab.len()],
            };
            let model =
                build_model(&data, &res, &data.rows(50_000), 1).map_err(anyhow::Error::msg)?;
            model.save(std::path::Path::new(out))?;
            println!("wrote {out}");
        }
    }
    Ok(())
}
