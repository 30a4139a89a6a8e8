//! Probe of QSR vs metric for C4.5 on a trace: fixed representations, 10-fold CV by episode on
//! the search's rows; prints accuracy, R_K, and the accuracy of the action kind alone
//! (attack / move / idle) and of the move direction given a correct move.
//! `cargo bench --bench lbo_probe -- TRACE` (a measurement program, not a criterion bench).

use qsrmicro::learn::lbo::LearnerParams;
use qsrmicro::learn::lbo::features::{ReprKind, StateSpec};
use qsrmicro::learn::lbo::labels::{ActionKind, ActionSpec};
use qsrmicro::learn::lbo::observed::Observed;
use qsrmicro::learn::lbo::search_cv::{Folds, cross_validate};
use qsrmicro::qsr::{Config, RingConfig, StarConfig};

fn main() -> anyhow::Result<()> {
    // `cargo bench` passes `--bench`; the trace is the first other argument.
    let path = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with("--"))
        .expect("usage: cargo bench --bench lbo_probe -- TRACE");
    let data = Observed::from_traces(&[path])?;
    let vocab = data.vocab(&ActionSpec::default());
    let rows = data.rows(12_000);
    let names = vocab.names();
    let regions = data.regions().to_vec();
    let base = StateSpec {
        regions: regions.clone(),
        ..StateSpec::default()
    };
    let folds = Folds::new(&data.table(&base, &vocab, &rows), names.clone(), 10, 1);
    let learner = LearnerParams::default_for("c45").unwrap();
    let q = |f: &dyn Fn(&mut Config)| {
        let mut c = Config::default();
        f(&mut c);
        c
    };
    let specs: Vec<(&str, StateSpec)> = vec![
        ("qsr default", base.clone()),
        // `qsr::Config::default()`: the default state without own motion (the rows below
        // build on it; `StateSpec::default()`, above, has motion on).
        (
            "qsr without motion",
            StateSpec {
                qsr: q(&|_| {}),
                ..base.clone()
            },
        ),
        (
            "qsr no regions",
            StateSpec {
                regions: vec![],
                ..base.clone()
            },
        ),
        (
            "qsr rings 32x8",
            StateSpec {
                qsr: q(&|c| {
                    c.ring = RingConfig {
                        width: 32,
                        count: 8,
                    }
                }),
                ..base.clone()
            },
        ),
        (
            "qsr star 16 rings 32x8",
            StateSpec {
                qsr: q(&|c| {
                    c.ring = RingConfig {
                        width: 32,
                        count: 8,
                    };
                    c.star = StarConfig::Sectors(16);
                }),
                ..base.clone()
            },
        ),
        (
            "qsr star 32 rings 16x16",
            StateSpec {
                qsr: q(&|c| {
                    c.ring = RingConfig {
                        width: 16,
                        count: 12,
                    };
                    c.star = StarConfig::Sectors(32);
                }),
                ..base.clone()
            },
        ),
        (
            "qsr +count k_enemies 4",
            StateSpec {
                qsr: q(&|c| {
                    c.calculi.set("count", true);
                    c.k_enemies = 4;
                }),
                ..base.clone()
            },
        ),
        (
            "qsr +motion",
            StateSpec {
                qsr: q(&|c| c.calculi.set("motion", true)),
                ..base.clone()
            },
        ),
        (
            "qsr +motion star 16 rings 32x8",
            StateSpec {
                qsr: q(&|c| {
                    c.calculi.set("motion", true);
                    c.ring = RingConfig {
                        width: 32,
                        count: 8,
                    };
                    c.star = StarConfig::Sectors(16);
                }),
                ..base.clone()
            },
        ),
        (
            "metric default",
            StateSpec {
                kind: ReprKind::Metric,
                ..base.clone()
            },
        ),
        (
            "metric no regions",
            StateSpec {
                kind: ReprKind::Metric,
                regions: vec![],
                ..base.clone()
            },
        ),
    ];
    let kind_of: Vec<ActionKind> = vocab.labels.iter().map(|l| l.kind).collect();
    println!("| representation | features | acc | R_K | kind acc | attack MCC(kind) |");
    println!("|---|---|---|---|---|---|");
    let mut runs: Vec<(String, StateSpec, bool)> = specs
        .into_iter()
        .map(|(n, s)| (n.to_string(), s, false))
        .collect();
    for (n, s) in [
        (
            "metric without own velocity",
            StateSpec {
                kind: ReprKind::Metric,
                ..base.clone()
            },
        ),
        (
            "metric without own velocity and regions",
            StateSpec {
                kind: ReprKind::Metric,
                regions: vec![],
                ..base.clone()
            },
        ),
    ] {
        runs.push((n.to_string(), s, true));
    }
    for (name, s, no_velocity) in runs {
        let mut t = data.table(&s, &vocab, &rows);
        if no_velocity {
            let keep: Vec<usize> = (0..t.width())
                .filter(|&f| {
                    !t.features[f].name.ends_with("own.vx")
                        && !t.features[f].name.ends_with("own.vy")
                })
                .collect();
            let w = t.width();
            t.x = (0..t.len())
                .flat_map(|r| keep.iter().map(move |&f| r * w + f))
                .map(|i| t.x[i])
                .collect();
            t.features = keep.iter().map(|&f| t.features[f].clone()).collect();
        }
        let d = t.to_dataset(names.clone())?;
        let conf = cross_validate(&t, &d, &learner, &folds)?;
        let k = vocab.len();
        let (mut kind_ok, mut n) = (0.0, 0.0);
        let (mut tp, mut fp, mut fn_, mut tn) = (0.0, 0.0, 0.0, 0.0);
        for a in 0..k {
            for b in 0..k {
                let c = conf.get(a, b);
                n += c;
                if kind_of[a] == kind_of[b] {
                    kind_ok += c;
                }
                let (ta, pb) = (
                    kind_of[a] == ActionKind::Attack,
                    kind_of[b] == ActionKind::Attack,
                );
                match (ta, pb) {
                    (true, true) => tp += c,
                    (false, true) => fp += c,
                    (true, false) => fn_ += c,
                    (false, false) => tn += c,
                }
            }
        }
        let mcc = (tp * tn - fp * fn_) / ((tp + fp) * (tp + fn_) * (tn + fp) * (tn + fn_)).sqrt();
        println!(
            "| {name} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
            t.width(),
            conf.accuracy(),
            conf.r_k(),
            kind_ok / n,
            mcc
        );
    }
    Ok(())
}
