//! Learn: `record`, `train`, `explain`, `export`, `compare`. Each command's `run` returns
//! the text to print on stdout.

use super::args::{ActionArgs, ExchangeArgs, Repr, SearchArgs, SearchStartArgs, SeedArg, progress};
use crate::learn::lbo::arff_export::write_arff;
use crate::learn::lbo::compare::{CompareOptions, compare, format_report};
use crate::learn::lbo::explain::explain;
use crate::learn::lbo::model::{BehaviourModel, Combination};
use crate::learn::lbo::observed::{LabelSource, Observed};
use crate::learn::lbo::search::SearchShards;
use crate::learn::lbo::train::{TrainOptions, checkpoint_path, train};
use crate::learn::lbo::{ReprKind, StateSpec};
use crate::run::perturb::Noise;
use crate::run::record::{RecordOptions, record, record_part};
use crate::shard::ShardSpec;
use std::fmt::Write;
use std::path::PathBuf;

/// Options of `qsrmicro record`.
#[derive(clap::Args)]
pub struct RecordArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// The observed agent, player 0 (expert, builtin, learned:PATH, …).
    #[arg(long, default_value = "expert")]
    pub agent: String,
    /// Episodes to add (episode i is seeded as `bench` seeds it).
    #[arg(long, default_value_t = 150)]
    pub episodes: u32,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Trace file (.jsonl or .jsonl.gz); an existing trace of the same map and agent is
    /// appended to. With --shard, the shard's part (`{I}` and `{N}` are replaced by the
    /// shard's index and count), replaced whole.
    #[arg(long)]
    pub out: PathBuf,
    /// DART (Laskey et al. 2017): turn each of the agent's move, attack-move and patrol
    /// points about its unit with this probability before it is played (seeded by the
    /// episode's seed); the trace keeps the agent's own commands as the labels. 0 labels
    /// from the commands and plays them as given.
    #[arg(long, value_name = "P")]
    pub noise: Option<f64>,
    /// Largest turn of a perturbed point, degrees (with --noise).
    #[arg(long, value_name = "DEG", default_value_t = 90.0, requires = "noise")]
    pub noise_turn: f64,
    /// Record only shard I of N of a fresh trace's episodes into the part --out (I from
    /// 1; `env` or `env/N` reads I from SLURM_ARRAY_TASK_ID, or JOB_COMPLETION_INDEX + 1);
    /// `qsrmicro merge PARTS --out TRACE` joins the parts.
    #[arg(long, help_heading = "Sharding (docs/cluster.md)")]
    pub shard: Option<ShardSpec>,
}

impl RecordArgs {
    /// The recording's options.
    pub fn options(&self) -> RecordOptions {
        RecordOptions {
            map: self.map.clone(),
            agent: self.agent.clone(),
            episodes: self.episodes,
            seed: self.seed.seed,
            out: self.out.clone(),
            noise: self.noise.map(|p| Noise {
                p,
                max_turn_deg: self.noise_turn,
            }),
            progress: progress(),
        }
    }

    /// Records the episodes; Ctrl-C stops after the episode in progress is written.
    pub fn run(&self) -> anyhow::Result<String> {
        let mut opts = self.options();
        super::install_ctrlc();
        if let Some(spec) = &self.shard {
            let shard = spec.resolve()?;
            opts.out = shard.path(&self.out);
            let Some(r) = record_part(&opts, shard, &super::STOP)? else {
                anyhow::bail!(
                    "interrupted: no part written; rerun shard {}/{}",
                    shard.index,
                    shard.count
                );
            };
            let items = shard.items(self.episodes);
            return Ok(format!(
                "shard {}/{}: recorded episodes {}..{} of {} ({} frames, mean score {:.2}); wrote {}\n",
                shard.index,
                shard.count,
                items.start,
                items.end,
                self.episodes,
                r.frames,
                r.mean_score,
                opts.out.display()
            ));
        }
        let r = record(&opts, &super::STOP)?;
        let noise = match opts.noise {
            Some(_) => format!(
                "; {} of {} move points turned",
                r.perturbed.1, r.perturbed.0
            ),
            None => String::new(),
        };
        Ok(format!(
            "recorded {} episodes ({} frames, mean score {:.2}{noise}); {} holds {} episodes\n",
            r.written,
            r.frames,
            r.mean_score,
            opts.out.display(),
            r.total
        ))
    }
}

