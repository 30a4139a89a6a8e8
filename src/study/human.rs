//! `qsrmicro human-study`: the thesis's human study (Young 2015, Figures 6.23–6.24) on
//! the emulator. Each subject plays 30 episodes of each map (150 per map with five
//! subjects, as the thesis); models are learned from each subject, from the best
//! subject, from all subjects, and from all without each subject's first episodes of
//! practice; every model, the expert and `builtin` are benchmarked on the same held-out
//! seeded episodes. The page sets the tables next to the thesis's figures, with the
//! learning curves (score per episode per subject) as CSV and SVG.
//!
//! Subjects are agent specs (the `human:subjectK` demonstrators by default), recorded
//! here, plus any traces people recorded in the browser client (`DIR/<player>_<map>.trace.gz`,
//! source `human`), which join the same study unchanged; the page says which is which.
//! Synthetic subject k (from 0) records with run seed S + k; benchmarks use S + 1000, so
//! no benchmark episode was seen in training.

use crate::bench::svg::{Series, line_plot};
use crate::bench::{BenchOptions, mean_sd, run_bench_episodes};
use crate::learn::lbo::features::ReprKind;
use crate::learn::lbo::labels::ActionSpec;
use crate::learn::lbo::observed::Observed;
use crate::learn::lbo::train::{TrainOptions, default_actions, train_observed};
use crate::qsr::Frame;
use crate::run::record::{RecordOptions, record};
use crate::sim::{Scenario, Scoring};
use crate::trace::{TraceReader, TraceSource};
use anyhow::Context;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Episodes each synthetic subject plays per map (the thesis's 30).
pub const EPISODES: u32 = 30;
/// The episodes of practice left out of the "all, without practice" model (the thesis's
/// subjects improved over their first ~20).
pub const PRACTICE: u32 = 20;
/// Held-out benchmark episodes per model.
pub const BENCH_EPISODES: u32 = 30;
/// Representation-search iterations per model (the other studies' default).
pub const SEARCH_ITERATIONS: usize = crate::learn::lbo::train::DEFAULT_SEARCH_ITERATIONS;
/// Episodes compared at either end of a learning curve.
pub const CURVE_ENDS: usize = 10;

/// The thesis's kiting figures (Figures 6.23–6.24, mean ± sd kills): best person, learned
/// from the best, people on average, learned from all.
pub const THESIS_KITING: [(f64, f64); 4] = [(22.0, 1.1), (19.0, 2.4), (17.0, 4.0), (14.0, 4.5)];

/// What to run.
#[derive(Clone, Debug)]
pub struct HumanStudyOptions {
    /// Map files.
    pub maps: Vec<PathBuf>,
    /// Where traces and models go.
    pub out: PathBuf,
    /// The page to write; its CSV files sit next to it and its plots in `plots/` there.
    pub doc: PathBuf,
    pub seed: u64,
    /// Agent specs of the synthetic subjects.
    pub subjects: Vec<String>,
    /// Episodes each synthetic subject plays per map.
    pub episodes: u32,
    /// Episodes of practice the "without practice" model leaves out of each subject.
    pub practice: u32,
    /// Held-out benchmark episodes per agent.
    pub bench_episodes: u32,
    /// Representation-search iterations per model.
    pub search_iterations: usize,
    /// The reference frame of every model's action labels and default state (the enemy
    /// frame by default: learned from people, the map frame's models stand idle on 2
    /// Dragoons vs 3 Hydralisks, docs/experiments/human-study.md).
    pub frame: Frame,
    /// A directory of traces people recorded (`ui --record`).
    pub human_traces: Option<PathBuf>,
    pub progress: bool,
    /// The command line, for the page.
    pub command: String,
}

/// The maps `reproduce` runs the study on: those the demonstrators are calibrated on
/// (on the Fall of the Empire's corridors they would need group orders they do not give).
pub const CALIBRATED_MAPS: [&str; 2] = ["kiting", "dragoons_vs_hydralisks"];

impl HumanStudyOptions {
    /// The study on `maps` with the default subjects and sizes ([`EPISODES`],
    /// [`PRACTICE`], [`BENCH_EPISODES`], [`SEARCH_ITERATIONS`]; with `quick` 10
    /// episodes, 5 of practice, 10 benchmark episodes and 3 search iterations).
    pub fn defaults(
        maps: Vec<PathBuf>,
        out: PathBuf,
        doc: PathBuf,
        seed: u64,
        quick: bool,
        command: String,
    ) -> Self {
        HumanStudyOptions {
            maps,
            out,
            doc,
            seed,
            subjects: default_subjects(),
            episodes: if quick { 10 } else { EPISODES },
            practice: if quick { 5 } else { PRACTICE },
            bench_episodes: if quick { 10 } else { BENCH_EPISODES },
            search_iterations: if quick { 3 } else { SEARCH_ITERATIONS },
            frame: Frame::Enemy,
            human_traces: None,
            progress: false,
            command,
        }
    }
}

/// The synthetic subjects of the study: `human:subject1` … `human:subject5`.
pub fn default_subjects() -> Vec<String> {
    (1..=crate::agents::human::profile::SUBJECTS)
        .map(|k| format!("human:subject{k}"))
        .collect()
}

/// One subject's play of one map.
struct Subject {
    name: String,
    /// Recorded here from an agent spec (false: a person's trace).
    synthetic: bool,
    trace: PathBuf,
    /// Score of each whole episode, in the order played (disconnected ones left out).
    scores: Vec<f64>,
    /// Episodes in the trace (its samples' groups), disconnected ones included.
    episodes: u32,
}

/// A learned model and its held-out scores.
struct Model {
    label: String,
    /// The subject it was learned from (`None`: several).
    from: Option<usize>,
    path: PathBuf,
    scores: Vec<f64>,
}

/// Everything measured on one map.
struct MapStudy {
    name: String,
    scoring: Scoring,
    subjects: Vec<Subject>,
    best: Option<usize>,
    models: Vec<Model>,
    expert: Vec<f64>,
    builtin: Vec<f64>,
}

fn stopped(stop: &AtomicBool) -> bool {
    stop.load(Ordering::Relaxed)
}

/// A step's progress line on stderr (the bars of recording, training and benchmarking
/// only on a terminal).
fn say(_opts: &HumanStudyOptions, msg: &str) {
    eprintln!("human-study: {msg}");
}

/// What a finished (or interrupted) study says of itself: one line per map and where
/// its page went.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanStudySummary {
    /// Per map: subjects (how many real), the people's mean score, the models learned.
    pub maps: Vec<String>,
    /// The page written.
    pub doc: PathBuf,
    /// Stopped early: the page holds what was finished.
    pub interrupted: bool,
}

