//! The `qsrmicro` command line: parses arguments and calls the library.

use clap::{Parser, Subcommand};

/// Learn StarCraft: Brood War micro-management by observation with qualitative spatial relations.
#[derive(Parser)]
#[command(name = "qsrmicro", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List the unit types qsrmicro knows, with their BWAPI figures.
    Units,
    /// Play one episode of a map in the emulator and print its result.
    Play {
        /// Map file (maps/*.json).
        #[arg(long)]
        map: std::path::PathBuf,
        /// Agent of player 0 (builtin, expert, random, …).
        #[arg(long, default_value = "builtin")]
        agent: String,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print the result as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Benchmark agents on the same seeded episodes of a map.
    Bench {
        #[arg(long)]
        map: std::path::PathBuf,
        /// Comma-separated agents of player 0 (builtin, expert, random, learned:PATH).
        #[arg(
            long = "agents",
            alias = "agent",
            value_delimiter = ',',
            default_value = "builtin"
        )]
        agent: Vec<String>,
        #[arg(long, default_value_t = 100)]
        episodes: u32,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Run episodes on one core only.
        #[arg(long)]
        sequential: bool,
        /// Also write the table as CSV to this file.
        #[arg(long)]
        csv: Option<std::path::PathBuf>,
    },
    /// QSRlib-compatible mode: read a QSRlib CSV trace, print one JSON line per relation.
    Qsrlib {
        /// QSRlib CSV trace (header row; objects as name, x, y[, w, l] column groups).
        #[arg(long)]
        input: std::path::PathBuf,
        /// rcc5, rcc8, cardir, argd, mos, qtcbs, qtccs or qtcbcs.
        #[arg(long)]
        qsr: String,
        /// QSRlib's `dynamic_args` object, as JSON.
        #[arg(long)]
        args: Option<String>,
    },
    /// Fit C4.5 (as Weka's J48) on a train ARFF and score it on a test ARFF.
    C45(C45Args),
    /// Record an agent's play (player 0) on seeded episodes into a learning trace.
    Record {
        #[arg(long)]
        map: std::path::PathBuf,
        #[arg(long, default_value = "expert")]
        agent: String,
        /// Episodes to add (episode i is seeded as `bench` seeds it).
        #[arg(long, default_value_t = 150)]
        episodes: u32,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Trace file (.jsonl or .jsonl.gz); an existing trace of the same map and agent is appended to.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// Learn a behaviour model from traces (representation search, per-class model).
    Train(TrainArgs),
    /// Print a behaviour model's rules in QSR words.
    Explain {
        model: std::path::PathBuf,
        /// Most rules printed per tree.
        #[arg(long, default_value_t = 40)]
        max_rules: usize,
    },
    /// Export the data set of traces (default QSR representation) for Weka or sklearn.
    Export {
        #[arg(long, num_args = 1.., required = true)]
        traces: Vec<std::path::PathBuf>,
        #[arg(long, default_value = "arff")]
        format: String,
        /// Output file (.arff or .arff.gz).
        #[arg(long)]
        out: std::path::PathBuf,
        #[arg(long, default_value = "qsr")]
        representation: String,
        /// Temporal window: previous states concatenated (0-5).
        #[arg(long, default_value_t = 0)]
        window: u8,
        /// At most this many rows (a regular stride over the frames; 0 = all).
        #[arg(long, default_value_t = 0)]
        max_rows: usize,
    },
    /// Compare learners and QSR vs metric representations on traces (each after its own search).
    Compare {
        #[arg(long, num_args = 1.., required = true)]
        traces: Vec<std::path::PathBuf>,
        #[arg(long, value_delimiter = ',', default_value = "c45,nb,knn")]
        learners: Vec<String>,
        #[arg(long, value_delimiter = ',', default_value = "qsr,metric")]
        representations: Vec<String>,
        #[arg(long, default_value_t = 50)]
        iterations: usize,
        #[arg(long, default_value_t = 10)]
        folds: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value_t = 12000)]
        max_rows: usize,
        #[arg(long, default_value_t = 50000)]
        final_rows: usize,
        /// Save each model as DIR/LEARNER-REPR.json.
        #[arg(long)]
        models_dir: Option<std::path::PathBuf>,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Also cross-validate learn::'s reference learners (C4.5 with J48 parity, NB, kNN).
        #[arg(long)]
        reference: bool,
    },
    /// The thesis-style study end to end: record the expert, train QSR and metric models,
    /// benchmark everything, write docs/results.md with tables and SVG plots.
    Reproduce(ReproduceArgs),
    /// Map files.
    Maps {
        #[command(subcommand)]
        command: MapsCmd,
    },
    /// The emulator as a server: bots connect over TCP (protocol: bridge/PROTOCOL.md).
    Serve(ServeArgs),
    /// DAgger: the learner plays, the expert labels the states it visits, refit; repeat.
    Dagger(DaggerArgs),
    /// A bot process: plays an agent against a server (emulator or BWAPI relay).
    Bot(BotArgs),
}

