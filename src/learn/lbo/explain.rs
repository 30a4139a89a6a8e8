//! Learned behaviour in words: the rules of a model's trees as QSR sentences ("attack the
//! enemy in sector 3, ring 0 when enemy 1 is in ring 1 and my weapon is ready"), and
//! short summaries of naive Bayes and kNN components.

use super::classifiers::FittedLearner;
use super::features::{ReprKind, StateSpec};
use super::model::BehaviourModel;
use crate::learn::c45::{Node, split::Test};
use crate::learn::naive_bayes::Model;
use std::fmt::Write;

/// The window step (0 = current frame) and the within-frame index of feature `f`.
fn frame_index(state: &StateSpec, f: usize) -> (usize, usize) {
    let fw = state.frame_width().max(1);
    (f / fw, f % fw)
}

fn ago(step: usize, s: String) -> String {
    if step > 0 {
        format!("{step} frames ago {s}")
    } else {
        s
    }
}

/// A categorical feature value in words, from the perspective's layout:
/// "enemy0.star is s3", "own.weapon is ready".
pub fn condition(state: &StateSpec, f: usize, v: u16) -> String {
    let (step, i) = frame_index(state, f);
    let l = state.layout();
    let name = l.names.get(i).map_or("?", String::as_str);
    let value = l
        .value_names
        .get(i)
        .and_then(|n| n.get(v as usize))
        .cloned()
        .unwrap_or_else(|| v.to_string());
    ago(step, format!("{name} is {value}"))
}

/// A numeric test in words: "enemy0.dist <= 96.50".
pub fn threshold(state: &StateSpec, f: usize, thr: f32, le: bool) -> String {
    let (step, i) = frame_index(state, f);
    let l = state.layout();
    let name = l.metric_names.get(i).map_or("?", String::as_str);
    ago(
        step,
        format!("{name} {} {thr:.2}", if le { "<=" } else { ">" }),
    )
}