/// Options of `qsrmicro train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Trace files to learn from (.jsonl or .jsonl.gz).
    #[arg(long, num_args = 1.., required = true)]
    pub traces: Vec<PathBuf>,
    /// Model file to write (models/NAME.json); the search checkpoint goes to
    /// NAME.search.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Learner: c45, nb or knn.
    #[arg(long, default_value_t = TrainOptions::default().learner)]
    pub learner: String,
    /// State representation.
    #[arg(long, value_enum, default_value_t = Repr::from(TrainOptions::default().representation))]
    pub representation: Repr,
    /// Build the model from a saved search checkpoint instead of searching.
    #[arg(long)]
    pub from_search: Option<PathBuf>,
    #[command(flatten)]
    pub seed: SeedArg,
    #[command(flatten)]
    pub search: SearchArgs,
    #[command(flatten)]
    pub start: SearchStartArgs,
    #[command(flatten)]
    pub actions: ActionArgs,
    /// Read every trace's labels from its frames' commands (what the observed player told
    /// its units) instead of the next frame's orders (what they were doing a frame later);
    /// traces whose header says `labels: commands` (DAgger, DART) are read so anyway.
    #[arg(long, help_heading = "Action labels")]
    pub command_labels: bool,
    #[command(flatten)]
    pub shards: ExchangeArgs,
}

impl TrainArgs {
    /// The training options.
    pub fn options(&self) -> TrainOptions {
        TrainOptions {
            traces: self.traces.clone(),
            out: self.out.clone(),
            learner: self.learner.clone(),
            representation: self.representation.into(),
            iterations: self.search.search_iterations,
            folds: self.search.folds,
            seed: self.seed.seed,
            max_rows: self.search.max_rows,
            final_rows: self.search.final_rows,
            penalty: self.search.penalty,
            actions: self.actions.spec(),
            progress: progress(),
            shields: self.start.shields(),
            decision_rows: self.start.decision_rows,
            attack_decisions: self.start.attack_decisions,
            start_calculi: self.start.start_calculi.clone(),
            from_search: self.from_search.clone(),
            shards: None,
            labels: if self.command_labels {
                LabelSource::Commands
            } else {
                LabelSource::AsRecorded
            },
        }
    }

    /// Trains and saves the model; a summary of the search and the model.
    pub fn run(&self) -> anyhow::Result<String> {
        let mut opts = self.options();
        if let Some(exchange) = self.shards.exchange()? {
            if opts.from_search.is_some() {
                anyhow::bail!(
                    "--from-search builds a model without searching: it takes no --shard"
                );
            }
            opts.shards = Some(SearchShards {
                exchange,
                job: "train".into(),
            });
        }
        train_report(&opts)
    }
}

/// Trains with `opts`; a summary of the search and the model.
pub fn train_report(opts: &TrainOptions) -> anyhow::Result<String> {
    let (m, res) = train(opts)?;
    let Some(m) = m else {
        let s = opts.shards.as_ref().map(|x| x.exchange.shard);
        let best = res.best.as_ref().map_or(f64::NAN, |b| b.score);
        return Ok(format!(
            "shard {}/{}: searched {} candidates with the other shards in {:.1} s (best score {best:.3}); shard 1 writes {}\n",
            s.map_or(0, |s| s.index),
            s.map_or(0, |s| s.count),
            res.iterations_done,
            res.seconds,
            opts.out.display()
        ));
    };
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

/// Options of `qsrmicro explain`.
#[derive(clap::Args)]
pub struct ExplainArgs {
    /// Model file (.json or .json.gz).
    pub model: PathBuf,
    /// Most rules printed per tree.
    #[arg(long, default_value_t = 40)]
    pub max_rules: usize,
}

impl ExplainArgs {
    /// The model's rules in QSR words.
    pub fn run(&self) -> anyhow::Result<String> {
        let m = BehaviourModel::load(&self.model)?;
        Ok(explain(&m, self.max_rules))
    }
}

/// Export file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// Weka's attribute-relation file format.
    Arff,
}