/// Options of `qsrmicro serve`.
#[derive(clap::Args)]
struct ServeArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    map: std::path::PathBuf,
    /// TCP port (0: any free port; the address is printed on stderr).
    #[arg(long)]
    port: u16,
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Episodes to play, then exit.
    #[arg(long, default_value_t = 1)]
    episodes: u32,
    /// Run seed (episode seeds as in `qsrmicro bench`).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Record traces of the connected bot into this file (.gz: gzip).
    #[arg(long)]
    record: Option<std::path::PathBuf>,
    /// Print the `bench --json` object (plus network counts) at the end.
    #[arg(long)]
    json: bool,
    /// Step at 23.81 frames per second, never waiting for the bot.
    #[arg(long)]
    realtime: bool,
    /// Lock-step: milliseconds to wait for a frame's commands.
    #[arg(long, default_value_t = 1000)]
    deadline_ms: u32,
    /// Milliseconds a connection has to say hello.
    #[arg(long, default_value_t = 10_000)]
    handshake_timeout_ms: u64,
    /// Maximum line length, bytes.
    #[arg(long, default_value_t = qsrmicro::protocol::DEFAULT_MAX_LINE)]
    max_line: usize,
}

/// Options of `qsrmicro dagger`.
#[derive(clap::Args)]
struct DaggerArgs {
    #[arg(long)]
    map: std::path::PathBuf,
    /// The expert traces (plain LbO's data).
    #[arg(long, num_args = 1.., required = true)]
    traces: Vec<std::path::PathBuf>,
    /// Final model; each iteration's model and trace are kept next to it.
    #[arg(long)]
    model_out: std::path::PathBuf,
    /// A model already trained on the traces (else one is trained first).
    #[arg(long)]
    base_model: Option<std::path::PathBuf>,
    #[arg(long, default_value_t = 3)]
    iterations: u32,
    /// Learner episodes per iteration.
    #[arg(long, default_value_t = 50)]
    episodes: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// qsr or metric (for the base model trained here).
    #[arg(long, default_value = "qsr")]
    representation: String,
    /// Representation-search iterations of the base model trained here.
    #[arg(long, default_value_t = 100)]
    search_iterations: usize,
    /// Realisation options of the playing learner (e.g. `guard=1&commit=0`).
    #[arg(long, default_value = "")]
    realise: String,
    /// Representation-search iterations on the aggregated data at every iteration (0:
    /// refit the base model's representations).
    #[arg(long, default_value_t = 0)]
    research_iterations: usize,
    /// Output the last iterate instead of the best-scoring one.
    #[arg(long)]
    last: bool,
    /// Labelled samples kept per learner iteration (a seeded uniform draw; the expert
    /// traces are kept whole; 0: all).
    #[arg(long, default_value_t = qsrmicro::dagger::DEFAULT_MAX_ITERATION_SAMPLES)]
    max_iteration_samples: usize,
    /// β-mixing: iteration i plays the expert's command with probability BETA^i (0: the
    /// learner alone).
    #[arg(long, default_value_t = 0.0)]
    beta: f64,
    /// Where the β-mixture draws: `decision` (per unit and frame) or `episode`.
    #[arg(long, default_value = "decision")]
    beta_per: String,
    /// The refit also fits on every frame where the expert's label turns to or from idle
    /// or between moving and firing (as `train --decision-rows`).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    decision_rows: bool,
    /// Choose the output iterate by every iterate's score on the same N extra episodes
    /// (0: by the learner's score while it played the next iteration).
    #[arg(long, default_value_t = 0)]
    select_episodes: u32,
    /// Rows each refit fits on (a stride over the aggregated labelled samples, plus the
    /// decision rows; 0: all).
    #[arg(long, default_value_t = qsrmicro::dagger::DaggerOptions::default().final_rows)]
    final_rows: usize,
}

