//! The `train`, `explain` and `export` subcommands: what `main.rs` calls after parsing.
//! Each returns the text to print on stdout.

use super::arff_export::write_arff;
use super::explain::explain;
use super::features::{ReprKind, StateSpec};
use super::labels::ActionSpec;
use super::model::{BehaviourModel, Combination};
use super::observed::Observed;
use super::train::{TrainOptions, checkpoint_path, train};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Parses `qsr` / `metric`.
pub fn parse_repr(s: &str) -> anyhow::Result<ReprKind> {
    match s {
        "qsr" => Ok(ReprKind::Qsr),
        "metric" => Ok(ReprKind::Metric),
        o => anyhow::bail!("unknown representation `{o}` (expected qsr or metric)"),
    }
}

/// `qsrmicro train`: a summary of the search and the model.
pub fn train_cmd(opts: &TrainOptions) -> anyhow::Result<String> {
    let (m, res) = train(opts)?;
    let p = &m.provenance;
    let mut out = String::new();
    writeln!(
        out,
        "trained {} on {} {} episodes ({} search rows, {} classes): {} iterations in {:.1} s",
        opts.out.display(),
        p.episodes,
        p.representation,
        p.search_rows,
        m.actions.labels.len(),
        res.iterations_done,
        res.seconds
    )?;
    if let (Some(f), Some(b)) = (&res.first, &res.best) {
        writeln!(
            out,
            "first candidate: accuracy {:.3} R_K {:.3}; best single: accuracy {:.3} R_K {:.3} (score {:.3}, window {}, {:?})",
            f.accuracy,
            f.r_k,
            b.accuracy,
            b.r_k,
            b.score,
            b.candidate.state.window,
            b.candidate.learner
        )?;
    }
    let how = match (m.combination, m.components.len()) {
        (Combination::Mean, _) => "the mean of the components' distributions",
        (_, 1) => "one representation for all classes",
        _ => "per class, the most confident wins",
    };
    let tried: Vec<String> = p
        .combinations
        .iter()
        .map(|c| format!("{} {:.3}", c.name, c.r_k))
        .collect();
    writeln!(
        out,
        "combined model ({how}{}): {} component(s); {}-fold CV by episode: accuracy {:.3}, R_K {:.3}",
        if tried.is_empty() {
            String::new()
        } else {
            format!("; R_K by combination: {}", tried.join(", "))
        },
        m.components.len(),
        p.folds,
        p.cv_accuracy,
        p.cv_r_k
    )?;
    match &opts.from_search {
        Some(p) => writeln!(out, "built from the search checkpoint {}", p.display())?,
        None => writeln!(
            out,
            "search checkpoint: {}",
            checkpoint_path(&opts.out).display()
        )?,
    }
    Ok(out)
}

/// `qsrmicro explain`: the model's rules in QSR words.
pub fn explain_cmd(model: &Path, max_rules: usize) -> anyhow::Result<String> {
    let m = BehaviourModel::load(model)?;
    Ok(explain(&m, max_rules))
}

/// `qsrmicro export --format arff`: the data set of traces under one representation.
pub fn export_cmd(
    traces: &[PathBuf],
    format: &str,
    out: &Path,
    state: &StateSpec,
    actions: &ActionSpec,
    max_rows: usize,
) -> anyhow::Result<String> {
    if format != "arff" {
        anyhow::bail!("unknown export format `{format}` (expected arff)");
    }
    state.validate().map_err(anyhow::Error::msg)?;
    actions.validate().map_err(anyhow::Error::msg)?;
    let data = Observed::from_traces(traces)?;
    let vocab = data.vocab(actions);
    let rows = data.rows(max_rows);
    let relation = data
        .sources
        .first()
        .map_or("qsrmicro".to_string(), |s| format!("{}-{}", s.map, s.agent));
    let n = write_arff(&data, state, &vocab, &rows, &relation, out)
        .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    Ok(format!(
        "wrote {n} rows × {} attributes, {} action classes, {} episodes to {}\n",
        state.width() + 2,
        vocab.len(),
        data.episodes,
        out.display()
    ))
}