impl std::fmt::Display for HumanStudySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for line in &self.maps {
            writeln!(f, "{line}")?;
        }
        writeln!(f, "wrote {}", self.doc.display())?;
        if self.interrupted {
            writeln!(f, "interrupted: the page holds what was finished")?;
        }
        Ok(())
    }
}

/// Runs the study and writes the page, its CSV files and plots; returns its summary.
pub fn human_study(
    opts: &HumanStudyOptions,
    stop: &AtomicBool,
) -> anyhow::Result<HumanStudySummary> {
    std::fs::create_dir_all(&opts.out).with_context(|| opts.out.display().to_string())?;
    let mut maps = Vec::new();
    for map_file in &opts.maps {
        if stopped(stop) {
            break;
        }
        maps.push(study_map(map_file, opts, stop)?);
    }
    write_outputs(opts, &maps, stopped(stop))?;
    Ok(HumanStudySummary {
        maps: maps
            .iter()
            .map(|m| {
                let (pm, ps) = people(m);
                format!(
                    "{}: {} subjects ({} real), people {pm:.2} ± {ps:.2}, {} models",
                    m.name,
                    m.subjects.len(),
                    m.subjects.iter().filter(|s| !s.synthetic).count(),
                    m.models.len()
                )
            })
            .collect(),
        doc: opts.doc.clone(),
        interrupted: stopped(stop),
    })
}