/// Options of `qsrmicro bot`.
#[derive(clap::Args)]
struct BotArgs {
    /// Server address, HOST:PORT.
    #[arg(long)]
    connect: String,
    /// Agent spec (builtin, expert, random, …).
    #[arg(long, default_value = "builtin")]
    agent: String,
    /// Episodes to play, then exit (default: until the server is gone).
    #[arg(long)]
    episodes: Option<u32>,
    /// Connection attempts after a failed one.
    #[arg(long, default_value_t = 50)]
    retries: u32,
    /// Milliseconds between connection attempts.
    #[arg(long, default_value_t = 100)]
    retry_ms: u64,
    /// Maximum line length, bytes.
    #[arg(long, default_value_t = qsrmicro::protocol::DEFAULT_MAX_LINE)]
    max_line: usize,
    /// Print the report as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum MapsCmd {
    /// Validate map files and print a summary of each.
    Check {
        #[arg(required = true)]
        files: Vec<std::path::PathBuf>,
    },
}

/// Options of `qsrmicro reproduce`.
#[derive(clap::Args)]
struct ReproduceArgs {
    /// A small run (20 recorded episodes, 10 search iterations, 20/10 benchmark episodes,
    /// 1 DAgger iteration of 10 episodes). Default: 150 recorded, 20 search iterations (60
    /// for the enemy-frame model on Fall of the Empire; metric 5), 100/30 benchmark
    /// episodes, 5 DAgger iterations of 30 episodes (60 for the enemy-frame model on 2
    /// Dragoons vs 3 Hydralisks; 15 iterations for the enemy-frame model on Fall of the
    /// Empire, its iterate chosen on 30 common selection episodes).
    #[arg(long)]
    quick: bool,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Directory of the map files.
    #[arg(long, default_value = "maps")]
    maps: std::path::PathBuf,
    /// Where the run's traces and models go.
    #[arg(long, default_value = "target/reproduce")]
    work: std::path::PathBuf,
    /// The results page to write (plots go to plots/ next to it).
    #[arg(long, default_value = "docs/results.md")]
    doc: std::path::PathBuf,
    /// Also copy the trained models into this directory (e.g. models, to ship them).
    #[arg(long)]
    models: Option<std::path::PathBuf>,
    /// Skip the training-data study.
    #[arg(long)]
    no_data_study: bool,
    /// Representation-search iterations per QSR model, for every model (default 20, 60 for
    /// the enemy-frame model on the corridors; 10 with --quick).
    #[arg(long)]
    iterations: Option<usize>,
    /// Iterations per metric model (default 5; 3 with --quick).
    #[arg(long)]
    metric_iterations: Option<usize>,
    /// DAgger iterations on top of each plain QSR and metric model, for every model
    /// (default 5, 15 for the enemy-frame model on Fall of the Empire; 1 with --quick; 0: no
    /// DAgger).
    #[arg(long)]
    dagger_iterations: Option<u32>,
    /// Learner episodes per DAgger iteration, for every model (default 30, 60 for the
    /// enemy-frame model on 2 Dragoons vs 3 Hydralisks; 10 with --quick).
    #[arg(long)]
    dagger_episodes: Option<u32>,
}

