//! `qsrmicro compare`: the thesis's comparison on one set of traces — every learner with
//! the QSR and the metric representation, each after its own representation search, scored
//! by cross-validation by episode — as one table. The traces are read once.

use super::features::ReprKind;
use super::labels::ActionSpec;
use super::model::build_model;
use super::observed::Observed;
use super::search::{SearchConfig, search};
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

/// What to compare.
#[derive(Clone, Debug)]
pub struct CompareOptions {
    pub traces: Vec<PathBuf>,
    pub learners: Vec<String>,
    pub representations: Vec<ReprKind>,
    pub iterations: usize,
    pub folds: usize,
    pub seed: u64,
    pub max_rows: usize,
    pub final_rows: usize,
    pub penalty: f64,
    pub actions: ActionSpec,
    /// Where to save each model (`DIR/LEARNER-REPR.json`), if anywhere.
    pub models_dir: Option<PathBuf>,
    pub progress: bool,
    /// Also cross-validate the project's reference learners (`learn::c45` with J48 parity,
    /// `learn::naive_bayes`, `learn::knn`) on the default representation's rows.
    pub reference: bool,
}

/// One line of the table.
#[derive(Clone, Debug, Serialize)]
pub struct CompareRow {
    pub learner: String,
    pub representation: ReprKind,
    /// CV scores of the default representation (the search's first candidate).
    pub default_accuracy: f64,
    pub default_r_k: f64,
    /// CV scores of the best single representation found.
    pub best_accuracy: f64,
    pub best_r_k: f64,
    /// CV scores of the combined per-class model.
    pub model_accuracy: f64,
    pub model_r_k: f64,
    pub components: usize,
    pub iterations: usize,
    pub search_seconds: f64,
    pub model_seconds: f64,
    /// The reference learner's CV scores on the default representation (stratified folds
    /// by episode, `learn::cv`), when asked for.
    pub reference_accuracy: Option<f64>,
    pub reference_r_k: Option<f64>,
}

/// The whole comparison.
#[derive(Clone, Debug, Serialize)]
pub struct CompareReport {
    pub traces: Vec<String>,
    pub episodes: u32,
    pub samples: usize,
    pub search_rows: usize,
    pub model_rows: usize,
    pub classes: usize,
    pub load_seconds: f64,
    pub rows: Vec<CompareRow>,
}

/// Runs the comparison.
pub fn compare(o: &CompareOptions) -> anyhow::Result<CompareReport> {
    let t0 = Instant::now();
    let data = Observed::from_traces(&o.traces)?;
    let load_seconds = t0.elapsed().as_secs_f64();
    let vocab = data.vocab(&o.actions);
    let model_rows = data.rows(o.final_rows);
    let mut rep = CompareReport {
        traces: o.traces.iter().map(|p| p.display().to_string()).collect(),
        episodes: data.episodes,
        samples: data.samples.len(),
        search_rows: data.rows(o.max_rows).len(),
        model_rows: model_rows.len(),
        classes: vocab.len(),
        load_seconds,
        rows: Vec::new(),
    };
    for learner in &o.learners {
        for &kind in &o.representations {
            let cfg = SearchConfig {
                learner: learner.clone(),
                kind,
                iterations: o.iterations.max(1),
                folds: o.folds,
                seed: o.seed,
                max_rows: o.max_rows,
                penalty: o.penalty,
                progress: o.progress,
                ..SearchConfig::default()
            };
            let res = search(&data, &vocab, &cfg)?;
            let t = Instant::now();
            let m = build_model(&data, &res, &model_rows, res.iterations_done)
                .map_err(anyhow::Error::msg)?;
            let model_seconds = t.elapsed().as_secs_f64();
            if let Some(dir) = &o.models_dir {
                m.save(&dir.join(format!("{learner}-{kind}.json")))?;
            }
            let (f, b) = (res.first.as_ref(), res.best.as_ref());
            let reference = if o.reference {
                let state = f.map(|e| e.candidate.state.clone()).unwrap_or_default();
                let rows = data.rows(o.max_rows);
                let t = data.table(&state, &vocab, &rows);
                let d = t.to_dataset(vocab.names())?;
                let all: Vec<u32> = (0..d.num_rows() as u32).collect();
                let name = learner.clone();
                let r = crate::learn::cv::cross_validate(
                    || crate::learn::classifier_by_name(&name).expect("known learner"),
                    &d,
                    &all,
                    o.folds.max(2),
                    o.seed,
                )?;
                Some((r.accuracy(), r.r_k()))
            } else {
                None
            };
            rep.rows.push(CompareRow {
                learner: learner.clone(),
                representation: kind,
                default_accuracy: f.map_or(0.0, |e| e.accuracy),
                default_r_k: f.map_or(0.0, |e| e.r_k),
                best_accuracy: b.map_or(0.0, |e| e.accuracy),
                best_r_k: b.map_or(0.0, |e| e.r_k),
                model_accuracy: m.provenance.cv_accuracy,
                model_r_k: m.provenance.cv_r_k,
                components: m.components.len(),
                iterations: res.iterations_done,
                search_seconds: res.seconds,
                model_seconds,
                reference_accuracy: reference.map(|r| r.0),
                reference_r_k: reference.map(|r| r.1),
            });
        }
    }
    Ok(rep)
}

/// The report as a Markdown table.
pub fn format_report(r: &CompareReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} episodes, {} samples, {} action classes; search on {} rows, models on {} rows; traces read in {:.1} s",
        r.episodes, r.samples, r.classes, r.search_rows, r.model_rows, r.load_seconds
    );
    let _ = writeln!(
        s,
        "| learner | repr | default acc | default R_K | best acc | best R_K | model acc | model R_K | components | iterations | search s |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for x in &r.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} | {:.1} |",
            x.learner,
            x.representation,
            x.default_accuracy,
            x.default_r_k,
            x.best_accuracy,
            x.best_r_k,
            x.model_accuracy,
            x.model_r_k,
            x.components,
            x.iterations,
            x.search_seconds
        );
    }
    if r.rows.iter().any(|x| x.reference_r_k.is_some()) {
        let _ = writeln!(
            s,
            "\nreference learners (learn::), default representation, same rows:"
        );
        let _ = writeln!(
            s,
            "| learner | repr | accuracy | R_K | this module's default acc | R_K |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for x in &r.rows {
            if let (Some(a), Some(k)) = (x.reference_accuracy, x.reference_r_k) {
                let _ = writeln!(
                    s,
                    "| {} | {} | {a:.3} | {k:.3} | {:.3} | {:.3} |",
                    x.learner, x.representation, x.default_accuracy, x.default_r_k
                );
            }
        }
    }
    s
}
