//! Argument groups shared by several commands, each with one set of defaults: the
//! library's ([`TrainOptions::default`]), so that a command without options and the
//! library make the same kind of model the project ships.

use crate::dagger::MixUnit;
use crate::learn::lbo::train::{TrainOptions, default_actions};
use crate::learn::lbo::{ActionSpec, ReprKind};
use crate::qsr::Frame;

/// `--seed`: one default for every command.
#[derive(clap::Args, Clone, Debug)]
pub struct SeedArg {
    /// Seed of everything random in the run: the episodes played, the cross-validation
    /// folds and the search's draws (the shipped models and the study use the default).
    #[arg(long, default_value_t = TrainOptions::default().seed)]
    pub seed: u64,
}

/// The representation search: how many candidates, scored how.
#[derive(clap::Args, Clone, Debug)]
#[command(next_help_heading = "Representation search")]
pub struct SearchArgs {
    /// Candidates the representation search evaluates (the first is the default
    /// representation).
    #[arg(long, alias = "iterations", default_value_t = TrainOptions::default().iterations)]
    pub search_iterations: usize,
    /// Cross-validation folds (by episode) of the search and of the model's scores.
    #[arg(long, default_value_t = TrainOptions::default().folds)]
    pub folds: usize,
    /// Rows the search scores each candidate on (a regular stride over the labelled
    /// frames; 0 = all).
    #[arg(long, default_value_t = TrainOptions::default().max_rows)]
    pub max_rows: usize,
    /// Rows the final model is fitted on (a regular stride over the labelled frames; 0 =
    /// all).
    #[arg(long, default_value_t = TrainOptions::default().final_rows)]
    pub final_rows: usize,
    /// λ of the L2 penalty on representation complexity (subtracted from R_K).
    #[arg(long, default_value_t = TrainOptions::default().penalty)]
    pub penalty: f64,
}

/// Whether the search starts with the shields calculus on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Shields {
    /// When the observed units have shields (Protoss).
    Auto,
    /// Always.
    On,
    /// Never.
    Off,
}

impl Shields {
    fn of(o: Option<bool>) -> Self {
        match o {
            None => Shields::Auto,
            Some(true) => Shields::On,
            Some(false) => Shields::Off,
        }
    }

    fn option(self) -> Option<bool> {
        match self {
            Shields::Auto => None,
            Shields::On => Some(true),
            Shields::Off => Some(false),
        }
    }
}

/// The search's start representation and the extra rows it keeps (`train` only).
#[derive(clap::Args, Clone, Debug)]
#[command(next_help_heading = "Representation search")]
pub struct SearchStartArgs {
    /// Start the search with the shields calculus on.
    #[arg(long, value_enum, default_value_t = Shields::of(TrainOptions::default().shields))]
    pub shields: Shields,
    /// Also keep every frame where a unit starts or stops acting (to or from idle).
    #[arg(long, action = clap::ArgAction::Set, default_value_t = TrainOptions::default().decision_rows)]
    pub decision_rows: bool,
    /// With the decision rows, also every frame where a unit turns from moving to firing
    /// or back.
    #[arg(long, action = clap::ArgAction::Set, default_value_t = TrainOptions::default().attack_decisions)]
    pub attack_decisions: bool,
    /// Calculi switched on in the search's start representation (e.g. health_cmp,reach).
    #[arg(long, value_delimiter = ',')]
    pub start_calculi: Vec<String>,
}

impl SearchStartArgs {
    /// The shields option of [`TrainOptions`].
    pub fn shields(&self) -> Option<bool> {
        self.shields.option()
    }
}

/// Target rings of an action label: WIDTHxCOUNT, pixels × rings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rings {
    pub width: u32,
    pub count: u8,
}

impl std::str::FromStr for Rings {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: expected WIDTHxCOUNT, e.g. 96x2");
        let (w, n) = s.split_once('x').ok_or_else(bad)?;
        Ok(Rings {
            width: w.parse().map_err(|_| bad())?,
            count: n.parse().map_err(|_| bad())?,
        })
    }
}

impl std::fmt::Display for Rings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.width, self.count)
    }
}

/// The reference frame of the action labels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// Sector 0 = east.
    Map,
    /// Towards the nearest enemy.
    Enemy,
    /// Along the unit's own heading.
    Facing,
    /// The enemy frame, reflected where the route to the goal turns left next: a mirrored
    /// map looks the same.
    Handed,
}

impl From<FrameArg> for Frame {
    fn from(f: FrameArg) -> Frame {
        match f {
            FrameArg::Map => Frame::Map,
            FrameArg::Enemy => Frame::Enemy,
            FrameArg::Facing => Frame::Facing,
            FrameArg::Handed => Frame::Handed,
        }
    }
}

impl From<Frame> for FrameArg {
    fn from(f: Frame) -> FrameArg {
        match f {
            Frame::Map => FrameArg::Map,
            Frame::Enemy => FrameArg::Enemy,
            Frame::Facing => FrameArg::Facing,
            Frame::Handed => FrameArg::Handed,
        }
    }
}

