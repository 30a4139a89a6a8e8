//! `qsrmicro reproduce [--quick]`: the thesis-style study end to end, in one run — record
//! the expert on each benchmark map, train QSR and metric models from its traces (with
//! and without qualitative health on the corridors), benchmark every agent on the same
//! held-out seeded episodes (each multi-component model with the combination of its
//! components that plays better, [`combination`]), play the shipped-model candidates on the held-out map
//! variants, run the training-data study, and write `docs/results.md` with the tables and
//! SVG plots (`docs/plots/*.svg`).
//!
//! Recorded episodes use seed S, benchmarks seed S + 1000, so no benchmark episode was
//! seen in training.

pub mod combination;
pub mod data;
pub mod human;

use crate::bench::svg::{Series, line_plot};
use crate::bench::{AgentResult, BenchOptions, BenchReport, headline, run_bench_episodes};
use crate::learn::lbo::BehaviourModel;
use crate::learn::lbo::features::{ReprKind, StateSpec};
use crate::learn::lbo::labels::ActionSpec;
use crate::learn::lbo::observed::Observed;
use crate::learn::lbo::train::TrainOptions;
use crate::learn::lbo::train::train_observed;
use crate::run::record::{RecordOptions, record, record_exchanged};
use crate::run::report::score_cell;
use crate::sim::{EpisodeResult, Scenario, Scoring};
use anyhow::Context;
use data::{rank_by_new_states, subset};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// What to run.
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    pub quick: bool,
    pub seed: u64,
    /// Directory of the map files (`maps/`).
    pub maps: PathBuf,
    /// Where traces and models of this run go.
    pub work: PathBuf,
    /// The results page to write (`docs/results.md`); plots go to `plots/` next to it.
    pub doc: PathBuf,
    /// Also copy the trained models here (`models/`, gzip-compressed), as the shipped models.
    pub models: Option<PathBuf>,
    /// Run the training-data study.
    pub data_study: bool,
    /// Run the human study ([`human::human_study`]) on the calibrated maps among those
    /// run, writing its page `human-study.md` beside the results page, which links it.
    pub human_study: bool,
    /// Traces people recorded in the browser client, joining the human study.
    pub human_traces: Option<PathBuf>,
    /// Representation-search iterations per QSR model, for every model (default 20, 60
    /// for the enemy-frame model on the corridors; 10 with `quick`).
    pub iterations: Option<usize>,
    /// Iterations per metric model (default 5, 3 with `quick`): numeric C4.5 splits make
    /// a metric candidate about 25× slower to score than a QSR one.
    pub metric_iterations: Option<usize>,
    /// DAgger iterations after each plain-LbO model, for every model (default 5, 15 for
    /// the enemy-frame model on the corridors; 1 with `quick`; 0: none).
    pub dagger_iterations: Option<u32>,
    /// Learner episodes per DAgger iteration for every model (default: 30, 60 for the
    /// enemy-frame model on 2 Dragoons vs 3 Hydralisks; 10 with `quick`).
    pub dagger_episodes: Option<u32>,
    /// Common selection episodes every DAgger run's iterate is chosen on (0: each by its
    /// score in play; default: the enemy-frame model's on a plan with its own DAgger
    /// iterations, on the map's benchmark episodes, and 0 for the others).
    pub select_episodes: Option<u32>,
    /// The maps to run, by name (`kiting`, …; empty: every benchmark map of the study).
    pub only_maps: Vec<String>,
    /// Expert episodes recorded per map (default 150, 20 with `quick`).
    pub record_episodes: Option<u32>,
    /// Benchmark episodes per agent on every map and in the training-data study
    /// (default 100, 30 on the corridors, 20 in the data study; 20, 10 and 10 with
    /// `quick`).
    pub bench_episodes: Option<u32>,
    pub progress: bool,
    /// The command line, for the page.
    pub command: String,
    /// As one shard of a study run by concurrent processes: the recordings, the
    /// representation searches, DAgger's rollouts and iterate selections and the
    /// benchmarks are split between the shards through the exchange's directory (each
    /// step in a directory or file of its own). Every shard trains the same models and
    /// writes the same tables.
    pub shards: Option<crate::shard::Exchange>,
}

/// One benchmark map of the study.
struct Plan {
    name: &'static str,
    held_out: &'static str,
    record: u32,
    bench: u32,
    /// Also train a QSR model without qualitative health in the attack labels.
    no_health_variant: bool,
    /// Learner episodes per DAgger iteration (unless `--dagger-episodes` says).
    dagger_episodes: u32,
    /// The same for the enemy-frame QSR model.
    enemy_dagger_episodes: u32,
    /// DAgger iterations of the enemy-frame QSR model, where it differs from the other
    /// models' (unless `--dagger-iterations` says); its iterates are then compared on
    /// `bench` common selection episodes, not by their scores in play.
    enemy_dagger_iterations: Option<u32>,
    /// Representation-search iterations of the enemy-frame QSR model, where they differ
    /// from the other QSR models' (unless `--iterations` says).
    enemy_search_iterations: Option<usize>,
    /// The frame of the "enemy frame" model: `Enemy`, or `Handed` where the route to the
    /// goal turns (the same frame reflected where it turns left, so that the held-out
    /// mirror image looks the same).
    enemy_frame: crate::qsr::Frame,
}

fn plans(quick: bool) -> Vec<Plan> {
    // The figures: 150 recorded expert episodes per map, 100 benchmark episodes
    // (30 on the corridors, whose learned episodes run up to the 40 000-frame guard).
    let (rec, bench, corridor) = if quick { (20, 20, 10) } else { (150, 100, 30) };
    // Learner episodes per DAgger iteration. The enemy-frame model on 2 Dragoons vs 3
    // Hydralisks: 60 (its episodes are short, ≈ 450 frames against kiting's ≈ 3 200): it
    // benchmarked 91 % on average (8 DAgger seeds: 84–96 %) against 82 % (74–90 %) with 30,
    // better in 7 of the 8 runs, on the rotated map 87 % against 80 %, for ≈ 6 s more
    // CPU. Not the map-frame model: 77 % with 60 against 83 % with 30 (3 seeds each).
    // docs/experiments/dagger.md.
    let (dagger, dagger_2v3) = if quick { (10, 10) } else { (30, 60) };
    // The enemy-frame model on the corridors: 15 iterations, the iterate chosen on 30
    // common selection episodes. Its iterates still improve after 5 (on those episodes
    // 16.67 for iterate 4, 18.43 for 10, 18.60 for 15); the map-frame model's do not
    // (15.20 kills after 12 iterations, 16.77 after 5). docs/experiments/dagger.md.
    let fote_enemy_iterations = (!quick).then_some(15);
    // Its representation search: 60 iterations. With 20 the search's draw decides (15
    // DAgger iterations on bases of search seeds 1 and 2: 17.53 and 17.77 kills); 60
    // found a better base (CV R_K 0.724 against 0.709, 12 components against 8), and
    // DAgger on it scored 18.37, keeping 90 % on the mirrored map against 79 %.
    // docs/experiments/search-iterations.md.
    let fote_enemy_search = (!quick).then_some(60);
    // Its frame: the handed one. The enemy frame only rotates, so on the mirrored map its
    // DAgger models kept 76 % and 87 % of their score (two draws; 81 % and 87 % on 100
    // other episodes); the handed one keeps 97 % (94 % on the 100 others), at 93 % of the
    // expert on the map against 98 % and 92 %. docs/experiments/frames.md.
    use crate::qsr::Frame;
    vec![
        Plan {
            name: "kiting",
            held_out: "kiting_resized",
            record: rec,
            bench,
            no_health_variant: false,
            dagger_episodes: dagger,
            enemy_dagger_episodes: dagger,
            enemy_dagger_iterations: None,
            enemy_search_iterations: None,
            enemy_frame: Frame::Enemy,
        },
        Plan {
            name: "dragoons_vs_hydralisks",
            held_out: "dragoons_vs_hydralisks_rotated",
            record: rec,
            bench,
            no_health_variant: false,
            dagger_episodes: dagger,
            enemy_dagger_episodes: dagger_2v3,
            enemy_dagger_iterations: None,
            enemy_search_iterations: None,
            enemy_frame: Frame::Enemy,
        },
        Plan {
            name: "fall_of_the_empire",
            held_out: "fall_of_the_empire_mirrored",
            record: rec,
            bench: corridor,
            no_health_variant: true,
            dagger_episodes: dagger,
            enemy_dagger_episodes: dagger,
            enemy_dagger_iterations: fote_enemy_iterations,
            enemy_search_iterations: fote_enemy_search,
            enemy_frame: Frame::Handed,
        },
    ]
}

