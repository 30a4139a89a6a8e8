//! Learn further: `dagger` and `reproduce`. Each command's `run` returns the text to print
//! on stdout; Ctrl-C stops them between episodes.

use super::args::{ActionArgs, BetaPer, ExchangeArgs, Repr, SeedArg, progress};
use crate::dagger::{DaggerOptions, dagger, format_iterations};
use crate::study::{ReproduceOptions, reproduce};
use std::path::PathBuf;

/// The help heading of the base model's options.
const BASE: &str = "Base model (trained here without --base-model)";

/// Options of `qsrmicro dagger`.
#[derive(clap::Args)]
pub struct DaggerArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// The expert traces (plain LbO's data).
    #[arg(long, num_args = 1.., required = true)]
    pub traces: Vec<PathBuf>,
    /// Final model; each DAgger iteration's model and trace are kept next to it.
    #[arg(long)]
    pub model_out: PathBuf,
    /// A model already trained on the traces (else one is trained first; its
    /// representations and action labels are kept).
    #[arg(long)]
    pub base_model: Option<PathBuf>,
    /// DAgger iterations: each one the learner plays, the expert labels, the model is
    /// refitted.
    #[arg(long, default_value_t = DaggerOptions::default().iterations)]
    pub dagger_iterations: u32,
    /// Learner episodes per DAgger iteration.
    #[arg(long, default_value_t = DaggerOptions::default().episodes)]
    pub episodes: u32,
    /// Realisation options of the playing learner (e.g. `guard=1&commit=0`).
    #[arg(long, default_value_t = DaggerOptions::default().realise)]
    pub realise: String,
    /// Candidates a representation search on the aggregated data evaluates at every
    /// DAgger iteration (0: refit the base model's representations).
    #[arg(long, alias = "research-iterations", default_value_t = DaggerOptions::default().research_iterations)]
    pub research_search_iterations: usize,
    /// Output the last iterate instead of the best-scoring one.
    #[arg(long)]
    pub last: bool,
    /// Labelled samples kept per DAgger iteration (a seeded uniform draw; the expert
    /// traces are kept whole; 0: all).
    #[arg(long, default_value_t = DaggerOptions::default().max_iteration_samples)]
    pub max_iteration_samples: usize,
    /// β-mixing: DAgger iteration i plays the expert's command with probability BETA^i
    /// (0: the learner alone).
    #[arg(long, default_value_t = DaggerOptions::default().beta)]
    pub beta: f64,
    /// Where the β-mixture draws who plays.
    #[arg(long, value_enum, default_value_t = BetaPer::from(DaggerOptions::default().beta_per))]
    pub beta_per: BetaPer,
    /// The refit also fits on every frame where the expert's label turns to or from idle
    /// or between moving and firing (as `train --decision-rows`).
    #[arg(long, action = clap::ArgAction::Set, default_value_t = DaggerOptions::default().decision_rows)]
    pub decision_rows: bool,
    /// Choose the output iterate by every iterate's score on the same N extra episodes
    /// (0: by the learner's score while it played the next DAgger iteration).
    #[arg(long, default_value_t = DaggerOptions::default().select_episodes)]
    pub select_episodes: u32,
    /// Rows each refit fits on (a stride over the aggregated labelled samples, plus the
    /// decision rows; 0: all).
    #[arg(long, default_value_t = DaggerOptions::default().final_rows)]
    pub final_rows: usize,
    #[command(flatten)]
    pub seed: SeedArg,
    /// State representation of the base model trained here.
    #[arg(long, value_enum, default_value_t = Repr::from(DaggerOptions::default().representation), help_heading = BASE)]
    pub representation: Repr,
    /// Candidates the representation search of the base model trained here evaluates.
    #[arg(long, default_value_t = DaggerOptions::default().search_iterations, help_heading = BASE)]
    pub search_iterations: usize,
    #[command(flatten)]
    pub actions: ActionArgs,
    // With --shard every shard keeps its own iteration files: --model-out holds `{I}`.
    #[command(flatten)]
    pub shards: ExchangeArgs,
}

impl DaggerArgs {
    /// DAgger's options.
    pub fn options(&self) -> DaggerOptions {
        DaggerOptions {
            map: self.map.clone(),
            traces: self.traces.clone(),
            model_out: self.model_out.clone(),
            base_model: self.base_model.clone(),
            iterations: self.dagger_iterations,
            episodes: self.episodes,
            seed: self.seed.seed,
            representation: self.representation.into(),
            search_iterations: self.search_iterations,
            actions: self.actions.spec(),
            realise: self.realise.clone(),
            research_iterations: self.research_search_iterations,
            select_best: !self.last,
            progress: progress(),
            max_iteration_samples: self.max_iteration_samples,
            beta: self.beta,
            beta_per: self.beta_per.into(),
            decision_rows: self.decision_rows,
            select_episodes: self.select_episodes,
            final_rows: self.final_rows,
            ..DaggerOptions::default()
        }
    }

    /// Runs DAgger; one line per iteration and the iterate written.
    pub fn run(&self) -> anyhow::Result<String> {
        super::install_ctrlc();
        let mut opts = self.options();
        if let Some(x) = self.shards.exchange()? {
            if !opts.model_out.to_string_lossy().contains("{I}") {
                anyhow::bail!(
                    "--model-out {}: with --shard every shard writes its own iteration traces and models; put {{I}} (the shard's index) in the path",
                    opts.model_out.display()
                );
            }
            opts.model_out = x.shard.path(&opts.model_out);
            opts.shards = Some(x);
        }
        let run = dagger(&opts, &super::STOP)?;
        Ok(format_iterations(&run, &opts.model_out))
    }
}

