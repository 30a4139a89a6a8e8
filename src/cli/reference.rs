//! Reference implementations: `qsrlib` (QSRlib-compatible relations) and `c45` (C4.5 as
//! Weka's J48).

use crate::learn::c45::{C45Options, run::run};
use std::path::PathBuf;

/// Options of `qsrmicro qsrlib`.
#[derive(clap::Args)]
pub struct QsrlibArgs {
    /// QSRlib CSV trace (header row; objects as name, x, y[, w, l] column groups).
    #[arg(long)]
    pub input: PathBuf,
    /// rcc5, rcc8, cardir, argd, mos, qtcbs, qtccs or qtcbcs.
    #[arg(long)]
    pub qsr: String,
    /// QSRlib's `dynamic_args` object, as JSON.
    #[arg(long)]
    pub args: Option<String>,
}

impl QsrlibArgs {
    /// Writes one JSON line per relation to stdout as they are computed.
    pub fn run(&self) -> anyhow::Result<()> {
        let stdout = std::io::stdout();
        let mut out = std::io::BufWriter::new(stdout.lock());
        crate::qsr::qsrlib::run(&self.input, &self.qsr, self.args.as_deref(), &mut out)?;
        std::io::Write::flush(&mut out)?;
        Ok(())
    }
}

/// Options of `qsrmicro c45` (J48's names in brackets).
#[derive(clap::Args)]
pub struct C45Args {
    /// Training data, ARFF or ARFF.gz (class = last attribute).
    #[arg(long)]
    pub train: PathBuf,
    /// Test data with the same attributes.
    #[arg(long)]
    pub test: PathBuf,
    /// Confidence factor for pruning (-C), read as a 32-bit float like J48.
    #[arg(long, default_value = "0.25")]
    pub cf: String,
    /// Minimum number of rows in at least two branches of a split (-M).
    #[arg(long, default_value_t = 2)]
    pub min_obj: usize,
    /// No pruning (-U); the tree is still collapsed.
    #[arg(long)]
    pub unpruned: bool,
    /// Prune without subtree raising (-S).
    #[arg(long)]
    pub no_raise: bool,
    /// Write one predicted class label per test row into this file.
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Print the tree in J48's text form (to stderr with --json).
    #[arg(long)]
    pub tree: bool,
    /// Print the figures as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl C45Args {
    /// The learner's options.
    pub fn options(&self) -> anyhow::Result<C45Options> {
        Ok(C45Options {
            confidence: C45Options::parse_confidence(&self.cf)?,
            min_obj: self.min_obj,
            pruned: !self.unpruned,
            subtree_raising: !self.no_raise,
            collapse: true,
        })
    }

    /// Fits on the train file, scores on the test file; the figures (and the tree).
    pub fn run(&self) -> anyhow::Result<String> {
        let report = run(&self.train, &self.test, &self.options()?)?;
        if let Some(p) = &self.predictions {
            let text: String = report
                .predictions
                .iter()
                .map(|l| format!("{l}\n"))
                .collect();
            std::fs::write(p, text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
        }
        let mut out = String::new();
        if self.tree {
            if self.json {
                eprint!("{}", report.tree)
            } else {
                out.push_str(&report.tree)
            }
        }
        if self.json {
            out.push_str(&format!("{}\n", serde_json::to_string(&report)?));
        } else {
            out.push_str(&format!(
                "leaves {} size {} test accuracy {:.4} R_K {:.4} fit {:.3} s\n",
                report.leaves, report.size, report.test_accuracy, report.r_k, report.fit_seconds
            ));
        }
        Ok(out)
    }
}