/// The study's plans of `opts`: the maps `opts.only_maps` names (every map when empty;
/// an unknown name is an error listing the study's maps), with the recorded and
/// benchmark episodes the options set.
fn selected_plans(opts: &ReproduceOptions) -> anyhow::Result<Vec<Plan>> {
    let all = plans(opts.quick);
    if let Some(bad) = opts
        .only_maps
        .iter()
        .find(|m| !all.iter().any(|p| p.name == m.as_str()))
    {
        let names: Vec<&str> = all.iter().map(|p| p.name).collect();
        anyhow::bail!(
            "--only-map {bad}: not a map of the study (its maps: {})",
            names.join(", ")
        );
    }
    Ok(all
        .into_iter()
        .filter(|p| opts.only_maps.is_empty() || opts.only_maps.iter().any(|m| m == p.name))
        .map(|p| Plan {
            record: opts.record_episodes.unwrap_or(p.record),
            bench: opts.bench_episodes.unwrap_or(p.bench),
            ..p
        })
        .collect())
}

/// Learner episodes per DAgger iteration of the model `label` on `plan`'s map (`given`:
/// the command line's `--dagger-episodes`, for every model).
fn dagger_episodes_of(plan: &Plan, label: &str, given: Option<u32>) -> u32 {
    given.unwrap_or(if label == ENEMY_FRAME {
        plan.enemy_dagger_episodes
    } else {
        plan.dagger_episodes
    })
}

/// The plan's own DAgger iterations for the model `label`, when they apply: the
/// enemy-frame model of a plan that sets them, unless `given` (the command line's
/// `--dagger-iterations`) sets every model's. Such a run's iterates are compared on
/// common selection episodes.
fn own_dagger_iterations(plan: &Plan, label: &str, given: Option<u32>) -> Option<u32> {
    plan.enemy_dagger_iterations
        .filter(|_| given.is_none() && label == ENEMY_FRAME)
}

/// A count for the page with the models that differ from it: "20", or "20 (60 for …)".
fn with_exceptions(common: impl std::fmt::Display, other: &[String]) -> String {
    if other.is_empty() {
        common.to_string()
    } else {
        format!("{common} ({})", other.join(", "))
    }
}

/// Representation-search iterations of the QSR model `label` on `plan`'s map: the plan's
/// own for its enemy-frame model, unless `given` (the command line's `--iterations`) sets
/// every model's, else `common`.
fn search_iterations_of(plan: &Plan, label: &str, given: Option<usize>, common: usize) -> usize {
    given.unwrap_or(if label == ENEMY_FRAME {
        plan.enemy_search_iterations.unwrap_or(common)
    } else {
        common
    })
}

/// The representation-search iterations per QSR model, for the page: "20", or "20 (60
/// for the enemy-frame model on fall_of_the_empire)".
fn search_iterations_text(plans: &[Plan], common: usize, given: Option<usize>) -> String {
    let every = given.unwrap_or(common);
    let other: Vec<String> = plans
        .iter()
        .map(|p| (p, search_iterations_of(p, ENEMY_FRAME, given, common)))
        .filter(|&(_, n)| n != every)
        .map(|(p, n)| format!("{n} for the enemy-frame model on {}", p.name))
        .collect();
    with_exceptions(every, &other)
}

/// The DAgger iterations, for the page: "5", or "5 (15 for the enemy-frame model on
/// fall_of_the_empire)".
fn dagger_iterations_text(plans: &[Plan], common: u32, given: Option<u32>) -> String {
    let other: Vec<String> = plans
        .iter()
        .filter_map(|p| {
            own_dagger_iterations(p, ENEMY_FRAME, given)
                .filter(|&n| n != common)
                .map(|n| format!("{n} for the enemy-frame model on {}", p.name))
        })
        .collect();
    let common = given.unwrap_or(common);
    with_exceptions(common, &other)
}

/// The label of the enemy-frame QSR model.
const ENEMY_FRAME: &str = "qsr, enemy frame";

/// The learner episodes per DAgger iteration, for the page: "30", or "30 (60 for the
/// enemy-frame model on dragoons_vs_hydralisks)" where a map's model plays its own number;
/// `given` (the command line's `--dagger-episodes`) holds for every model.
fn dagger_episodes_text(plans: &[Plan], given: Option<u32>) -> String {
    let common = given.unwrap_or(plans.first().map_or(0, |p| p.dagger_episodes));
    let mut other = Vec::new();
    for p in plans.iter().filter(|_| given.is_none()) {
        if p.dagger_episodes != common {
            other.push(format!("{} on {}", p.dagger_episodes, p.name));
        }
        if p.enemy_dagger_episodes != common {
            other.push(format!(
                "{} for the enemy-frame model on {}",
                p.enemy_dagger_episodes, p.name
            ));
        }
    }
    with_exceptions(common, &other)
}

/// Attack labels with qualitative health of the target (3 bins), the thesis's
/// "qualitative health" models.
fn with_health() -> ActionSpec {
    crate::learn::lbo::train::default_actions()
}

/// Representation-search iterations of the QSR models without an exception of their own.
fn common_search_iterations(quick: bool) -> usize {
    if quick {
        10
    } else {
        crate::learn::lbo::train::DEFAULT_SEARCH_ITERATIONS
    }
}

/// The training options of one model of the study: `iterations` search candidates and
/// `actions` labels on the trace `trace`, with the study's folds and seed.
fn train_options(
    trace: &Path,
    out: PathBuf,
    kind: ReprKind,
    iterations: usize,
    actions: ActionSpec,
    opts: &ReproduceOptions,
) -> TrainOptions {
    TrainOptions {
        traces: vec![trace.to_path_buf()],
        shards: search_shards(opts, &out),
        out,
        representation: kind,
        iterations,
        folds: crate::learn::lbo::train::DEFAULT_FOLDS,
        seed: opts.seed,
        actions,
        progress: opts.progress,
        ..TrainOptions::default()
    }
}

/// A sharded study's exchange for the step that writes `out`: a directory of the
/// exchange's own per step, named by the file (the same on every shard).
fn step_exchange(opts: &ReproduceOptions, out: &Path) -> Option<crate::shard::Exchange> {
    let stem = out
        .file_stem()
        .map_or(String::new(), |s| s.to_string_lossy().to_string());
    opts.shards.as_ref().map(|x| crate::shard::Exchange {
        dir: x.dir.join(stem),
        ..x.clone()
    })
}

/// A sharded study's search shards for the model written to `out`.
fn search_shards(
    opts: &ReproduceOptions,
    out: &Path,
) -> Option<crate::learn::lbo::search::SearchShards> {
    step_exchange(opts, out).map(|exchange| crate::learn::lbo::search::SearchShards {
        exchange,
        job: "train".into(),
    })
}

/// The training options of the study's plain QSR model of a map (the `qsr` row, shipped
/// as `models/MAP.json.gz`), trained from `trace` into `out`.
pub fn plain_qsr_options(opts: &ReproduceOptions, trace: &Path, out: PathBuf) -> TrainOptions {
    let iterations = opts
        .iterations
        .unwrap_or(common_search_iterations(opts.quick));
    train_options(trace, out, ReprKind::Qsr, iterations, with_health(), opts)
}

/// What the results page prints about a model: its vocabulary's size, its components and
/// its cross-validated scores. Kept instead of the model itself, which on the corridors
/// takes 0.2–0.5 GB once loaded; the bench loads its own copy.
struct ModelFigures {
    classes: usize,
    components: usize,
    cv_accuracy: f64,
    cv_r_k: f64,
}