fn study_map(
    map_file: &Path,
    opts: &HumanStudyOptions,
    stop: &AtomicBool,
) -> anyhow::Result<MapStudy> {
    let scenario = Scenario::load(map_file)?;
    let name = scenario.name().to_string();
    let mut subjects = Vec::new();
    // 1. The synthetic subjects play; the people's traces are read.
    for (k, spec) in opts.subjects.iter().enumerate() {
        if stopped(stop) {
            break;
        }
        let label = spec.strip_prefix("human:").unwrap_or(spec).to_string();
        let trace = opts.out.join(format!(
            "{name}.{}.trace.gz",
            crate::trace::file_safe(&label)
        ));
        if trace.exists() {
            std::fs::remove_file(&trace).with_context(|| trace.display().to_string())?;
        }
        say(opts, &format!("{name}: recording {label}"));
        let rec = record(
            &RecordOptions {
                map: map_file.to_path_buf(),
                agent: spec.clone(),
                episodes: opts.episodes,
                seed: opts.seed.wrapping_add(k as u64),
                out: trace.clone(),
                noise: None,
                progress: opts.progress,
            },
            stop,
        )?;
        if rec.written < opts.episodes {
            break;
        }
        subjects.push(read_subject(&trace, label, true)?);
    }
    if let Some(dir) = &opts.human_traces {
        for (player, trace) in human_traces(dir, &name)? {
            say(
                opts,
                &format!("{name}: {player}'s trace {}", trace.display()),
            );
            subjects.push(read_subject(&trace, player, false)?);
        }
    }
    subjects.retain(|s| !s.scores.is_empty());
    let best = (0..subjects.len()).max_by(|&a, &b| {
        let (ma, mb) = (
            mean_sd(&subjects[a].scores).0,
            mean_sd(&subjects[b].scores).0,
        );
        ma.total_cmp(&mb).then(b.cmp(&a))
    });
    // 2. The models: each subject's, all subjects', all without the practice episodes.
    let mut models = Vec::new();
    for (i, s) in subjects.iter().enumerate() {
        if stopped(stop) {
            break;
        }
        say(opts, &format!("{name}: learning from {}", s.name));
        let path = opts.out.join(format!(
            "{name}-from-{}.json",
            crate::trace::file_safe(&s.name)
        ));
        let data = Observed::from_traces(&[&s.trace])?;
        train_observed(&data, &train_options(opts, vec![s.trace.clone()], &path))?;
        models.push(Model {
            label: format!("learned from {}", s.name),
            from: Some(i),
            path,
            scores: Vec::new(),
        });
    }
    if subjects.len() > 1 && !stopped(stop) {
        let traces: Vec<PathBuf> = subjects.iter().map(|s| s.trace.clone()).collect();
        let all = Observed::from_traces(&traces)?;
        say(opts, &format!("{name}: learning from all subjects"));
        let path = opts.out.join(format!("{name}-from-all.json"));
        train_observed(&all, &train_options(opts, traces.clone(), &path))?;
        models.push(Model {
            label: "learned from all".into(),
            from: None,
            path,
            scores: Vec::new(),
        });
        // Each trace's episodes are numbered on from the previous trace's (their order).
        let mut kept = Vec::new();
        let mut first = 0u32;
        for s in &subjects {
            kept.extend(first + opts.practice..first + s.episodes);
            first += s.episodes;
        }
        if !kept.is_empty() && !stopped(stop) {
            say(
                opts,
                &format!(
                    "{name}: learning from all without each one's first {}",
                    opts.practice
                ),
            );
            let sub = super::data::subset(&all, &kept);
            let path = opts.out.join(format!("{name}-from-all-practised.json"));
            train_observed(&sub, &train_options(opts, traces, &path))?;
            models.push(Model {
                label: format!("learned from all without the first {}", opts.practice),
                from: None,
                path,
                scores: Vec::new(),
            });
        }
    }
    // 3. Everything on the same held-out episodes.
    let mut specs = vec!["expert".to_string(), "builtin".to_string()];
    specs.extend(
        models
            .iter()
            .map(|m| format!("learned:{}", m.path.display())),
    );
    let mut expert = Vec::new();
    let mut builtin = Vec::new();
    if !stopped(stop) {
        say(
            opts,
            &format!("{name}: benchmarking {} agents", specs.len()),
        );
        let bopts = BenchOptions {
            episodes: opts.bench_episodes,
            seed: opts.seed + 1000,
            progress: opts.progress,
            parallel: true,
            clock: crate::agents::timed::DecisionClock::Wall,
        };
        let (report, episodes) = run_bench_episodes(&scenario, &specs, &bopts, stop)?;
        if !report.interrupted {
            let mut runs = episodes
                .into_iter()
                .map(|eps| eps.iter().map(|r| r.score_value).collect::<Vec<f64>>());
            expert = runs.next().unwrap_or_default();
            builtin = runs.next().unwrap_or_default();
            for (m, s) in models.iter_mut().zip(runs) {
                m.scores = s;
            }
        }
    }
    Ok(MapStudy {
        name,
        scoring: scenario.scoring(),
        subjects,
        best,
        models,
        expert,
        builtin,
    })
}