/// Options of `qsrmicro train`.
#[derive(clap::Args)]
struct TrainArgs {
    #[arg(long, num_args = 1.., required = true)]
    traces: Vec<std::path::PathBuf>,
    /// Model file to write (models/NAME.json); the search checkpoint goes to NAME.search.json.
    #[arg(long)]
    out: std::path::PathBuf,
    /// c45, nb or knn.
    #[arg(long, default_value = "c45")]
    learner: String,
    /// qsr or metric.
    #[arg(long, default_value = "qsr")]
    representation: String,
    /// Candidates the representation search evaluates.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Cross-validation folds (by episode).
    #[arg(long, default_value_t = 10)]
    folds: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rows the search scores on (a regular stride over the labelled frames; 0 = all).
    #[arg(long, default_value_t = 12000)]
    max_rows: usize,
    /// Rows the final model is fitted on (0 = all).
    #[arg(long, default_value_t = 50000)]
    final_rows: usize,
    /// Lambda of the L2 penalty on representation complexity.
    #[arg(long, default_value_t = 0.02)]
    penalty: f64,
    /// Action labels: star sectors of the target (fixed within the search).
    #[arg(long, default_value_t = 8)]
    action_sectors: u8,
    /// Action labels: move-target rings as WIDTHxCOUNT pixels.
    #[arg(long, default_value = "96x2")]
    action_move_rings: String,
    /// Action labels: attack-target rings as WIDTHxCOUNT pixels.
    #[arg(long, default_value = "64x2")]
    action_attack_rings: String,
    /// Action labels: qualitative health bins of the attack target (0 = off).
    #[arg(long, default_value_t = 0)]
    action_health: u8,
    /// Action labels: include the RCC5 region (walkability) of move targets.
    #[arg(long)]
    action_region: bool,
    /// Reference frame of the action labels and of the search's default state: map
    /// (sector 0 = east), enemy (towards the nearest enemy), facing (own heading) or handed
    /// (the enemy frame, reflected where the route to the goal turns left next: a mirrored
    /// map looks the same).
    #[arg(long, default_value = "map")]
    frame: String,
    /// Build the model from a saved search checkpoint instead of searching.
    #[arg(long)]
    from_search: Option<std::path::PathBuf>,
    /// Start the search with the shields calculus: auto (when the units have shields), on, off.
    #[arg(long)]
    shields: Option<String>,
    /// Also keep every frame where a unit starts or stops acting (to or from idle).
    #[arg(long)]
    decision_rows: Option<bool>,
    /// With the decision rows, also every frame where a unit turns from moving to firing or
    /// back (default true).
    #[arg(long)]
    attack_decisions: Option<bool>,
    /// Calculi switched on in the search's start representation (e.g. health_cmp,reach).
    #[arg(long, value_delimiter = ',')]
    start_calculi: Vec<String>,
}