impl ModelFigures {
    fn of(m: &BehaviourModel) -> Self {
        ModelFigures {
            classes: m.actions.labels.len(),
            components: m.components.len(),
            cv_accuracy: m.provenance.cv_accuracy,
            cv_r_k: m.provenance.cv_r_k,
        }
    }
}

/// A trained model and its summary line.
struct Trained {
    label: String,
    path: PathBuf,
    figures: ModelFigures,
    seconds: f64,
    /// How the components' distributions combine, as chosen in play (`None`: one
    /// component, or not measured; for a DAgger model, its base model's choice).
    combination: Option<combination::CombinationChoice>,
    /// DAgger iterations on top of plain LbO (0: plain; its CV scores are then the base
    /// model's, not recomputed).
    dagger: u32,
    /// The learner's mean score while it played each DAgger iteration's episodes, then
    /// the last iterate's on its evaluation episodes (iterates 0..=dagger).
    dagger_scores: Vec<f64>,
    /// The iterate shipped (the best-scoring).
    dagger_chosen: u32,
    /// Common selection episodes the iterate was chosen on (0: chosen by its score in
    /// play), and every iterate's mean score on them (empty when not measured).
    dagger_selection: (u32, Vec<f64>),
}

/// Everything measured on one map.
struct MapResult {
    name: &'static str,
    scoring: Scoring,
    recorded: u32,
    expert_trace_score: f64,
    models: Vec<Trained>,
    report: BenchReport,
    episodes: Vec<Vec<EpisodeResult>>,
    held_out: Option<(String, BenchReport)>,
    /// The realisation step, one change at a time (plain QSR model and the oracle).
    ablation: Option<BenchReport>,
    /// The QSR models alone and with the expert in the `ready` and `cooling` phases
    /// ([`crate::agents::handover`]): (model label, its three results).
    handover: Vec<(String, [AgentResult; 3])>,
}

/// One point of the data study.
struct StudyPoint {
    label: String,
    percent: f64,
    episodes: u32,
    result: AgentResult,
}

/// Benchmarks `specs` on `scenario` as `bopts` says: in this process, or in a sharded
/// study as this shard's block of the episodes of exchange step `step`, every shard
/// ending with the whole report.
fn bench(
    opts: &ReproduceOptions,
    scenario: &Scenario,
    specs: &[String],
    bopts: &BenchOptions,
    step: &str,
    stop: &AtomicBool,
) -> anyhow::Result<(BenchReport, Vec<Vec<EpisodeResult>>)> {
    match &opts.shards {
        None => Ok(run_bench_episodes(scenario, specs, bopts, stop)?),
        Some(x) => crate::bench::part::run_exchanged(scenario, specs, bopts, x, step, stop),
    }
}

/// A headline score as the page prints it: kills to two decimals, a win rate in %.
fn score_text(scoring: Scoring, v: f64) -> String {
    match scoring {
        Scoring::Kills => format!("{v:.2}"),
        Scoring::WinLoss => format!("{:.0} %", 100.0 * v),
    }
}

fn stopped(stop: &AtomicBool) -> bool {
    stop.load(Ordering::Relaxed)
}