/// The training options of every model of the study (plain QSR, qualitative health).
fn train_options(opts: &HumanStudyOptions, traces: Vec<PathBuf>, out: &Path) -> TrainOptions {
    TrainOptions {
        traces,
        out: out.to_path_buf(),
        representation: ReprKind::Qsr,
        iterations: opts.search_iterations,
        folds: crate::learn::lbo::train::DEFAULT_FOLDS,
        seed: opts.seed,
        actions: ActionSpec {
            frame: opts.frame,
            ..default_actions()
        },
        progress: opts.progress,
        ..TrainOptions::default()
    }
}

/// The scores of a trace's whole episodes, in order, and how many episodes it holds.
fn read_subject(trace: &Path, name: String, synthetic: bool) -> anyhow::Result<Subject> {
    let mut r = TraceReader::open(trace)?;
    let mut scores = Vec::new();
    let mut episodes = 0;
    while let Some(ep) = r.next_episode()? {
        episodes += 1;
        if !ep.end.disconnected {
            scores.push(ep.end.score_value);
        }
    }
    Ok(Subject {
        name,
        synthetic,
        trace: trace.to_path_buf(),
        scores,
        episodes,
    })
}

/// The people's traces of map `map` in `dir` (source `human`), as (player, path), by
/// file name.
fn human_traces(dir: &Path, map: &str) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("--human-traces {}", dir.display()))?;
    let mut found = Vec::new();
    for e in entries {
        let path = e.with_context(|| dir.display().to_string())?.path();
        let file = path.file_name().map(|f| f.to_string_lossy().to_string());
        let Some(file) = file else { continue };
        if !(file.ends_with(".trace.gz") || file.ends_with(".trace")) {
            continue;
        }
        let r = TraceReader::open(&path)?;
        let h = r.header();
        if h.source != TraceSource::Human || h.map != map {
            continue;
        }
        let player = h.agent.strip_prefix("human:").unwrap_or(&h.agent);
        found.push((format!("{player} (person)"), path));
    }
    found.sort();
    Ok(found)
}

/// People on average: every subject's episodes together (mean ± sd).
fn people(m: &MapStudy) -> (f64, f64) {
    let all: Vec<f64> = m.subjects.iter().flat_map(|s| s.scores.clone()).collect();
    mean_sd(&all)
}

fn cell(xs: &[f64]) -> String {
    if xs.is_empty() {
        return "—".into();
    }
    let (m, s) = mean_sd(xs);
    format!("{m:.2} ± {s:.2}")
}

fn ratio(a: &[f64], b: &[f64]) -> String {
    let (ma, mb) = (mean_sd(a).0, mean_sd(b).0);
    if a.is_empty() || b.is_empty() || mb <= 0.0 {
        return "—".into();
    }
    format!("{:.0} %", 100.0 * ma / mb)
}

fn first(xs: &[f64]) -> &[f64] {
    &xs[..xs.len().min(CURVE_ENDS)]
}

fn last(xs: &[f64]) -> &[f64] {
    &xs[xs.len().saturating_sub(CURVE_ENDS)..]
}

