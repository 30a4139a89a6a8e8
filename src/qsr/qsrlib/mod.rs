//! The QSRlib-compatible mode: QSRlib's CSV traces in, one JSON line per relation out
//! (`{"t": 1.0, "between": ["o1", "o2"], "qsr": {"rcc5": "dr"}}`), for rcc5, rcc8,
//! cardir, argd, mos, qtcbs, qtccs and qtcbcs with QSRlib's `dynamic_args`
//! (quantisation_factor, qsrs_for in the `for_all_qsrs` and per-QSR namespaces — the
//! per-QSR one wins —, validate, no_collapse, distance_threshold).
//!
//! QSRlib's conventions hold here, not StarCraft's: the y axis points **up**, and
//! `between: [o1, o2]` is the relation of o1 with respect to o2.

pub mod args;
pub mod csv;
pub mod qtc;

use crate::qsr::qtc as qtc_calc;
use crate::qsr::rcc::Rcc8;
use crate::qsr::ring::Argd;
use crate::qsr::{cardir, mos};
pub use args::{DynamicArgs, QtcParams};
pub use csv::{ObjectState, Trace};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Errors of the QSRlib mode; each names the file and line, or the argument field.
#[derive(Debug, thiserror::Error)]
pub enum QsrlibError {
    #[error("{file} line {line}: {msg}")]
    Csv {
        file: String,
        line: usize,
        msg: String,
    },
    #[error("dynamic_args `{field}`: {msg}")]
    Args { field: String, msg: String },
    #[error(
        "unknown qsr `{0}`: expected one of rcc5, rcc8, cardir, argd, mos, qtcbs, qtccs, qtcbcs"
    )]
    UnknownQsr(String),
    #[error("{qsr}: {msg}")]
    Input { qsr: &'static str, msg: String },
    #[error("{path}: {err}")]
    Io { path: String, err: std::io::Error },
}

/// The QSRs of the compatible mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Qsr {
    Rcc5,
    Rcc8,
    Cardir,
    Argd,
    Mos,
    Qtcbs,
    Qtccs,
    Qtcbcs,
}

impl Qsr {
    pub const ALL: [Qsr; 8] = [
        Qsr::Rcc5,
        Qsr::Rcc8,
        Qsr::Cardir,
        Qsr::Argd,
        Qsr::Mos,
        Qsr::Qtcbs,
        Qsr::Qtccs,
        Qsr::Qtcbcs,
    ];

    /// QSRlib's name (its `which_qsr`).
    pub fn name(self) -> &'static str {
        match self {
            Qsr::Rcc5 => "rcc5",
            Qsr::Rcc8 => "rcc8",
            Qsr::Cardir => "cardir",
            Qsr::Argd => "argd",
            Qsr::Mos => "mos",
            Qsr::Qtcbs => "qtcbs",
            Qsr::Qtccs => "qtccs",
            Qsr::Qtcbcs => "qtcbcs",
        }
    }
}

impl std::str::FromStr for Qsr {
    type Err = QsrlibError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Qsr::ALL
            .into_iter()
            .find(|q| q.name() == s)
            .ok_or_else(|| QsrlibError::UnknownQsr(s.to_string()))
    }
}

/// One computed relation, as QSRlib reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Relation {
    /// Time stamp.
    pub t: f64,
    /// Object names: `[o1]` for monadic QSRs, `[o1, o2]` (o1 relative to o2) for dyadic.
    pub between: Vec<String>,
    /// {qsr name: value}.
    pub qsr: std::collections::BTreeMap<String, String>,
}

impl Relation {
    fn new(t: f64, between: &[String], qsr: Qsr, value: String) -> Self {
        let mut m = std::collections::BTreeMap::new();
        m.insert(qsr.name().to_string(), value);
        Relation {
            t,
            between: between.to_vec(),
            qsr: m,
        }
    }

    /// The value of the relation.
    pub fn value(&self) -> &str {
        self.qsr.values().next().map_or("", String::as_str)
    }
}