/// Runs the study and writes the page; returns a short summary for the terminal.
pub fn reproduce(opts: &ReproduceOptions, stop: &AtomicBool) -> anyhow::Result<String> {
    let search_common = common_search_iterations(opts.quick);
    let iterations = opts.iterations.unwrap_or(search_common);
    let plans = selected_plans(opts)?;
    let search_iterations_page = search_iterations_text(&plans, search_common, opts.iterations);
    let metric_iterations = opts
        .metric_iterations
        .unwrap_or(if opts.quick { 3 } else { 5 });
    let dagger_iterations = opts
        .dagger_iterations
        .unwrap_or(if opts.quick { 1 } else { 5 });
    let dagger_episodes = dagger_episodes_text(&plans, opts.dagger_episodes);
    let dagger_iterations_page =
        dagger_iterations_text(&plans, dagger_iterations, opts.dagger_iterations);
    std::fs::create_dir_all(&opts.work).with_context(|| opts.work.display().to_string())?;
    let mut maps = Vec::new();
    let mut study = Vec::new();
    let mut study_map = None;
    for plan in plans {
        if stopped(stop) {
            break;
        }
        let map_file = opts.maps.join(format!("{}.json", plan.name));
        let scenario = Scenario::load(&map_file)?;
        // 1. Record the expert.
        let trace = opts.work.join(format!("{}.expert.trace.gz", plan.name));
        if trace.exists() {
            std::fs::remove_file(&trace).with_context(|| trace.display().to_string())?;
        }
        let ropts = RecordOptions {
            map: map_file.clone(),
            agent: "expert".into(),
            episodes: plan.record,
            seed: opts.seed,
            out: trace.clone(),
            noise: None,
            progress: opts.progress,
        };
        let rec = match &opts.shards {
            None => record(&ropts, stop)?,
            Some(x) => record_exchanged(&ropts, x, &format!("record-{}", plan.name), stop)?,
        };
        tracing::info!("{}: recorded {} expert episodes", plan.name, rec.written);
        // 2. Train QSR and metric models from the same samples.
        let data = Observed::from_traces(&[&trace])?;
        let mut variants: Vec<(&'static str, ReprKind, ActionSpec, String)> = vec![
            (
                "qsr",
                ReprKind::Qsr,
                with_health(),
                format!("{}-qsr", plan.name),
            ),
            (
                "metric",
                ReprKind::Metric,
                with_health(),
                format!("{}-metric", plan.name),
            ),
        ];
        // The same QSR model with state and actions in the nearest enemy's frame
        // (`train --frame enemy`; `--frame handed` on the corridors): what carries over to
        // a rotated or mirrored map.
        variants.push((
            ENEMY_FRAME,
            ReprKind::Qsr,
            ActionSpec {
                frame: plan.enemy_frame,
                ..with_health()
            },
            format!("{}-{}", plan.name, plan.enemy_frame.name()),
        ));
        if plan.no_health_variant {
            variants.push((
                "qsr, no health",
                ReprKind::Qsr,
                ActionSpec::default(),
                format!("{}-nohealth", plan.name),
            ));
        }
        let mut models = Vec::new();
        for (label, kind, actions, file) in variants {
            if stopped(stop) {
                break;
            }
            let path = opts.work.join(format!("{file}.json"));
            let t0 = std::time::Instant::now();
            let iterations = if kind == ReprKind::Metric {
                metric_iterations
            } else {
                search_iterations_of(&plan, label, opts.iterations, search_common)
            };
            let model = train_observed(
                &data,
                &train_options(&trace, path.clone(), kind, iterations, actions, opts),
            )?;
            // 2a. The combination of its components, chosen in play (DAgger keeps it).
            let combination = if stopped(stop) {
                None
            } else {
                combination::choose_in_play(
                    &path,
                    &model,
                    &scenario,
                    plan.bench,
                    opts.seed,
                    |specs, b| {
                        let step = format!("combination-{file}");
                        Ok(bench(opts, &scenario, specs, b, &step, stop)?.0)
                    },
                )?
            };
            if let Some(dir) = &opts.models {
                ship(&path, dir, &file)?;
            }
            models.push(Trained {
                label: label.to_string(),
                path,
                figures: ModelFigures::of(&model),
                seconds: t0.elapsed().as_secs_f64(),
                combination,
                dagger: 0,
                dagger_scores: Vec::new(),
                dagger_chosen: 0,
                dagger_selection: (0, Vec::new()),
            });
        }
        // The expert's samples are read again only by the training-data study (kiting);
        // on the other maps they are freed before DAgger, which loads the trace itself
        // (on the corridors they take about 3 GB).
        let study_data = (opts.data_study && plan.name == "kiting").then_some(data);
        // 2b. DAgger on top of the plain QSR and metric models.
        if dagger_iterations > 0 {
            let plain: Vec<(String, PathBuf)> = models
                .iter()
                .filter(|m| ["qsr", "metric", "qsr, enemy frame"].contains(&m.label.as_str()))
                .map(|m| (m.label.clone(), m.path.clone()))
                .collect();
            for (label, base) in plain {
                if stopped(stop) {
                    break;
                }
                let t0 = std::time::Instant::now();
                let own = own_dagger_iterations(&plan, &label, opts.dagger_iterations);
                let n = own.unwrap_or(dagger_iterations);
                let select_episodes =
                    opts.select_episodes
                        .unwrap_or(if own.is_some() { plan.bench } else { 0 });
                let stem = base.file_stem().map(|s| s.to_string_lossy().to_string());
                let out = opts
                    .work
                    .join(format!("{}-dagger.json", stem.unwrap_or_default()));
                // Fresh iterations: this run's base model is new.
                for i in 0..=n {
                    let (m, t) = crate::dagger::iteration_paths(&out, i);
                    let _ = std::fs::remove_file(m);
                    let _ = std::fs::remove_file(t);
                }
                let run = crate::dagger::dagger(
                    &crate::dagger::DaggerOptions {
                        map: map_file.clone(),
                        traces: vec![trace.clone()],
                        model_out: out.clone(),
                        base_model: Some(base.clone()),
                        iterations: n,
                        episodes: dagger_episodes_of(&plan, &label, opts.dagger_episodes),
                        seed: opts.seed,
                        progress: opts.progress,
                        // At most 200,000 labelled learner samples per iteration (the
                        // expert's kept whole): the corridors' stalled episodes held
                        // 11.5 M (8.4 GB for one run; 14.5 GB for the study). docs/experiments/dagger.md.
                        max_iteration_samples: crate::dagger::DEFAULT_MAX_ITERATION_SAMPLES,
                        beta: crate::dagger::REPRODUCE_BETA,
                        beta_per: crate::dagger::REPRODUCE_BETA_PER,
                        select_episodes,
                        shards: step_exchange(opts, &out),
                        ..Default::default()
                    },
                    stop,
                )?;
                let its = &run.iterations;
                if its.len() as u32 == n {
                    // Shipped as e.g. `kiting-qsr-dagger.json.gz`, `kiting-metric-dagger.json.gz`;
                    // the recommended one as the map's own name.
                    if let (Some(dir), Some(name)) = (&opts.models, out.file_stem()) {
                        ship(
                            &out,
                            dir,
                            &shipped_name(&plan, &label, &name.to_string_lossy()),
                        )?;
                    }
                    let combination = models
                        .iter()
                        .find(|m| m.label == label)
                        .and_then(|m| m.combination.clone());
                    models.push(Trained {
                        label: format!("{label} + DAgger"),
                        combination,
                        figures: ModelFigures::of(&BehaviourModel::load(&out)?),
                        path: out,
                        seconds: t0.elapsed().as_secs_f64(),
                        dagger: n,
                        dagger_scores: crate::dagger::iterate_scores(its, run.final_score),
                        dagger_chosen: run.chosen,
                        dagger_selection: (select_episodes, run.selection_scores.clone()),
                    });
                }
            }
        }
        // 3. Benchmark everything on the same held-out episodes.
        let mut specs: Vec<String> = ["builtin", "random", "expert", "oracle"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        specs.extend(
            models
                .iter()
                .map(|m| format!("learned:{}", m.path.display())),
        );
        let bopts = BenchOptions {
            episodes: plan.bench,
            seed: opts.seed + 1000,
            progress: opts.progress,
            parallel: true,
            clock: crate::agents::timed::DecisionClock::Wall,
        };
        let (report, episodes) = bench(
            opts,
            &scenario,
            &specs,
            &bopts,
            &format!("bench-{}", plan.name),
            stop,
        )?;
        // 3b. The realisation step, one change at a time.
        let ablation = match models.iter().find(|m| m.label == "qsr") {
            Some(q) if !stopped(stop) => {
                let l = format!("learned:{}", q.path.display());
                let specs: Vec<String> = vec![
                    "expert".into(),
                    "oracle?raw=1".into(),
                    "oracle?nudge=0".into(),
                    "oracle?steer=0".into(),
                    "oracle".into(),
                    "oracle?sectors=16".into(),
                    format!("{l}?raw=1"),
                    format!("{l}?raw=1&guard=1"),
                    format!("{l}?raw=1&guard=1&commit=1"),
                    format!("{l}?raw=1&guard=1&commit=1&nudge=1"),
                    format!("{l}?raw=1&guard=1&commit=1&nudge=1&steer=1"),
                    l.clone(),
                ];
                let step = format!("ablation-{}", plan.name);
                Some(bench(opts, &scenario, &specs, &bopts, &step, stop)?.0)
            }
            _ => None,
        };
        // 3c. Where the QSR models lose their score: the expert in one phase of play.
        // Each model alone and the expert are step 3's results on the same episodes.
        let mut handover = Vec::new();
        let labels = ["qsr", "qsr + DAgger"];
        let chosen: Vec<(&Trained, &AgentResult)> = models
            .iter()
            .filter(|m| labels.contains(&m.label.as_str()))
            .filter_map(|m| {
                let spec = format!("learned:{}", m.path.display());
                report
                    .results
                    .iter()
                    .find(|a| a.agent == spec)
                    .map(|a| (m, a))
            })
            .collect();
        if !chosen.is_empty() && !stopped(stop) {
            let specs: Vec<String> = chosen
                .iter()
                .flat_map(|(m, _)| {
                    let l = format!("learned:{}", m.path.display());
                    [
                        format!("handover:ready:{l}"),
                        format!("handover:cooling:{l}"),
                    ]
                })
                .collect();
            let step = format!("handover-{}", plan.name);
            let mut r = bench(opts, &scenario, &specs, &bopts, &step, stop)?.0;
            // Interrupted: the results are partial and the table is left out.
            if !r.interrupted {
                // Their fraction of step 3's expert.
                if let Some(e) = report.results.iter().find(|a| a.agent == "expert") {
                    r.results.push(e.clone());
                    crate::bench::set_fractions(r.scoring, &mut r.results);
                }
                for (i, (m, alone)) in chosen.iter().enumerate() {
                    let (ready, cooling) = (&r.results[2 * i], &r.results[2 * i + 1]);
                    handover.push((
                        m.label.clone(),
                        [(*alone).clone(), ready.clone(), cooling.clone()],
                    ));
                }
            }
        }
        // 4. Held-out map variant: expert and the learned models, unchanged.
        let held_file = opts.maps.join(format!("{}.json", plan.held_out));
        let held_out = if held_file.exists() && !stopped(stop) {
            let hs = Scenario::load(&held_file)?;
            let mut hspecs = vec!["expert".to_string(), "oracle".to_string()];
            hspecs.extend(
                models
                    .iter()
                    .map(|m| format!("learned:{}", m.path.display())),
            );
            let step = format!("bench-{}", plan.held_out);
            let (r, _) = bench(opts, &hs, &hspecs, &bopts, &step, stop)?;
            Some((plan.held_out.to_string(), r))
        } else {
            None
        };
        // 5. Training-data study on the kiting map.
        if let Some(data) = &study_data
            && !stopped(stop)
        {
            // At most 10 search iterations per study model: eight models, and the study
            // compares data sizes, not representations (keeps the run near 15 minutes).
            let it = iterations.min(10);
            study = data_study(data, &scenario, &trace, &opts.work, it, opts, stop)?;
            study_map = Some(plan.name);
        }
        maps.push(MapResult {
            name: plan.name,
            scoring: scenario.scoring(),
            recorded: rec.written,
            expert_trace_score: rec.mean_score,
            models,
            report,
            episodes,
            held_out,
            ablation,
            handover,
        });
    }
    let human = if opts.human_study && !stopped(stop) {
        run_human_study(opts, &maps, stop)?
    } else {
        None
    };
    let page = write_page(
        opts,
        (
            search_iterations_page,
            metric_iterations,
            dagger_iterations_page,
            dagger_episodes,
        ),
        &maps,
        study_map,
        &study,
        human.as_ref(),
        stopped(stop),
    )?;
    Ok(page)
}

/// What the results page says of the human study `reproduce` ran.
struct HumanRun {
    /// Its page, beside the results page.
    page: PathBuf,
    /// The maps it ran on.
    maps: Vec<String>,
    /// One line per map (subjects, people's mean score, models).
    summary: Vec<String>,
}

/// Runs the human study on the calibrated maps among `maps` (none: nothing to run). Every
/// shard of a sharded run runs all of it, as every shard trains every model: the pages
/// are the same.
fn run_human_study(
    opts: &ReproduceOptions,
    maps: &[MapResult],
    stop: &AtomicBool,
) -> anyhow::Result<Option<HumanRun>> {
    let names: Vec<String> = maps
        .iter()
        .map(|m| m.name.to_string())
        .filter(|n| human::CALIBRATED_MAPS.contains(&n.as_str()))
        .collect();
    if names.is_empty() {
        return Ok(None);
    }
    let dir = opts.doc.parent().unwrap_or(Path::new("."));
    let page = dir.join("human-study.md");
    let mut h = human::HumanStudyOptions::defaults(
        names
            .iter()
            .map(|n| opts.maps.join(format!("{n}.json")))
            .collect(),
        opts.work.join("human-study"),
        page.clone(),
        opts.seed,
        opts.quick,
        opts.command.clone(),
    );
    h.human_traces = opts.human_traces.clone();
    h.progress = opts.progress;
    tracing::info!("human study on {}", names.join(", "));
    let summary = human::human_study(&h, stop)?.maps;
    Ok(Some(HumanRun {
        page,
        maps: names,
        summary,
    }))
}

fn data_study(
    data: &Observed,
    scenario: &Scenario,
    trace: &Path,
    work: &Path,
    iterations: usize,
    opts: &ReproduceOptions,
    stop: &AtomicBool,
) -> anyhow::Result<Vec<StudyPoint>> {
    let n = data.episodes;
    let mut runs: Vec<(String, f64, Vec<u32>)> = [1.0, 3.0, 5.0, 10.0, 25.0, 50.0, 100.0]
        .iter()
        .map(|&p| {
            let k = ((n as f64 * p / 100.0).ceil() as u32).clamp(1, n);
            (format!("first {p} %"), p, (0..k).collect())
        })
        .collect();
    let k5 = ((n as f64 * 0.05).ceil() as u32).clamp(1, n);
    let ranked = rank_by_new_states(data, &StateSpec::default());
    runs.push((
        "5 % ranked (most new QSR states first)".into(),
        5.0,
        ranked[..k5 as usize].to_vec(),
    ));
    let mut out = Vec::new();
    for (i, (label, percent, eps)) in runs.into_iter().enumerate() {
        if stopped(stop) {
            break;
        }
        let sub = subset(data, &eps);
        let path = work.join(format!("{}-study-{i}.json", scenario.name()));
        train_observed(
            &sub,
            &TrainOptions {
                traces: vec![trace.to_path_buf()],
                out: path.clone(),
                iterations,
                folds: crate::learn::lbo::train::DEFAULT_FOLDS,
                seed: opts.seed,
                actions: with_health(),
                shards: search_shards(opts, &path),
                ..TrainOptions::default()
            },
        )?;
        let bopts = BenchOptions {
            episodes: opts
                .bench_episodes
                .unwrap_or(if opts.quick { 10 } else { 20 }),
            seed: opts.seed + 1000,
            progress: opts.progress,
            parallel: true,
            clock: crate::agents::timed::DecisionClock::Wall,
        };
        let spec = format!("learned:{}", path.display());
        let step = format!("bench-{}-study-{i}", scenario.name());
        let (r, _) = bench(opts, scenario, &[spec], &bopts, &step, stop)?;
        if let Some(result) = r.results.into_iter().next() {
            out.push(StudyPoint {
                label,
                percent,
                episodes: eps.len() as u32,
                result,
            });
        }
    }
    Ok(out)
}

/// The display name of an agent spec: `learned:…/kiting-metric.json` → `learned (metric)`.
fn display_name(spec: &str, models: &[Trained]) -> String {
    if spec == "oracle" {
        return "oracle (expert → action QSR → realised)".into();
    }
    for m in models {
        if spec == format!("learned:{}", m.path.display()) {
            return format!("learned from expert ({})", m.label);
        }
    }
    spec.to_string()
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The headline table: each agent's share of the expert on each map and on its held-out
/// variant (plain LbO and with DAgger, QSR and metric, and the oracle).
fn write_summary(p: &mut String, maps: &[MapResult]) -> anyhow::Result<()> {
    writeln!(p, "## Summary: share of the expert's score\n")?;
    writeln!(
        p,
        "Kills on kiting and the corridors, win rate on 2 Dragoons vs 3 Hydralisks, as a \
         fraction of the expert's on the same episodes; held-out: on the map variant, against \
         the expert there.\n"
    )?;
    let rows = [
        "oracle",
        "qsr",
        "metric",
        "qsr, no health",
        "qsr + DAgger",
        "metric + DAgger",
        "qsr, enemy frame",
        "qsr, enemy frame + DAgger",
    ];
    write!(p, "| map |")?;
    for r in rows {
        write!(p, " {r} |")?;
    }
    writeln!(p)?;
    writeln!(p, "|---|{}", "---:|".repeat(rows.len()))?;
    let cell = |results: &[AgentResult], spec: Option<String>| -> String {
        spec.and_then(|s| results.iter().find(|a| a.agent == s))
            .and_then(|a| a.fraction_of_expert)
            .map_or("–".to_string(), pct)
    };
    for m in maps {
        let spec = |r: &str| -> Option<String> {
            if r == "oracle" {
                return Some("oracle".into());
            }
            m.models
                .iter()
                .find(|t| t.label == r)
                .map(|t| format!("learned:{}", t.path.display()))
        };
        write!(p, "| {} |", m.name)?;
        for r in rows {
            write!(p, " {} |", cell(&m.report.results, spec(r)))?;
        }
        writeln!(p)?;
        if let Some((variant, hr)) = &m.held_out {
            write!(p, "| {variant} (held out) |")?;
            for r in rows {
                write!(p, " {} |", cell(&hr.results, spec(r)))?;
            }
            writeln!(p)?;
        }
    }
    writeln!(p)?;
    Ok(())
}

fn write_page(
    opts: &ReproduceOptions,
    (iterations, metric_iterations, dagger_iterations, dagger_episodes): (
        String,
        usize,
        String,
        String,
    ),
    maps: &[MapResult],
    study_map: Option<&str>,
    study: &[StudyPoint],
    human: Option<&HumanRun>,
    interrupted: bool,
) -> anyhow::Result<String> {
    let plots = opts.doc.parent().unwrap_or(Path::new(".")).join("plots");
    std::fs::create_dir_all(&plots).with_context(|| plots.display().to_string())?;
    let mut p = String::new();
    writeln!(
        p,
        "# Results: learning by observation on the benchmark maps\n"
    )?;
    writeln!(
        p,
        "Written by `{}` (qsrmicro {}, seed {}; {} representation-search iterations per QSR \
         model, {} per metric model, 5-fold cross-validation by episode). Expert episodes are recorded with seed {}, \
         benchmarks play seed {} (episodes never seen in training). The emulator is \
         qsrmicro's own, not StarCraft: absolute numbers differ from the thesis's.{}\n",
        opts.command,
        env!("CARGO_PKG_VERSION"),
        opts.seed,
        iterations,
        metric_iterations,
        opts.seed,
        opts.seed + 1000,
        if interrupted {
            " **The run was interrupted: the tables below are partial.**"
        } else {
            ""
        }
    )?;
    writeln!(
        p,
        "\"learned (qsr)\" models use QSR states and attack labels with the target's \
         qualitative health (3 bins); \"qsr, no health\" drops the health from the attack \
         labels; \"qsr, enemy frame\" has its star sectors (state and actions) relative to the \
         nearest visible enemy, or to the map's goal region before contact \
         (`train --frame enemy`, docs/experiments/frames.md; on the Fall of the Empire the handed \
         frame, `train --frame handed`: the same, reflected where the route to the goal \
         turns left, so the mirrored map looks the same), where the others are in the map's \
         frame (sector 0 = east); \"metric\" is the same learner on metric features. A model \
         of several components plays with their distributions combined per class (each \
         class by its own component, the thesis's) or by their mean, whichever scores more \
         on the benchmark's number of common selection episodes (not the benchmark's; the \
         cross-validated choice on a tie; docs/experiments/combination.md); its DAgger model \
         keeps it. Decision time is one \
         `act` call for the whole team per frame, measured while episodes run in parallel on \
         a shared 2-core machine.\n"
    )?;
    writeln!(
        p,
        "\"oracle\" is the expert seen through the action QSRs: its every command becomes the \
         action QSR a model is trained to predict and is realised by the same sampler and \
         target matcher as the learned agent — a perfect model, so expert − oracle is what \
         the QSR → command step loses and oracle − learned what the model loses. \
         \"+ DAgger\" models are the plain models after {dagger_iterations} DAgger \
         iterations (Ross, Gordon & Bagnell 2011) of {dagger_episodes} learner episodes each: \
         the learner plays, the expert labels every state it visits, the classifiers are refit \
         on all data so far (same representations; at most {cap} labelled learner samples \
         kept per iteration, a seeded draw weighted back to all it played, docs/experiments/dagger.md{mix}). \
         The learned and oracle agents use the \
         default realisation (no command inside an attack animation, a pending shot kept, \
         an attack given again to a unit still walking into its shot, a running Vulture \
         steered onto a target it does not face).\n",
        cap = crate::dagger::DEFAULT_MAX_ITERATION_SAMPLES,
        mix = if crate::dagger::REPRODUCE_BETA > 0.0 {
            format!(
                "; iteration i plays the expert's command with probability {}^i",
                crate::dagger::REPRODUCE_BETA
            )
        } else {
            String::new()
        },
    )?;
    writeln!(p, "{SHIPPED_NAMES}\n")?;
    write_summary(&mut p, maps)?;
    let mut checks = Vec::new();
    for m in maps {
        writeln!(p, "## {}\n", m.name)?;
        writeln!(
            p,
            "{} expert episodes recorded (mean score {:.2}); {} benchmark episodes per agent.\n",
            m.recorded, m.expert_trace_score, m.report.episodes
        )?;
        let head = match m.scoring {
            Scoring::Kills => "kills (mean ± sd)",
            Scoring::WinLoss => "win rate [95 % interval]",
        };
        writeln!(
            p,
            "| agent | episodes | {head} | frames (mean) | × expert | decision p50 / p99 / max (µs) |"
        )?;
        writeln!(p, "| --- | ---: | ---: | ---: | ---: | ---: |")?;
        for a in &m.report.results {
            writeln!(
                p,
                "| {} | {} | {} | {:.0} | {} | {:.1} / {:.1} / {:.1} |",
                display_name(&a.agent, &m.models),
                a.episodes,
                score_cell(m.scoring, a),
                a.frames_mean,
                a.fraction_of_expert.map_or(String::new(), pct),
                a.decision_us_p50,
                a.decision_us_p99,
                a.decision_us_max
            )?;
        }
        writeln!(p)?;
        writeln!(
            p,
            "| model | classes | components | CV accuracy | CV R_K | combination: CV → in play (per class / mean on the selection episodes) | training (s) |"
        )?;
        writeln!(p, "| --- | ---: | ---: | ---: | ---: | --- | ---: |")?;
        for t in &m.models {
            let f = &t.figures;
            let (acc, rk) = if t.dagger > 0 {
                ("(refit)".to_string(), "(refit)".to_string())
            } else {
                (format!("{:.3}", f.cv_accuracy), format!("{:.3}", f.cv_r_k))
            };
            let comb = match &t.combination {
                Some(c) => format!(
                    "{} → {} ({} / {})",
                    c.cv.name(),
                    c.chosen.name(),
                    score_text(m.scoring, c.per_class),
                    score_text(m.scoring, c.mean)
                ),
                None => "–".to_string(),
            };
            writeln!(
                p,
                "| {} | {} | {} | {acc} | {rk} | {comb} | {:.1} |",
                t.label, f.classes, f.components, t.seconds
            )?;
        }
        writeln!(p)?;
        for t in m.models.iter().filter(|t| t.dagger > 0) {
            // NaN: the iteration after it was a β-mixture (its score is the mixture's).
            let scores: Vec<String> = t
                .dagger_scores
                .iter()
                .map(|s| {
                    if s.is_nan() {
                        "–".to_string()
                    } else {
                        format!("{s:.2}")
                    }
                })
                .collect();
            let (select_episodes, selection) = &t.dagger_selection;
            let chosen_on = if selection.is_empty() {
                String::new()
            } else {
                let sel: Vec<String> = selection.iter().map(|s| format!("{s:.2}")).collect();
                format!(
                    "; on {select_episodes} common selection episodes (not the benchmark's): {}",
                    sel.join(", ")
                )
            };
            writeln!(
                p,
                "DAgger ({}): mean score of iterates 0..{} (each while it played the next iteration's episodes, the last on its own evaluation episodes): {}{chosen_on}; iterate {} shipped.\n",
                t.label,
                t.dagger,
                scores.join(", "),
                t.dagger_chosen
            )?;
        }
        // Per-episode plot.
        let find = |label: &str| {
            m.models
                .iter()
                .find(|t| t.label == label)
                .map(|t| format!("learned:{}", t.path.display()))
        };
        let mut series = Vec::new();
        let colours = ["black", "#d62728", "#1f77b4", "#2ca02c", "#9467bd"];
        let mut wanted = vec![("expert".to_string(), "expert".to_string())];
        for label in ["qsr", "metric", "qsr, no health", "qsr + DAgger"] {
            if let Some(s) = find(label) {
                wanted.push((s, format!("learned ({label})")));
            }
        }
        for (i, (spec, name)) in wanted.iter().enumerate() {
            if let Some(j) = m.report.results.iter().position(|a| &a.agent == spec) {
                let eps = &m.episodes[j];
                let pts: Vec<(f64, f64)> = match m.scoring {
                    Scoring::Kills => eps
                        .iter()
                        .enumerate()
                        .map(|(k, r)| (k as f64, r.score_value))
                        .collect(),
                    Scoring::WinLoss => {
                        let mut wins = 0.0;
                        eps.iter()
                            .enumerate()
                            .map(|(k, r)| {
                                wins += r.score_value;
                                (k as f64, wins / (k as f64 + 1.0))
                            })
                            .collect()
                    }
                };
                series.push((name.clone(), colours[i % colours.len()], pts));
            }
        }
        let series: Vec<Series<'_>> = series
            .iter()
            .map(|(n, c, pts)| Series {
                name: n,
                colour: c,
                points: pts.clone(),
            })
            .collect();
        let (ylabel, title) = match m.scoring {
            Scoring::Kills => ("kills", format!("{}: kills per episode", m.name)),
            Scoring::WinLoss => (
                "win rate so far",
                format!("{}: running win rate over the episodes", m.name),
            ),
        };
        let svg = line_plot(&title, "benchmark episode", ylabel, &series);
        let file = format!("{}.svg", m.name);
        std::fs::write(plots.join(&file), svg)?;
        writeln!(p, "![{title}](plots/{file})\n")?;

        // Checks on this map.
        let get = |spec: &Option<String>| {
            spec.as_ref()
                .and_then(|s| m.report.results.iter().find(|a| &a.agent == s))
        };
        let target = match m.name {
            "dragoons_vs_hydralisks" => 0.90,
            _ => 0.85,
        };
        for (q, mt) in [
            ("qsr + DAgger", Some("metric + DAgger")),
            ("qsr, enemy frame", None),
            ("qsr, enemy frame + DAgger", None),
        ] {
            if let Some(a) = get(&find(q)) {
                if let Some(f) = a.fraction_of_expert {
                    checks.push((
                        format!("{}: learned ({q}) ≥ {} of the expert", m.name, pct(target)),
                        pct(f),
                        f >= target,
                    ));
                }
                if let Some(b) = mt.and_then(|mt| get(&find(mt))) {
                    let (x, y) = (headline(m.scoring, a), headline(m.scoring, b));
                    checks.push((
                        format!("{}: QSR beats metric with DAgger", m.name),
                        format!("{x:.3} vs {y:.3}"),
                        x > y,
                    ));
                }
            }
        }
        let qsr = get(&find("qsr"));
        let metric = get(&find("metric"));
        if let Some(q) = qsr {
            if let Some(f) = q.fraction_of_expert {
                checks.push((
                    format!("{}: learned (qsr) ≥ {} of the expert", m.name, pct(target)),
                    pct(f),
                    f >= target,
                ));
            }
            if let Some(mt) = metric {
                let (a, b) = (headline(m.scoring, q), headline(m.scoring, mt));
                checks.push((
                    format!("{}: QSR beats metric", m.name),
                    format!("{a:.3} vs {b:.3}"),
                    a > b,
                ));
            }
            let p99 = m
                .report
                .results
                .iter()
                .filter(|a| a.agent.starts_with("learned:"))
                .map(|a| a.decision_us_p99)
                .fold(0.0, f64::max);
            checks.push((
                format!("{}: learned decision time p99 < 1 ms per frame", m.name),
                format!("{p99:.1} µs"),
                p99 < 1000.0,
            ));
        }
        if let Some(nh) = get(&find("qsr, no health"))
            && let Some(q) = qsr
        {
            let (a, b) = (headline(m.scoring, q), headline(m.scoring, nh));
            checks.push((
                format!("{}: qualitative health helps", m.name),
                format!("{a:.2} vs {b:.2} without"),
                a > b,
            ));
        }
        if let Some(ab) = &m.ablation {
            writeln!(p, "### The realisation step, one change at a time\n")?;
            writeln!(
                p,
                "The plain QSR model and the oracle with the realisation of the first release \
                 (`raw=1`: no guards, `closest` points), then adding: no command inside an attack \
                 animation (`guard`), a pending shot kept (`commit`), an attack given again to a \
                 unit still walking into its shot (`nudge`: BW runs an order every 9th frame, a \
                 new one at once), a running Vulture moved onto a target it does not face \
                 until it does (`steer`: it fires only within BW's attack angle, and an attack \
                 order would stop it to turn), points from the middle of the QSR cell \
                 (`centre`; all five are the default). `oracle?sectors=16` labels moves and targets with 16 star \
                 sectors instead of 8: what a finer action vocabulary would express. Flips: \
                 attack ↔ move switches per \
                 decision; cancelled: commands inside an attack animation (the shot is lost); \
                 interrupted: commands that took a unit off a pending shot (per episode).\n"
            )?;
            writeln!(
                p,
                "| agent | {head} | × expert | flips | cancelled shots / episode | interrupted / episode |"
            )?;
            writeln!(p, "| --- | ---: | ---: | ---: | ---: | ---: |")?;
            for a in &ab.results {
                let g = |k: &str| a.counters.get(k).copied().unwrap_or(0) as f64;
                let per_ep = |k: &str| g(k) / (a.episodes.max(1) as f64);
                let (flips, canc, intr) = if a.counters.is_empty() {
                    (String::new(), String::new(), String::new())
                } else {
                    (
                        pct(g("flips") / g("decisions").max(1.0)),
                        format!("{:.2}", per_ep("cancelled_shots")),
                        format!("{:.2}", per_ep("interrupted_shots")),
                    )
                };
                let name = display_name(a.agent.split('?').next().unwrap_or(""), &m.models);
                let opts = a.agent.split_once('?').map_or("default", |(_, q)| q);
                let name = if a.agent == "expert" {
                    "expert".to_string()
                } else {
                    format!("{name} [{opts}]")
                };
                writeln!(
                    p,
                    "| {name} | {} | {} | {flips} | {canc} | {intr} |",
                    score_cell(m.scoring, a),
                    a.fraction_of_expert.map_or(String::new(), pct),
                )?;
            }
            writeln!(p)?;
        }
        if !m.handover.is_empty() {
            writeln!(p, "### Where the QSR models lose their score\n")?;
            writeln!(
                p,
                "Each model alone, then with the expert commanding the units whose weapon is \
                 ready (`handover:ready:…`: when and what to fire) or cooling down \
                 (`handover:cooling:…`: how to move between shots) while an enemy is in \
                 sight, and the model the rest (`src/agents/handover.rs`). Same episodes as \
                 above.\n"
            )?;
            writeln!(
                p,
                "| model | alone | × expert | expert when ready | × expert | expert when cooling | × expert |"
            )?;
            writeln!(p, "| --- | ---: | ---: | ---: | ---: | ---: | ---: |")?;
            for (label, rs) in &m.handover {
                let cells: Vec<String> = rs
                    .iter()
                    .map(|a| {
                        format!(
                            "{} | {}",
                            score_cell(m.scoring, a),
                            a.fraction_of_expert.map_or(String::new(), pct)
                        )
                    })
                    .collect();
                writeln!(p, "| {label} | {} |", cells.join(" | "))?;
            }
            writeln!(p)?;
        }
        if let Some((variant, hr)) = &m.held_out {
            writeln!(p, "### Held-out variant: {variant}\n")?;
            writeln!(
                p,
                "| agent | {head} | × expert (variant) | × own score on {} |",
                m.name
            )?;
            writeln!(p, "| --- | ---: | ---: | ---: |")?;
            for a in &hr.results {
                let orig = m.report.results.iter().find(|o| o.agent == a.agent);
                let keep = orig
                    .map(|o| headline(m.scoring, o))
                    .filter(|&o| o > 0.0)
                    .map(|o| headline(m.scoring, a) / o);
                writeln!(
                    p,
                    "| {} | {} | {} | {} |",
                    display_name(&a.agent, &m.models),
                    score_cell(m.scoring, a),
                    a.fraction_of_expert.map_or(String::new(), pct),
                    keep.map_or(String::new(), pct)
                )?;
                for label in [
                    "qsr",
                    "qsr + DAgger",
                    "qsr, enemy frame",
                    "qsr, enemy frame + DAgger",
                ] {
                    if Some(a.agent.clone()) == find(label)
                        && let Some(k) = keep
                    {
                        checks.push((
                            format!("{variant}: learned ({label}) keeps ≥ 80 % of its score"),
                            pct(k),
                            k >= 0.8,
                        ));
                    }
                }
            }
            writeln!(p)?;
        }
    }
    if !study.is_empty() {
        let map = study_map.unwrap_or("kiting");
        writeln!(p, "## Training-data study ({map})\n")?;
        writeln!(
            p,
            "The learned (qsr) agent trained on part of the expert episodes (at most 10 \
             search iterations each), benchmarked on {} episodes each (the thesis's Figure 6.35). \"Ranked\" takes the episodes that \
             add the most not-yet-seen QSR states (default representation) first.\n",
            study[0].result.episodes
        )?;
        writeln!(
            p,
            "| training data | episodes | kills (mean ± sd) | decision p99 (µs) |"
        )?;
        writeln!(p, "| --- | ---: | ---: | ---: |")?;
        for s in study {
            writeln!(
                p,
                "| {} | {} | {:.2} ± {:.2} | {:.1} |",
                s.label,
                s.episodes,
                s.result.score_mean,
                s.result.score_sd,
                s.result.decision_us_p99
            )?;
        }
        writeln!(p)?;
        let first: Vec<(f64, f64)> = study
            .iter()
            .filter(|s| s.label.starts_with("first"))
            .map(|s| (s.percent, s.result.score_mean))
            .collect();
        let ranked: Vec<(f64, f64)> = study
            .iter()
            .filter(|s| s.label.starts_with("5 % ranked"))
            .map(|s| (s.percent, s.result.score_mean))
            .collect();
        let svg = line_plot(
            &format!("{map}: kills vs share of expert episodes"),
            "% of the expert episodes",
            "kills (mean)",
            &[
                Series {
                    name: "first p %",
                    colour: "#d62728",
                    points: first,
                },
                Series {
                    name: "5 % ranked",
                    colour: "#1f77b4",
                    points: ranked,
                },
            ],
        );
        std::fs::write(plots.join("data_study.svg"), svg)?;
        writeln!(p, "![training-data study](plots/data_study.svg)\n")?;
    }
    if let Some(h) = human {
        let name = h.page.file_name().unwrap_or_default().to_string_lossy();
        writeln!(p, "## The human study\n")?;
        writeln!(
            p,
            "The thesis's human study (Figures 6.23–6.24) with the human-like demonstrators \
             (and any traces people recorded), on the maps they are calibrated on: each \
             subject's score, the models learned from each subject, from the best, from all \
             and from all without their practice episodes, next to the thesis's figures, in \
             [{name}]({name}).\n"
        )?;
        for line in &h.summary {
            writeln!(p, "- {line}")?;
        }
        writeln!(p)?;
        for m in &h.maps {
            let plot = human::curves_plot(&h.page, m);
            writeln!(p, "![{m}: learning curves](plots/{plot})\n")?;
        }
    }
    writeln!(p, "## Targets\n")?;
    writeln!(p, "| target | measured | met |")?;
    writeln!(p, "| --- | ---: | :---: |")?;
    for (what, value, ok) in &checks {
        writeln!(
            p,
            "| {what} | {value} | {} |",
            if *ok { "yes" } else { "**no**" }
        )?;
    }
    writeln!(p)?;
    if let Some(dir) = opts.doc.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&opts.doc, &p).with_context(|| opts.doc.display().to_string())?;
    let mut summary = format!("wrote {} and {}\n", opts.doc.display(), plots.display());
    for (what, value, ok) in &checks {
        writeln!(
            summary,
            "{} {what}: {value}",
            if *ok { "ok " } else { "NO " }
        )?;
    }
    Ok(summary)
}

/// How the rows' models are named in `models/` (what `--models` writes).
const SHIPPED_NAMES: &str = "The models `--models` ships, by row: `MAP.json.gz` is \
     \"qsr, enemy frame + DAgger\", the recommended model of the map; `MAP-qsr`, \
     `MAP-qsr-dagger`, `MAP-metric`, `MAP-metric-dagger`, `MAP-enemy` (`MAP-handed` on the \
     Fall of the Empire, whose turning frame is the handed one) and `MAP-nohealth` are the \
     rows of those names.";

/// The name a DAgger model of `plan` is shipped under: the recommended model of the map
/// (the turning frame's, [`ENEMY_FRAME`], after DAgger) as the map's own name, so that
/// `models/<map>.json.gz` is the one to use; every other model by what it is (`stem`).
fn shipped_name(plan: &Plan, label: &str, stem: &str) -> String {
    if label == ENEMY_FRAME {
        plan.name.to_string()
    } else {
        stem.to_string()
    }
}

/// Copies a trained model into `dir` as `NAME.json.gz` (shipped gzip-compressed: the JSON
/// of a per-class model is large).
fn ship(path: &Path, dir: &Path, name: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let to = dir.join(format!("{name}.json.gz"));
    let bytes = std::fs::read(path).with_context(|| path.display().to_string())?;
    let out = std::fs::File::create(&to).with_context(|| to.display().to_string())?;
    let mut gz = flate2::write::GzEncoder::new(out, flate2::Compression::best());
    std::io::Write::write_all(&mut gz, &bytes)?;
    gz.finish().with_context(|| to.display().to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full run's plan for the map `name`.
    fn full_plan(name: &str) -> Plan {
        plans(false)
            .into_iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no plan for {name}"))
    }

    #[test]
    fn the_recommended_model_ships_as_the_maps_own_name() {
        let kiting = full_plan("kiting");
        assert_eq!(
            shipped_name(&kiting, ENEMY_FRAME, "kiting-enemy-dagger"),
            "kiting"
        );
        assert_eq!(
            shipped_name(&kiting, "qsr", "kiting-qsr-dagger"),
            "kiting-qsr-dagger"
        );
        // The corridors' turning frame is the handed one, and its files say so.
        assert_eq!(full_plan("fall_of_the_empire").enemy_frame.name(), "handed");
        assert_eq!(kiting.enemy_frame.name(), "enemy");
    }

    #[test]
    fn the_page_names_the_dagger_episodes_each_map_played() {
        let full = plans(false);
        let on = |name: &str, label: &str, given: Option<u32>| {
            dagger_episodes_of(&full_plan(name), label, given)
        };
        assert_eq!(on("dragoons_vs_hydralisks", ENEMY_FRAME, None), 60);
        assert_eq!(on("dragoons_vs_hydralisks", "qsr", None), 30);
        assert_eq!(on("dragoons_vs_hydralisks", "metric", None), 30);
        assert_eq!(on("kiting", ENEMY_FRAME, None), 30);
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, None), 30);
        assert_eq!(on("dragoons_vs_hydralisks", ENEMY_FRAME, Some(45)), 45);
        assert_eq!(
            dagger_episodes_text(&full, None),
            "30 (60 for the enemy-frame model on dragoons_vs_hydralisks)"
        );
        assert_eq!(dagger_episodes_text(&full, Some(45)), "45");
        assert_eq!(dagger_episodes_text(&plans(true), None), "10");
    }

    #[test]
    fn the_enemy_frame_model_on_the_corridors_gets_a_longer_search() {
        let full = plans(false);
        let on = |name: &str, label: &str, given: Option<usize>| {
            search_iterations_of(&full_plan(name), label, given, 20)
        };
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, None), 60);
        assert_eq!(on("fall_of_the_empire", "qsr", None), 20);
        assert_eq!(on("fall_of_the_empire", "qsr, no health", None), 20);
        assert_eq!(on("kiting", ENEMY_FRAME, None), 20);
        assert_eq!(on("dragoons_vs_hydralisks", ENEMY_FRAME, None), 20);
        // `--iterations` sets every model's.
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, Some(7)), 7);
        assert_eq!(
            search_iterations_text(&full, 20, None),
            "20 (60 for the enemy-frame model on fall_of_the_empire)"
        );
        assert_eq!(search_iterations_text(&full, 20, Some(7)), "7");
        assert_eq!(search_iterations_text(&plans(true), 10, None), "10");
    }

    #[test]
    fn the_enemy_frame_model_on_the_corridors_gets_its_own_dagger_iterations() {
        let full = plans(false);
        let on = |name: &str, label: &str, given: Option<u32>| {
            // As `reproduce` counts: the plan's own, else every model's (5 unless given).
            own_dagger_iterations(&full_plan(name), label, given).unwrap_or(given.unwrap_or(5))
        };
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, None), 15);
        assert_eq!(on("fall_of_the_empire", "qsr", None), 5);
        assert_eq!(on("kiting", ENEMY_FRAME, None), 5);
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, Some(3)), 3);
        assert_eq!(on("fall_of_the_empire", ENEMY_FRAME, Some(0)), 0);
        // Only the plan's own count chooses on common selection episodes.
        let fote = full
            .iter()
            .find(|p| p.name == "fall_of_the_empire")
            .unwrap();
        assert_eq!(own_dagger_iterations(fote, ENEMY_FRAME, None), Some(15));
        assert_eq!(own_dagger_iterations(fote, ENEMY_FRAME, Some(15)), None);
        assert_eq!(own_dagger_iterations(fote, "qsr", None), None);
        assert_eq!(
            dagger_iterations_text(&full, 5, None),
            "5 (15 for the enemy-frame model on fall_of_the_empire)"
        );
        assert_eq!(dagger_iterations_text(&full, 3, Some(3)), "3");
        // --quick: one iteration for every model.
        assert_eq!(dagger_iterations_text(&plans(true), 1, None), "1");
    }
}