/// The action labels: what a predicted class says about the command.
#[derive(clap::Args, Clone, Debug)]
#[command(next_help_heading = "Action labels")]
pub struct ActionArgs {
    /// Star sectors of the target (2-16; fixed within the search).
    #[arg(long, default_value_t = default_actions().sectors)]
    pub action_sectors: u8,
    /// Move-target rings as WIDTHxCOUNT (pixels × rings, centre distance).
    #[arg(long, default_value_t = Rings { width: default_actions().move_ring_width, count: default_actions().move_rings })]
    pub action_move_rings: Rings,
    /// Attack-target rings as WIDTHxCOUNT (pixels × rings, box distance).
    #[arg(long, default_value_t = Rings { width: default_actions().attack_ring_width, count: default_actions().attack_rings })]
    pub action_attack_rings: Rings,
    /// Qualitative health bins of the attack target (0 = off).
    #[arg(long, default_value_t = default_actions().health_bins)]
    pub action_health: u8,
    /// Include the RCC5 region (walkability) of move targets.
    #[arg(long)]
    pub action_region: bool,
    /// Reference frame of the action labels and of the search's default state.
    #[arg(long, value_enum, default_value_t = FrameArg::from(default_actions().frame))]
    pub frame: FrameArg,
}

impl ActionArgs {
    /// The action labels these arguments ask for.
    pub fn spec(&self) -> ActionSpec {
        ActionSpec {
            sectors: self.action_sectors,
            move_ring_width: self.action_move_rings.width,
            move_rings: self.action_move_rings.count,
            attack_ring_width: self.action_attack_rings.width,
            attack_rings: self.action_attack_rings.count,
            health_bins: self.action_health,
            region: self.action_region,
            frame: self.frame.into(),
        }
    }
}

/// A state representation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Repr {
    /// Qualitative spatial relations.
    Qsr,
    /// Metric features (distances, angles, hit points).
    Metric,
}

impl From<Repr> for ReprKind {
    fn from(r: Repr) -> ReprKind {
        match r {
            Repr::Qsr => ReprKind::Qsr,
            Repr::Metric => ReprKind::Metric,
        }
    }
}

impl From<ReprKind> for Repr {
    fn from(r: ReprKind) -> Repr {
        match r {
            ReprKind::Qsr => Repr::Qsr,
            ReprKind::Metric => Repr::Metric,
        }
    }
}

/// Where DAgger's β-mixture draws who plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BetaPer {
    /// Per unit and frame.
    Decision,
    /// Per episode.
    Episode,
}

impl From<BetaPer> for MixUnit {
    fn from(b: BetaPer) -> MixUnit {
        match b {
            BetaPer::Decision => MixUnit::Decision,
            BetaPer::Episode => MixUnit::Episode,
        }
    }
}

impl From<MixUnit> for BetaPer {
    fn from(m: MixUnit) -> BetaPer {
        match m {
            MixUnit::Decision => BetaPer::Decision,
            MixUnit::Episode => BetaPer::Episode,
        }
    }
}

/// Whether to draw progress bars: when stderr is a terminal.
pub fn progress() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal()
}

/// `--shard I/N --shard-dir DIR`: one of the concurrently running shards of a job whose
/// steps need every shard's results (docs/cluster.md).
#[derive(clap::Args, Clone, Debug)]
#[command(next_help_heading = "Sharding (docs/cluster.md)")]
pub struct ExchangeArgs {
    /// Run as shard I of N (I from 1; `env` or `env/N` reads I from SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX): every shard runs the whole job but computes only its block
    /// of each step, exchanging the rest through --shard-dir. The N shards must run at the
    /// same time.
    #[arg(long, requires = "shard_dir")]
    pub shard: Option<crate::shard::ShardSpec>,
    /// The directory every shard of the job reads and writes its steps' parts in (shared
    /// between the nodes; one per job). A rerun shard reuses its parts there.
    #[arg(long, requires = "shard")]
    pub shard_dir: Option<std::path::PathBuf>,
    /// Seconds a shard waits for another shard's part of a step before it gives up,
    /// naming the missing shard.
    #[arg(long, default_value_t = crate::shard::DEFAULT_TIMEOUT_SECONDS)]
    pub shard_timeout: u64,
}

impl ExchangeArgs {
    /// The exchange of this shard (`None`: unsharded).
    pub fn exchange(&self) -> anyhow::Result<Option<crate::shard::Exchange>> {
        let (Some(spec), Some(dir)) = (&self.shard, &self.shard_dir) else {
            return Ok(None);
        };
        Ok(Some(crate::shard::Exchange {
            dir: dir.clone(),
            shard: spec.resolve()?,
            timeout: std::time::Duration::from_secs(self.shard_timeout),
        }))
    }
}