/// The unit of a map's scores.
fn unit(s: Scoring) -> &'static str {
    match s {
        Scoring::Kills => "kills per episode",
        Scoring::WinLoss => "wins (1 per episode won)",
    }
}

/// A name as one CSV field (its commas become semicolons).
fn csv(s: &str) -> String {
    s.replace(',', ";")
}

const COLOURS: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
];

/// What the study page `doc`'s files are named after: its file stem.
fn page_stem(doc: &Path) -> String {
    doc.file_stem()
        .map_or("human-study".into(), |s| s.to_string_lossy().to_string())
}

/// The file (in `plots/` beside the study page `doc`) of `map`'s learning curves.
pub fn curves_plot(doc: &Path, map: &str) -> String {
    format!("{}-{map}.svg", page_stem(doc))
}

fn write_outputs(
    opts: &HumanStudyOptions,
    maps: &[MapStudy],
    interrupted: bool,
) -> anyhow::Result<()> {
    let dir = opts
        .doc
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map_or(PathBuf::from("."), Path::to_path_buf);
    let stem = page_stem(&opts.doc);
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).with_context(|| plots.display().to_string())?;
    // The learning curves and the models' scores as CSV.
    let mut curves = String::from("map,subject,kind,episode,score\n");
    let mut table = String::from("map,row,kind,episodes,mean,sd\n");
    for m in maps {
        for s in &m.subjects {
            let kind = if s.synthetic { "synthetic" } else { "real" };
            for (i, v) in s.scores.iter().enumerate() {
                writeln!(curves, "{},{},{kind},{i},{v}", m.name, csv(&s.name))?;
            }
            let (mean, sd) = mean_sd(&s.scores);
            writeln!(
                table,
                "{},{},{kind},{},{mean},{sd}",
                m.name,
                csv(&s.name),
                s.scores.len()
            )?;
        }
        let rows = [("expert", &m.expert), ("builtin", &m.builtin)];
        for (label, xs) in rows
            .into_iter()
            .chain(m.models.iter().map(|x| (x.label.as_str(), &x.scores)))
        {
            let (mean, sd) = mean_sd(xs);
            writeln!(
                table,
                "{},{},agent,{},{mean},{sd}",
                m.name,
                csv(label),
                xs.len()
            )?;
        }
    }
    let curves_file = format!("{stem}-curves.csv");
    let table_file = format!("{stem}-scores.csv");
    std::fs::write(dir.join(&curves_file), curves).context(curves_file.clone())?;
    std::fs::write(dir.join(&table_file), table).context(table_file.clone())?;

    let mut p = String::new();
    writeln!(p, "# The human study\n")?;
    writeln!(
        p,
        "How well does a model learned from people's play do, against the people themselves \
         and against the expert? The thesis's human study (Young 2015, Figures 6.23–6.24): \
         each subject plays {} episodes of a map; models are learned from each subject, from \
         the best subject, from all subjects, and from all without each subject's first {} \
         episodes (their practice); every model, the expert and `builtin` play the same {} \
         held-out seeded episodes (run seed {}). A subject's score is that of the episodes \
         they played.\n",
        opts.episodes,
        opts.practice,
        opts.bench_episodes,
        opts.seed + 1000
    )?;
    writeln!(
        p,
        "Synthetic subjects are `human:PROFILE` demonstrators (the expert's decisions through \
         a person's reaction time, actions per minute, attention, click scatter and misclicks, \
         improving over the episodes; `src/agents/human/profile.rs`); real ones are traces \
         people recorded in the browser client (`qsrmicro ui --record DIR`). Models: plain QSR \
         LbO with qualitative health, action labels in the {} frame, {} \
         representation-search iterations.\n",
        opts.frame.name(),
        opts.search_iterations
    )?;
    writeln!(p, "Command:\n\n```\n{}\n```\n", opts.command)?;
    if interrupted {
        writeln!(p, "**Interrupted**: the tables hold what was finished.\n")?;
    }
    for m in maps {
        writeln!(p, "## {}\n", m.name)?;
        writeln!(p, "Scores are {}.\n", unit(m.scoring))?;
        writeln!(p, "### Subjects and the models learned from each\n")?;
        writeln!(
            p,
            "| subject | kind | episodes | score (mean ± sd) | first {CURVE_ENDS} | last {CURVE_ENDS} | learned from them (held out) | × subject |"
        )?;
        writeln!(p, "|---|---|---:|---:|---:|---:|---:|---:|")?;
        for (i, s) in m.subjects.iter().enumerate() {
            let model = m.models.iter().find(|x| x.from == Some(i));
            let learned = model.map_or(&[][..], |x| &x.scores[..]);
            writeln!(
                p,
                "| {}{} | {} | {} | {} | {} | {} | {} | {} |",
                s.name,
                if m.best == Some(i) { " (best)" } else { "" },
                if s.synthetic { "synthetic" } else { "real" },
                s.scores.len(),
                cell(&s.scores),
                cell(first(&s.scores)),
                cell(last(&s.scores)),
                cell(learned),
                ratio(learned, &s.scores)
            )?;
        }
        writeln!(p, "\n### Against the thesis\n")?;
        let thesis = |k: usize| -> String {
            if m.name == "kiting" {
                let (a, b) = THESIS_KITING[k];
                format!("{a:.0} ± {b:.1}")
            } else {
                "—".into()
            }
        };
        let best_scores = m.best.map_or(&[][..], |b| &m.subjects[b].scores[..]);
        let from_best = m
            .best
            .and_then(|b| m.models.iter().find(|x| x.from == Some(b)))
            .map_or(&[][..], |x| &x.scores[..]);
        let all_scores: Vec<f64> = m.subjects.iter().flat_map(|s| s.scores.clone()).collect();
        let by_label = |l: &str| {
            m.models
                .iter()
                .find(|x| x.label.starts_with(l))
                .map_or(&[][..], |x| &x.scores[..])
        };
        let from_all = m
            .models
            .iter()
            .find(|x| x.label == "learned from all")
            .map_or(&[][..], |x| &x.scores[..]);
        writeln!(p, "| row | here (mean ± sd) | thesis |")?;
        writeln!(p, "|---|---:|---:|")?;
        writeln!(p, "| best person | {} | {} |", cell(best_scores), thesis(0))?;
        writeln!(
            p,
            "| learned from the best | {} | {} |",
            cell(from_best),
            thesis(1)
        )?;
        writeln!(
            p,
            "| people on average | {} | {} |",
            cell(&all_scores),
            thesis(2)
        )?;
        writeln!(
            p,
            "| learned from all | {} | {} |",
            cell(from_all),
            thesis(3)
        )?;
        writeln!(
            p,
            "| learned from all without the first {} | {} | — |",
            opts.practice,
            cell(by_label("learned from all without"))
        )?;
        let thesis_expert = if m.name == "kiting" { "~20" } else { "—" };
        writeln!(p, "| expert | {} | {thesis_expert} |", cell(&m.expert))?;
        writeln!(p, "| builtin | {} | — |", cell(&m.builtin))?;
        if m.name != "kiting" {
            writeln!(
                p,
                "\nThe thesis's figures are quoted for kiting only; this map has none here."
            )?;
        }
        // The learning curves.
        let series: Vec<Series> = m
            .subjects
            .iter()
            .enumerate()
            .map(|(i, s)| Series {
                name: &s.name,
                colour: COLOURS[i % COLOURS.len()],
                points: s
                    .scores
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| ((k + 1) as f64, v))
                    .collect(),
            })
            .collect();
        let svg = line_plot(
            &format!("{}: learning curves", m.name),
            "episode",
            unit(m.scoring),
            &series,
        );
        let plot = curves_plot(&opts.doc, &m.name);
        std::fs::write(plots.join(&plot), svg).context(plot.clone())?;
        writeln!(
            p,
            "\n### Learning curves\n\n![{} learning curves](plots/{plot})\n\nScore per episode per \
             subject: `{curves_file}`; every row of the tables: `{table_file}`.\n",
            m.name
        )?;
    }
    std::fs::write(&opts.doc, p).with_context(|| opts.doc.display().to_string())?;
    Ok(())
}
