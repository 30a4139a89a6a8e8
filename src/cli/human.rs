//! `qsrmicro human-study`: the thesis's human study on synthetic subjects and any traces
//! people recorded ([`crate::study::human`]).

use super::args::{FrameArg, SeedArg, progress};
use crate::study::human::{HumanStudyOptions, human_study};
use std::path::PathBuf;

/// Options of `qsrmicro human-study`.
#[derive(clap::Args)]
pub struct HumanStudyArgs {
    /// Map files (default: the three benchmark maps).
    #[arg(
        long = "map",
        num_args = 1..,
        default_values = ["maps/kiting.json", "maps/dragoons_vs_hydralisks.json", "maps/fall_of_the_empire.json"]
    )]
    pub maps: Vec<PathBuf>,
    /// Where the traces and models go.
    #[arg(long, default_value = "target/human-study")]
    pub out: PathBuf,
    /// The page to write (default OUT/human-study.md); its CSV files go next to it, its
    /// plots into plots/ there.
    #[arg(long)]
    pub doc: Option<PathBuf>,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Agent specs of the synthetic subjects (comma-separated; default human:subject1…5).
    #[arg(long, value_delimiter = ',')]
    pub subjects: Option<Vec<String>>,
    /// Traces people recorded in the browser client (`ui --record DIR`): each
    /// `<player>_<map>.trace.gz` of source `human` joins the study as a real subject.
    #[arg(long)]
    pub human_traces: Option<PathBuf>,
    /// Episodes each synthetic subject plays per map [default: 30; 10 with --quick].
    #[arg(long)]
    pub episodes: Option<u32>,
    /// Episodes of practice the "without practice" model leaves out of each subject
    /// [default: 20; 5 with --quick].
    #[arg(long)]
    pub practice: Option<u32>,
    /// Held-out benchmark episodes per agent [default: 30; 10 with --quick].
    #[arg(long)]
    pub bench_episodes: Option<u32>,
    /// Representation-search iterations per model [default: 20; 3 with --quick].
    #[arg(long, alias = "iterations")]
    pub search_iterations: Option<usize>,
    /// Reference frame of the models' action labels and default state.
    #[arg(long, value_enum, default_value_t = FrameArg::Enemy)]
    pub frame: FrameArg,
    /// A small run: 10 episodes per subject, 5 of practice, 10 benchmark episodes, 3
    /// search iterations (explicit options still apply).
    #[arg(long)]
    pub quick: bool,
}

impl HumanStudyArgs {
    /// The study's options; `command`: the command line, for the page.
    pub fn options(&self, command: String) -> HumanStudyOptions {
        let doc = self
            .doc
            .clone()
            .unwrap_or_else(|| self.out.join("human-study.md"));
        let mut o = HumanStudyOptions::defaults(
            self.maps.clone(),
            self.out.clone(),
            doc,
            self.seed.seed,
            self.quick,
            command,
        );
        if let Some(s) = &self.subjects {
            o.subjects = s.clone();
        }
        o.episodes = self.episodes.unwrap_or(o.episodes);
        o.practice = self.practice.unwrap_or(o.practice);
        o.bench_episodes = self.bench_episodes.unwrap_or(o.bench_episodes);
        o.search_iterations = self.search_iterations.unwrap_or(o.search_iterations);
        o.frame = self.frame.into();
        o.human_traces = self.human_traces.clone();
        o.progress = progress();
        o
    }

    /// Runs the study; Ctrl-C stops it between episodes and writes what is finished.
    pub fn run(&self) -> anyhow::Result<String> {
        super::install_ctrlc();
        let command = std::env::args()
            .skip(1)
            .fold("qsrmicro".to_string(), |c, x| c + " " + &x);
        Ok(human_study(&self.options(command), &super::STOP)?.to_string())
    }
}