/// Reads `input`, computes `qsr` with `dynamic_args` (JSON text, `{}` if absent) and
/// writes one JSON line per relation to `out`.
pub fn run(
    input: &Path,
    qsr: &str,
    dynamic_args: Option<&str>,
    out: &mut dyn Write,
) -> Result<(), QsrlibError> {
    let qsr: Qsr = qsr.parse()?;
    let args = DynamicArgs::parse(dynamic_args.unwrap_or("{}"))?;
    let path = input.display().to_string();
    let text = std::fs::read_to_string(input).map_err(|err| QsrlibError::Io {
        path: path.clone(),
        err,
    })?;
    let trace = csv::parse(&text, &path)?;
    let rels = compute(&trace, qsr, &args)?;
    let io = |err| QsrlibError::Io {
        path: "<output>".into(),
        err,
    };
    for r in &rels {
        serde_json::to_writer(&mut *out, r).map_err(|e| io(e.into()))?;
        out.write_all(b"\n").map_err(io)?;
    }
    Ok(())
}

/// Computes `qsr` over `trace` with QSRlib's semantics.
pub fn compute(trace: &Trace, qsr: Qsr, args: &DynamicArgs) -> Result<Vec<Relation>, QsrlibError> {
    match qsr {
        Qsr::Rcc5 | Qsr::Rcc8 => {
            let q = args.quantisation_factor(qsr)?;
            dyadic_1t(trace, qsr, args, |a, b| {
                let r = Rcc8::between(&a.bbox(), &b.bbox(), q);
                if qsr == Qsr::Rcc5 {
                    r.to_rcc5().label().to_string()
                } else {
                    r.label().to_string()
                }
            })
        }
        Qsr::Cardir => dyadic_1t(trace, qsr, args, |a, b| {
            cardir::cardir(&a.bbox(), &b.bbox()).to_string()
        }),
        Qsr::Argd => {
            let argd = Argd::new(args.argd_relations()?).map_err(|msg| QsrlibError::Args {
                field: "argd.qsr_relations_and_values".into(),
                msg,
            })?;
            dyadic_1t(trace, qsr, args, |a, b| {
                let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                argd.label_of(d).to_string()
            })
        }
        Qsr::Mos => mos_trace(trace, args),
        Qsr::Qtcbs | Qsr::Qtccs | Qsr::Qtcbcs => qtc_trace(trace, qsr, args),
    }
}

/// The pairs to compute at one frame: `qsrs_for` entries of two names that both exist
/// there, or all ordered pairs of distinct objects.
fn pairs_at(frame: &[ObjectState], qsrs_for: &Option<Vec<Vec<String>>>) -> Vec<[String; 2]> {
    let has = |n: &str| frame.iter().any(|o| o.name == n);
    match qsrs_for {
        Some(list) => list
            .iter()
            .filter(|p| p.len() == 2 && has(&p[0]) && has(&p[1]))
            .map(|p| [p[0].clone(), p[1].clone()])
            .collect(),
        None => {
            let mut v = Vec::new();
            for a in frame {
                for b in frame {
                    if a.name != b.name {
                        v.push([a.name.clone(), b.name.clone()]);
                    }
                }
            }
            v
        }
    }
}

fn dyadic_1t(
    trace: &Trace,
    qsr: Qsr,
    args: &DynamicArgs,
    f: impl Fn(&ObjectState, &ObjectState) -> String,
) -> Result<Vec<Relation>, QsrlibError> {
    let qsrs_for = args.qsrs_for(qsr)?;
    let mut out = Vec::new();
    for (i, &t) in trace.timestamps.iter().enumerate() {
        for p in pairs_at(&trace.frames[i], &qsrs_for) {
            let (Some(a), Some(b)) = (trace.object(i, &p[0]), trace.object(i, &p[1])) else {
                continue;
            };
            out.push(Relation::new(t, &p, qsr, f(a, b)));
        }
    }
    Ok(out)
}