/// The model's rules and summaries, at most `max_rules` rules per tree (most cases first).
pub fn explain(m: &BehaviourModel, max_rules: usize) -> String {
    let mut out = String::new();
    let p = &m.provenance;
    let _ = writeln!(
        out,
        "model: {} {} representation, {} action classes, {} component(s); CV accuracy {:.3}, R_K {:.3} over {} episodes",
        p.learner,
        p.representation,
        m.actions.labels.len(),
        m.components.len(),
        p.cv_accuracy,
        p.cv_r_k,
        p.episodes
    );
    for (i, c) in m.components.iter().enumerate() {
        let s = &c.state;
        let _ = writeln!(out);
        let _ = write!(out, "component {i}: {} representation", s.kind);
        if s.kind == ReprKind::Qsr {
            let q = &s.qsr;
            // The calculi that are on, by their file names (`star`, `reach`, …).
            let on: Vec<String> = serde_json::to_value(q.calculi)
                .ok()
                .and_then(|v| v.as_object().cloned())
                .map(|o| {
                    o.into_iter()
                        .filter(|(_, v)| v.as_bool() == Some(true))
                        .map(|(k, _)| k)
                        .collect()
                })
                .unwrap_or_default();
            let _ = write!(
                out,
                " ({} frame, star {:?}, {} rings of {} px, QTC {:?} threshold {:.2} px/frame, health thresholds {:?} %, calculi {})",
                q.frame.name(),
                q.star,
                q.ring.count,
                q.ring.width,
                q.qtc.variant,
                q.qtc.threshold,
                q.health.thresholds,
                on.join(", ")
            );
        }
        let _ = writeln!(
            out,
            ", {} enemies, {} allies, window {}; learner {:?}",
            s.qsr.k_enemies, s.qsr.k_allies, s.window, c.learner
        );
        let answers: Vec<String> = c
            .classes
            .iter()
            .map(|&k| m.actions.spec.describe(&m.actions.labels[k as usize]))
            .collect();
        let _ = writeln!(out, "  answers: {}", answers.join("; "));
        match &c.classifier {
            FittedLearner::C45(t) => {
                let mut rules = Vec::new();
                let mut path = Vec::new();
                tree_rules(m, c, t.root(), &mut path, &mut rules);
                rules.sort_by(|a, b| b.0.total_cmp(&a.0));
                let n = rules.len();
                for (cases, rule) in rules.into_iter().take(max_rules) {
                    let _ = writeln!(out, "  {rule} [{cases:.0} cases]");
                }
                if n > max_rules {
                    let _ = writeln!(out, "  … and {} more rules", n - max_rules);
                }
            }
            FittedLearner::Nb(b) => {
                let _ = writeln!(out, "  naive Bayes: the most telling conditions per action");
                let k = b.num_classes();
                let prior = b.log_prior();
                for &cl in &c.classes {
                    let cl = cl as usize;
                    let mut lifts = Vec::new();
                    for (f, model) in b.models().iter().enumerate() {
                        let Model::Nominal { values, log_p } = model else {
                            continue;
                        };
                        for v in 0..*values {
                            let marginal: f64 = (0..k)
                                .map(|c2| (log_p[c2 * values + v] + prior[c2]).exp())
                                .sum();
                            lifts.push((log_p[cl * values + v] - marginal.ln(), f, v));
                        }
                    }
                    lifts.sort_by(|a, b| b.0.total_cmp(&a.0));
                    let words: Vec<String> = lifts
                        .iter()
                        .take(3)
                        .map(|&(_, f, v)| condition(s, f, v as u16))
                        .collect();
                    let _ = writeln!(
                        out,
                        "  {} — most of all when {}",
                        m.actions.spec.describe(&m.actions.labels[cl]),
                        words.join(", ")
                    );
                }
            }
            FittedLearner::Knn(n) => {
                let _ = writeln!(
                    out,
                    "  k-nearest-neighbour (k = {}) over {} cases",
                    n.options.k,
                    n.num_cases()
                );
                let names = s.features();
                let mut ws: Vec<(f64, &str)> = n
                    .weights()
                    .iter()
                    .zip(&names)
                    .map(|(&x, f)| (x, f.name.as_str()))
                    .collect();
                ws.sort_by(|a, b| b.0.total_cmp(&a.0));
                let top: Vec<String> = ws
                    .iter()
                    .take(5)
                    .map(|(x, f)| format!("{f} {x:.2}"))
                    .collect();
                let _ = writeln!(out, "  heaviest features: {}", top.join(", "));
            }
        }
    }
    out
}

fn tree_rules(
    m: &BehaviourModel,
    c: &super::model::Component,
    node: &Node,
    path: &mut Vec<String>,
    rules: &mut Vec<(f64, String)>,
) {
    match node.test() {
        None => {
            let d = node.distribution();
            let n = d.total();
            if node.is_empty() || n <= 0.0 {
                return; // an empty branch: no observed case says anything here
            }
            let k = d.max_class();
            if !c.classes.contains(&(k as u16)) {
                return;
            }
            let best = d.per_class(k);
            let action = m.actions.spec.describe(&m.actions.labels[k]);
            let when = if path.is_empty() {
                "always".to_string()
            } else {
                format!("when {}", path.join(" and "))
            };
            rules.push((
                n,
                format!("{action} {when} ({:.0}% of {n:.0})", 100.0 * best / n),
            ));
        }
        Some(Test::Nominal { att }) => {
            for (v, ch) in node.children().iter().enumerate() {
                path.push(condition(&c.state, *att, v as u16));
                tree_rules(m, c, ch, path, rules);
                path.pop();
            }
        }
        Some(Test::Numeric {
            att,
            threshold: thr,
        }) => {
            for (b, ch) in node.children().iter().enumerate() {
                path.push(threshold(&c.state, *att, *thr as f32, b == 0));
                tree_rules(m, c, ch, path, rules);
                path.pop();
            }
        }
    }
}