/// Options of `qsrmicro reproduce`.
#[derive(clap::Args)]
pub struct ReproduceArgs {
    /// A small run: 20 recorded episodes, 10 search iterations, 20/10 benchmark episodes,
    /// 1 DAgger iteration of 10 episodes.
    ///
    /// Without it: 150 recorded episodes, 20 search iterations (60 for the enemy-frame
    /// model on Fall of the Empire; metric 5), 100/30 benchmark episodes, 5 DAgger
    /// iterations of 30 episodes (60 for the enemy-frame model on 2 Dragoons vs 3
    /// Hydralisks; 15 iterations for the enemy-frame model on Fall of the Empire, its
    /// iterate chosen on 30 common selection episodes).
    #[arg(long)]
    pub quick: bool,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Directory of the map files.
    #[arg(long, default_value = "maps")]
    pub maps: PathBuf,
    /// Where the run's traces and models go.
    #[arg(long, default_value = "target/reproduce")]
    pub work: PathBuf,
    /// The results page to write (plots go to plots/ next to it).
    #[arg(long, default_value = "docs/results.md")]
    pub doc: PathBuf,
    /// Also copy the trained models into this directory (e.g. models, to ship them).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Skip the training-data study.
    #[arg(long)]
    pub no_data_study: bool,
    /// Skip the human study (run on kiting and 2 Dragoons vs 3 Hydralisks, the maps the
    /// human-like demonstrators are calibrated on; its page goes beside the results page).
    #[arg(long)]
    pub no_human_study: bool,
    /// Traces people recorded in the browser client (`ui --record DIR`), joining the human
    /// study as real subjects.
    #[arg(long)]
    pub human_traces: Option<PathBuf>,
    /// Candidates the representation search evaluates per QSR model, for every model
    /// (default 20, 60 for the enemy-frame model on the corridors; 10 with --quick).
    #[arg(long, alias = "iterations")]
    pub search_iterations: Option<usize>,
    /// Candidates the representation search evaluates per metric model (default 5; 3 with
    /// --quick).
    #[arg(long, alias = "metric-iterations")]
    pub metric_search_iterations: Option<usize>,
    /// DAgger iterations on top of each plain QSR and metric model, for every model
    /// (default 5, 15 for the enemy-frame model on Fall of the Empire; 1 with --quick; 0: no
    /// DAgger).
    #[arg(long)]
    pub dagger_iterations: Option<u32>,
    /// Learner episodes per DAgger iteration, for every model (default 30, 60 for the
    /// enemy-frame model on 2 Dragoons vs 3 Hydralisks; 10 with --quick).
    #[arg(long)]
    pub dagger_episodes: Option<u32>,
    /// Choose every DAgger run's iterate by its score on N common selection episodes (0:
    /// each by its score in play; default: the enemy-frame model on Fall of the Empire on
    /// the map's benchmark episodes, the others by their score in play).
    #[arg(long)]
    pub select_episodes: Option<u32>,
    /// Run the study on these of its maps only (kiting, dragoons_vs_hydralisks,
    /// fall_of_the_empire; comma-separated or repeated; default: all three).
    #[arg(long, value_delimiter = ',')]
    pub only_map: Vec<String>,
    /// Expert episodes recorded per map (default 150; 20 with --quick).
    #[arg(long)]
    pub record_episodes: Option<u32>,
    /// Benchmark episodes per agent, on every map and in the training-data study
    /// (default 100, 30 on Fall of the Empire, 20 in the data study; 20, 10 and 10 with
    /// --quick).
    #[arg(long)]
    pub bench_episodes: Option<u32>,
    // With --shard every shard keeps its own traces and models: --work holds `{I}`.
    #[command(flatten)]
    pub shards: ExchangeArgs,
}

impl ReproduceArgs {
    /// The study's options; `command`: the command line, for the page.
    pub fn options(&self, command: String) -> ReproduceOptions {
        ReproduceOptions {
            quick: self.quick,
            seed: self.seed.seed,
            maps: self.maps.clone(),
            work: self.work.clone(),
            doc: self.doc.clone(),
            models: self.models.clone(),
            data_study: !self.no_data_study,
            human_study: !self.no_human_study,
            human_traces: self.human_traces.clone(),
            iterations: self.search_iterations,
            metric_iterations: self.metric_search_iterations,
            dagger_iterations: self.dagger_iterations,
            dagger_episodes: self.dagger_episodes,
            select_episodes: self.select_episodes,
            only_maps: self.only_map.clone(),
            record_episodes: self.record_episodes,
            bench_episodes: self.bench_episodes,
            progress: progress(),
            command,
            shards: None,
        }
    }

    /// Runs the study; its summary.
    pub fn run(&self) -> anyhow::Result<String> {
        super::install_ctrlc();
        let command = std::env::args()
            .skip(1)
            .fold("qsrmicro".to_string(), |c, x| c + " " + &x);
        let mut opts = self.options(command);
        if let Some(x) = self.shards.exchange()? {
            if !opts.work.to_string_lossy().contains("{I}") {
                anyhow::bail!(
                    "--work {}: with --shard every shard writes its own traces and models; put {{I}} (the shard's index) in the path",
                    opts.work.display()
                );
            }
            opts.work = x.shard.path(&opts.work);
            // Shard 1 writes the page and ships the models; the others' pages (the
            // same tables) stay in their work directories.
            if x.shard.index != 1 {
                opts.doc = opts.work.join("results.md");
                opts.models = None;
            }
            opts.shards = Some(x);
        }
        reproduce(&opts, &super::STOP)
    }
}