/// Options of `qsrmicro export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Trace files to export (.jsonl or .jsonl.gz).
    #[arg(long, num_args = 1.., required = true)]
    pub traces: Vec<PathBuf>,
    /// File format.
    #[arg(long, value_enum, default_value_t = ExportFormat::Arff)]
    pub format: ExportFormat,
    /// Output file (.arff or .arff.gz).
    #[arg(long)]
    pub out: PathBuf,
    /// State representation (its default configuration).
    #[arg(long, value_enum, default_value_t = Repr::from(StateSpec::default().kind))]
    pub representation: Repr,
    /// Temporal window: previous states concatenated (0-5).
    #[arg(long, default_value_t = StateSpec::default().window)]
    pub window: u8,
    /// At most this many rows (a regular stride over the labelled frames; 0 = all).
    #[arg(long, default_value_t = 0)]
    pub max_rows: usize,
    #[command(flatten)]
    pub actions: ActionArgs,
}

impl ExportArgs {
    /// The state representation exported: the default one of the kind, in the labels'
    /// frame (as the search starts).
    pub fn state(&self) -> StateSpec {
        let mut state = StateSpec {
            kind: ReprKind::from(self.representation),
            window: self.window,
            ..StateSpec::default()
        };
        state.qsr.frame = self.actions.spec().frame;
        state
    }

    /// Writes the data set; a summary line.
    pub fn run(&self) -> anyhow::Result<String> {
        let ExportFormat::Arff = self.format;
        let state = self.state();
        let actions = self.actions.spec();
        state.validate().map_err(anyhow::Error::msg)?;
        actions.validate().map_err(anyhow::Error::msg)?;
        let data = Observed::from_traces(&self.traces)?;
        let vocab = data.vocab(&actions);
        let rows = data.rows(self.max_rows);
        let relation = data
            .sources
            .first()
            .map_or("qsrmicro".to_string(), |s| format!("{}-{}", s.map, s.agent));
        let out = &self.out;
        let n = write_arff(&data, &state, &vocab, &rows, &relation, out)
            .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        Ok(format!(
            "wrote {n} rows × {} attributes, {} action classes, {} episodes to {}\n",
            state.width() + 2,
            vocab.len(),
            data.episodes,
            out.display()
        ))
    }
}

/// Options of `qsrmicro compare`.
#[derive(clap::Args)]
pub struct CompareArgs {
    /// Trace files to learn from (.jsonl or .jsonl.gz).
    #[arg(long, num_args = 1.., required = true)]
    pub traces: Vec<PathBuf>,
    /// Comma-separated learners (c45, nb, knn).
    #[arg(long, value_delimiter = ',', default_value = "c45,nb,knn")]
    pub learners: Vec<String>,
    /// Comma-separated state representations.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "qsr,metric")]
    pub representations: Vec<Repr>,
    /// Save each model as DIR/LEARNER-REPR.json.
    #[arg(long)]
    pub models_dir: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also cross-validate learn::'s reference learners (C4.5 with J48 parity, NB, kNN).
    #[arg(long)]
    pub reference: bool,
    #[command(flatten)]
    pub seed: SeedArg,
    #[command(flatten)]
    pub search: SearchArgs,
    #[command(flatten)]
    pub actions: ActionArgs,
}

impl CompareArgs {
    /// The comparison's options.
    pub fn options(&self) -> CompareOptions {
        CompareOptions {
            traces: self.traces.clone(),
            learners: self.learners.clone(),
            representations: self.representations.iter().map(|&r| r.into()).collect(),
            iterations: self.search.search_iterations,
            folds: self.search.folds,
            seed: self.seed.seed,
            max_rows: self.search.max_rows,
            final_rows: self.search.final_rows,
            penalty: self.search.penalty,
            actions: self.actions.spec(),
            models_dir: self.models_dir.clone(),
            progress: progress(),
            reference: self.reference,
        }
    }

    /// Runs the comparison; the table or one JSON object.
    pub fn run(&self) -> anyhow::Result<String> {
        let r = compare(&self.options())?;
        Ok(if self.json {
            format!("{}\n", serde_json::to_string(&r)?)
        } else {
            format_report(&r)
        })
    }
}