fn mos_trace(trace: &Trace, args: &DynamicArgs) -> Result<Vec<Relation>, QsrlibError> {
    let q = args.quantisation_factor(Qsr::Mos)?;
    let qsrs_for = args.qsrs_for(Qsr::Mos)?;
    let mut out = Vec::new();
    for i in 1..trace.timestamps.len() {
        let names: Vec<String> = match &qsrs_for {
            Some(list) => list
                .iter()
                .filter(|p| p.len() == 1)
                .map(|p| p[0].clone())
                .collect(),
            None => trace.frames[i].iter().map(|o| o.name.clone()).collect(),
        };
        for n in names {
            let (Some(a), Some(b)) = (trace.object(i - 1, &n), trace.object(i, &n)) else {
                continue;
            };
            out.push(Relation::new(
                trace.timestamps[i],
                std::slice::from_ref(&n),
                Qsr::Mos,
                mos::mos(a.x, a.y, b.x, b.y, q).to_string(),
            ));
        }
    }
    Ok(out)
}

/// A pair of object names (o1 relative to o2) and its QTC state chain.
pub type QtcChain = ([String; 2], Vec<qtc::State>);

/// The QTC state sequence of each pair (before collapsing and validation).
pub fn qtc_sequences(
    trace: &Trace,
    qsr: Qsr,
    p: &QtcParams,
    qsrs_for: &Option<Vec<Vec<String>>>,
) -> Result<Vec<QtcChain>, QsrlibError> {
    if trace.timestamps.len() < 2 {
        return Err(QsrlibError::Input {
            qsr: qsr.name(),
            msg: "data for at least two separate time stamps has to be provided".into(),
        });
    }
    let mut seqs: Vec<QtcChain> = Vec::new();
    for i in 1..trace.timestamps.len() {
        // Pairs present in both frames.
        let now = pairs_at(&trace.frames[i], qsrs_for);
        let prev = pairs_at(&trace.frames[i - 1], qsrs_for);
        for pair in now.into_iter().filter(|p| prev.contains(p)) {
            let (Some(k0), Some(k1), Some(l0), Some(l1)) = (
                trace.object(i - 1, &pair[0]),
                trace.object(i, &pair[0]),
                trace.object(i - 1, &pair[1]),
                trace.object(i, &pair[1]),
            ) else {
                continue;
            };
            let s = qtc_calc::qtc_c(
                [k0.x, k0.y],
                [k1.x, k1.y],
                [l0.x, l0.y],
                [l1.x, l1.y],
                p.quantisation_factor,
            );
            let state = match qsr {
                Qsr::Qtcbs => qtc::State::b(s[0], s[1]),
                Qsr::Qtccs => qtc::State::c(s),
                _ => {
                    let d = ((k1.x - l1.x).powi(2) + (k1.y - l1.y).powi(2)).sqrt();
                    if d > p.distance_threshold {
                        qtc::State {
                            c: [s[0], s[1], qtc::NONE, qtc::NONE],
                            len: 4,
                        }
                    } else {
                        qtc::State::c(s)
                    }
                }
            };
            match seqs.iter_mut().find(|(b, _)| *b == pair) {
                Some((_, v)) => v.push(state),
                None => seqs.push((pair, vec![state])),
            }
        }
    }
    Ok(seqs)
}

fn qtc_trace(trace: &Trace, qsr: Qsr, args: &DynamicArgs) -> Result<Vec<Relation>, QsrlibError> {
    let p = args.qtc_params(qsr)?;
    let qsrs_for = args.qsrs_for(qsr)?;
    let mut out = Vec::new();
    for (pair, seq) in qtc_sequences(trace, qsr, &p, &qsrs_for)? {
        let seq = if p.no_collapse {
            seq
        } else {
            qtc::collapse(&seq)
        };
        let seq = if p.validate { qtc::validate(&seq) } else { seq };
        // QSRlib renumbers the chain 1..N, except that without collapsing or validation
        // the states keep the time stamps of the frames they end at.
        let keep_time = p.no_collapse && !p.validate;
        for (idx, s) in seq.iter().enumerate() {
            let t = if keep_time {
                trace.timestamps[idx + 1]
            } else {
                (idx + 1) as f64
            };
            out.push(Relation::new(t, &pair, qsr, s.label()));
        }
    }
    Ok(out)
}