/// Options of `qsrmicro c45` (J48's names in brackets).
#[derive(clap::Args)]
struct C45Args {
    /// Training data, ARFF or ARFF.gz (class = last attribute).
    #[arg(long)]
    train: std::path::PathBuf,
    /// Test data with the same attributes.
    #[arg(long)]
    test: std::path::PathBuf,
    /// Confidence factor for pruning (-C), read as a 32-bit float like J48.
    #[arg(long, default_value = "0.25")]
    cf: String,
    /// Minimum number of rows in at least two branches of a split (-M).
    #[arg(long, default_value_t = 2)]
    min_obj: usize,
    /// No pruning (-U); the tree is still collapsed.
    #[arg(long)]
    unpruned: bool,
    /// Prune without subtree raising (-S).
    #[arg(long)]
    no_raise: bool,
    /// Write one predicted class label per test row into this file.
    #[arg(long)]
    predictions: Option<std::path::PathBuf>,
    /// Print the tree in J48's text form (to stderr with --json).
    #[arg(long)]
    tree: bool,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match cli.command {
        Cmd::Units => {
            for t in qsrmicro::game::UnitType::ALL {
                let d = t.data();
                println!(
                    "{:<30} hp {:>3} sh {:>3} speed {:>5.2} px/frame range {:>3} px",
                    d.name,
                    d.hp,
                    d.shields,
                    d.top_speed(),
                    d.weapon.map_or(0, |w| w.max_range)
                );
            }
        }
        Cmd::Play {
            map,
            agent,
            seed,
            json,
        } => print!("{}", qsrmicro::bench::cli::play(&map, &agent, seed, json)?),
        Cmd::Bench {
            map,
            agent,
            episodes,
            seed,
            json,
            sequential,
            csv,
        } => print!(
            "{}",
            qsrmicro::bench::cli::bench(
                &map,
                &agent,
                episodes,
                seed,
                json,
                !sequential,
                csv.as_deref()
            )?
        ),
        Cmd::Record {
            map,
            agent,
            episodes,
            seed,
            out,
        } => {
            use std::io::IsTerminal;
            let opts = qsrmicro::run::record::RecordOptions {
                map,
                agent,
                episodes,
                seed,
                out,
                progress: std::io::stderr().is_terminal(),
            };
            // Ctrl-C stops after the episode in progress is written, then reports.
            qsrmicro::bench::cli::install_ctrlc();
            let r = qsrmicro::run::record::record(&opts, &qsrmicro::bench::cli::STOP)?;
            println!(
                "recorded {} episodes ({} frames, mean score {:.2}); {} holds {} episodes",
                r.written,
                r.frames,
                r.mean_score,
                opts.out.display(),
                r.total
            );
        }
        Cmd::Train(a) => {
            use qsrmicro::learn::lbo::{cli, labels::ActionSpec, train::TrainOptions};
            use std::io::IsTerminal;
            let rings = |s: &str| -> anyhow::Result<(u32, u8)> {
                let (w, n) = s.split_once('x').ok_or_else(|| {
                    anyhow::anyhow!("rings `{s}`: expected WIDTHxCOUNT, e.g. 96x2")
                })?;
                Ok((w.parse()?, n.parse()?))
            };
            let (mw, mn) = rings(&a.action_move_rings)?;
            let (aw, an) = rings(&a.action_attack_rings)?;
            let opts = TrainOptions {
                traces: a.traces,
                out: a.out,
                learner: a.learner,
                representation: cli::parse_repr(&a.representation)?,
                iterations: a.iterations,
                folds: a.folds,
                seed: a.seed,
                max_rows: a.max_rows,
                final_rows: a.final_rows,
                penalty: a.penalty,
                actions: ActionSpec {
                    sectors: a.action_sectors,
                    move_ring_width: mw,
                    move_rings: mn,
                    attack_ring_width: aw,
                    attack_rings: an,
                    health_bins: a.action_health,
                    region: a.action_region,
                    frame: a.frame.parse().map_err(anyhow::Error::msg)?,
                },
                progress: std::io::stderr().is_terminal(),
                shields: match a.shields.as_deref() {
                    None => TrainOptions::default().shields,
                    Some("auto") => None,
                    Some("on") => Some(true),
                    Some("off") => Some(false),
                    Some(o) => anyhow::bail!("--shields {o}: expected auto, on or off"),
                },
                decision_rows: a
                    .decision_rows
                    .unwrap_or(TrainOptions::default().decision_rows),
                attack_decisions: a
                    .attack_decisions
                    .unwrap_or(TrainOptions::default().attack_decisions),
                start_calculi: a.start_calculi,
                from_search: a.from_search,
            };
            print!("{}", cli::train_cmd(&opts)?);
        }
        Cmd::Explain { model, max_rules } => {
            print!(
                "{}",
                qsrmicro::learn::lbo::cli::explain_cmd(&model, max_rules)?
            )
        }
        Cmd::Export {
            traces,
            format,
            out,
            representation,
            window,
            max_rows,
        } => {
            use qsrmicro::learn::lbo::{ActionSpec, StateSpec, cli};
            let state = StateSpec {
                kind: cli::parse_repr(&representation)?,
                window,
                ..StateSpec::default()
            };
            print!(
                "{}",
                cli::export_cmd(
                    &traces,
                    &format,
                    &out,
                    &state,
                    &ActionSpec::default(),
                    max_rows
                )?
            );
        }
        Cmd::Compare {
            traces,
            learners,
            representations,
            iterations,
            folds,
            seed,
            max_rows,
            final_rows,
            models_dir,
            json,
            reference,
        } => {
            use qsrmicro::learn::lbo::{ActionSpec, cli, study};
            use std::io::IsTerminal;
            let opts = study::CompareOptions {
                traces,
                learners,
                representations: representations
                    .iter()
                    .map(|r| cli::parse_repr(r))
                    .collect::<anyhow::Result<_>>()?,
                iterations,
                folds,
                seed,
                max_rows,
                final_rows,
                penalty: 0.02,
                actions: ActionSpec::default(),
                models_dir,
                progress: std::io::stderr().is_terminal(),
                reference,
            };
            let r = study::compare(&opts)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                print!("{}", study::format_report(&r));
            }
        }
        Cmd::Reproduce(a) => {
            use std::io::IsTerminal;
            qsrmicro::bench::cli::install_ctrlc();
            let opts = qsrmicro::study::ReproduceOptions {
                quick: a.quick,
                seed: a.seed,
                maps: a.maps,
                work: a.work,
                doc: a.doc,
                models: a.models,
                data_study: !a.no_data_study,
                iterations: a.iterations,
                metric_iterations: a.metric_iterations,
                dagger_iterations: a.dagger_iterations,
                dagger_episodes: a.dagger_episodes,
                progress: std::io::stderr().is_terminal(),
                command: std::env::args()
                    .skip(1)
                    .fold("qsrmicro".to_string(), |c, x| c + " " + &x),
            };
            print!(
                "{}",
                qsrmicro::study::reproduce(&opts, &qsrmicro::bench::cli::STOP)?
            );
        }
        Cmd::Maps {
            command: MapsCmd::Check { files },
        } => print!("{}", qsrmicro::bench::cli::check_maps(&files)?),
        Cmd::Qsrlib { input, qsr, args } => {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            qsrmicro::qsr::qsrlib::run(&input, &qsr, args.as_deref(), &mut out)?;
            std::io::Write::flush(&mut out)?;
        }
        Cmd::C45(a) => {
            use qsrmicro::learn::c45::{C45Options, run::run};
            let options = C45Options {
                confidence: C45Options::parse_confidence(&a.cf)?,
                min_obj: a.min_obj,
                pruned: !a.unpruned,
                subtree_raising: !a.no_raise,
                collapse: true,
            };
            let report = run(&a.train, &a.test, &options)?;
            if let Some(p) = &a.predictions {
                let text: String = report
                    .predictions
                    .iter()
                    .map(|l| format!("{l}\n"))
                    .collect();
                std::fs::write(p, text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            }
            if a.tree {
                if a.json {
                    eprint!("{}", report.tree)
                } else {
                    print!("{}", report.tree)
                }
            }
            if a.json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!(
                    "leaves {} size {} test accuracy {:.4} R_K {:.4} fit {:.3} s",
                    report.leaves,
                    report.size,
                    report.test_accuracy,
                    report.r_k,
                    report.fit_seconds
                );
            }
        }
        Cmd::Serve(a) => {
            let mut o = qsrmicro::net::ServeOptions::new(a.map, a.port);
            o.bind = a.bind;
            o.episodes = a.episodes;
            o.seed = a.seed;
            o.record = a.record;
            o.realtime = a.realtime;
            o.deadline_ms = a.deadline_ms;
            o.handshake_timeout_ms = a.handshake_timeout_ms;
            o.max_line = a.max_line;
            print!("{}", qsrmicro::net::serve::serve_cli(&o, a.json)?)
        }
        Cmd::Dagger(a) => {
            use std::io::IsTerminal;
            qsrmicro::bench::cli::install_ctrlc();
            let opts = qsrmicro::dagger::DaggerOptions {
                map: a.map,
                traces: a.traces,
                model_out: a.model_out,
                base_model: a.base_model,
                iterations: a.iterations,
                episodes: a.episodes,
                seed: a.seed,
                representation: qsrmicro::learn::lbo::cli::parse_repr(&a.representation)?,
                search_iterations: a.search_iterations,
                realise: a.realise,
                research_iterations: a.research_iterations,
                select_best: !a.last,
                progress: std::io::stderr().is_terminal(),
                max_iteration_samples: a.max_iteration_samples,
                beta: a.beta,
                beta_per: a.beta_per.parse().map_err(anyhow::Error::msg)?,
                decision_rows: a.decision_rows,
                select_episodes: a.select_episodes,
                final_rows: a.final_rows,
                ..Default::default()
            };
            let its = qsrmicro::dagger::dagger(&opts, &qsrmicro::bench::cli::STOP)?;
            print!(
                "{}",
                qsrmicro::dagger::format_iterations(&its, &opts.model_out)
            );
        }
        Cmd::Bot(a) => {
            let mut o = qsrmicro::net::BotOptions::new(&a.connect, &a.agent);
            o.episodes = a.episodes;
            o.retries = a.retries;
            o.retry_ms = a.retry_ms;
            o.max_line = a.max_line;
            print!("{}", qsrmicro::net::bot::bot_cli(&o, a.json)?)
        }
    }
    Ok(())
}
