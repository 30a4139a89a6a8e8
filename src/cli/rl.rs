//! Improve: `qsrmicro rl`, SARSA(λ) past the learned model (RL-METRIC, RL-QSR,
//! RL-QSR-EXPERT).

use crate::agents::rl::Algo;
use crate::learn::rl::{QsrTiling, SarsaParams};
use crate::rl::curve::recent_mean;
use crate::rl::seeds::{format_summary, train_part, train_seeds};
use crate::rl::{Anneal, CurveRow, RlOptions, train};
use crate::shard::ShardSpec;
use std::path::PathBuf;

/// The help heading of EXPERT-LbO's options.
const EXPERT: &str = "EXPERT-LbO (rl-qsr-expert)";
/// The help heading of the learning rates.
const RATES: &str = "SARSA(λ)";

/// A learner of the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum AlgoArg {
    RlMetric,
    RlQsr,
    RlQsrExpert,
}

impl From<AlgoArg> for Algo {
    fn from(a: AlgoArg) -> Algo {
        match a {
            AlgoArg::RlMetric => Algo::RlMetric,
            AlgoArg::RlQsr => Algo::RlQsr,
            AlgoArg::RlQsrExpert => Algo::RlQsrExpert,
        }
    }
}

/// Which keys a QSR state gives.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum QsrKeys {
    Joint,
    Single,
    Both,
}

/// Options of `qsrmicro rl`.
#[derive(clap::Args)]
pub struct RlArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// The learner.
    #[arg(long, value_enum, default_value = "rl-qsr-expert")]
    pub algo: AlgoArg,
    /// The behaviour model whose representation, action vocabulary and (rl-qsr-expert)
    /// advice the learner uses.
    #[arg(long, alias = "model")]
    pub expert: PathBuf,
    /// Training episodes.
    #[arg(long, default_value_t = RlOptions::default().episodes)]
    pub episodes: u32,
    /// Seed of the training episodes and of the learner's draws.
    #[arg(long, default_value_t = RlOptions::default().seed)]
    pub seed: u64,
    /// Train once per seed of this list (e.g. `1,2,3,4,5`; in parallel), each to --out
    /// with `{seed}` replaced, and print their final greedy scores with the spread.
    #[arg(long, value_delimiter = ',', conflicts_with = "seed")]
    pub seeds: Vec<u64>,
    /// The policy file (`.json.gz` is compressed); the curve goes to OUT.csv and OUT.svg,
    /// checkpoints to OUT.checkpoint.gz and OUT.checkpoint.state.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Train only shard I of N of the --seeds (I from 1; `env` or `env/N` reads I from
    /// SLURM_ARRAY_TASK_ID, or JOB_COMPLETION_INDEX + 1) and write its part to
    /// --part-out; `qsrmicro merge` prints the summary from the parts.
    #[arg(long, requires_all = ["part_out", "seeds"], help_heading = "Sharding (docs/cluster.md)")]
    pub shard: Option<ShardSpec>,
    /// The part file of --shard (`{I}` and `{N}` are replaced by the shard's index and
    /// count); written through a temporary file and a rename.
    #[arg(long, requires = "shard", help_heading = "Sharding (docs/cluster.md)")]
    pub part_out: Option<PathBuf>,
    /// Episodes between checkpoints (each evaluates the greedy policy).
    #[arg(long, default_value_t = RlOptions::default().checkpoint_every)]
    pub checkpoint_every: u32,
    /// Greedy evaluation episodes at each checkpoint.
    #[arg(long, default_value_t = RlOptions::default().eval_episodes)]
    pub eval_episodes: u32,
    /// Run seed of the evaluation episodes (never trained on).
    #[arg(long, default_value_t = RlOptions::default().eval_seed)]
    pub eval_seed: u64,
    /// Frames a decision is held.
    #[arg(long, default_value_t = RlOptions::default().decide_every)]
    pub decide_every: u32,
    /// Softmax temperature (reward units).
    #[arg(long, default_value_t = RlOptions::default().tau)]
    pub tau: f32,
    /// Explore ε-greedily with this ε instead of by softmax.
    #[arg(long)]
    pub epsilon: Option<f32>,
    /// Step size α.
    #[arg(long, default_value_t = SarsaParams::default().alpha, help_heading = RATES)]
    pub alpha: f32,
    /// Discount γ per frame.
    #[arg(long, default_value_t = SarsaParams::default().gamma, help_heading = RATES)]
    pub gamma: f32,
    /// Trace decay λ per frame.
    #[arg(long, default_value_t = SarsaParams::default().lambda, help_heading = RATES)]
    pub lambda: f32,
    /// log2 of the value table's rows.
    #[arg(long, default_value_t = RlOptions::default().bits, help_heading = RATES)]
    pub bits: u8,
    /// Tilings of the metric state (rl-metric).
    #[arg(long, default_value_t = RlOptions::default().tilings, help_heading = RATES)]
    pub tilings: u8,
    /// The keys of a QSR state: `joint` (tabular: the whole state), `single` (each
    /// relation alone) or `both`.
    #[arg(long, value_enum, default_value = "joint", help_heading = RATES)]
    pub qsr_keys: QsrKeys,
    /// φ at the start: the probability of following the model.
    #[arg(long, default_value_t = Anneal::default().phi, help_heading = EXPERT)]
    pub phi: f64,
    /// φ's floor.
    #[arg(long, default_value_t = Anneal::default().phi_min, help_heading = EXPERT)]
    pub phi_min: f64,
    /// φ's factor per accepted window.
    #[arg(long, default_value_t = Anneal::default().decay, help_heading = EXPERT)]
    pub phi_decay: f64,
    /// Episodes per window of the acceptance rule.
    #[arg(long, default_value_t = Anneal::default().window, help_heading = EXPERT)]
    pub window: u32,
    /// Share of the first window's mean score a window keeps to be accepted.
    #[arg(long, default_value_t = Anneal::default().accept, help_heading = EXPERT)]
    pub accept: f64,
    /// Probability ρ that a followed action is perturbed.
    #[arg(long, default_value_t = RlOptions::default().rho, help_heading = EXPERT)]
    pub rho: f64,
    /// Standard deviation of the perturbation, in sectors and rings.
    #[arg(long, default_value_t = RlOptions::default().noise, help_heading = EXPERT)]
    pub noise: f64,
    /// Margin (reward units) by which another action's value must beat the model's
    /// action's for the policy to leave the model: 0 is plain greedy.
    #[arg(long, default_value_t = RlOptions::default().advice_margin, help_heading = EXPERT)]
    pub advice_margin: f32,
    /// Realisation options of the learner (e.g. `guard=1&commit=0`).
    #[arg(long, default_value = "")]
    pub realise: String,
}

impl RlArgs {
    pub fn options(&self) -> RlOptions {
        RlOptions {
            map: self.map.clone(),
            algo: self.algo.into(),
            model: self.expert.clone(),
            episodes: self.episodes,
            seed: self.seed,
            out: self.out.clone(),
            checkpoint_every: self.checkpoint_every,
            sarsa: SarsaParams {
                alpha: self.alpha,
                gamma: self.gamma,
                lambda: self.lambda,
            },
            tau: self.tau,
            epsilon: self.epsilon,
            anneal: Anneal {
                phi: self.phi,
                phi_min: self.phi_min,
                decay: self.phi_decay,
                window: self.window,
                accept: self.accept,
            },
            rho: self.rho,
            noise: self.noise,
            advice_margin: self.advice_margin,
            decide_every: self.decide_every,
            bits: self.bits,
            tilings: self.tilings,
            qsr_keys: QsrTiling {
                joint: !matches!(self.qsr_keys, QsrKeys::Single),
                single: !matches!(self.qsr_keys, QsrKeys::Joint),
            },
            reward: None,
            realise: self.realise.clone(),
            eval_episodes: self.eval_episodes,
            eval_seed: self.eval_seed,
        }
    }

    /// Trains every seed of --seeds (or this shard's block of them), a progress line per
    /// seed at each checkpoint; the summary (or the part written) on stdout.
    fn run_seeds(&self, o: &RlOptions) -> anyhow::Result<String> {
        let show = |seed: u64, rows: &[CurveRow]| {
            if let Some(r) = rows.last().filter(|r| r.eval.is_some()) {
                let (n, mean) = recent_mean(rows);
                eprintln!(
                    "seed {seed}, episode {:>5}: mean of last {n} {mean:.2}, φ {:.3}, greedy {:.2} [checkpoint]",
                    r.episode + 1,
                    r.phi,
                    r.eval.unwrap_or_default()
                );
            }
        };
        if let (Some(spec), Some(out)) = (&self.shard, &self.part_out) {
            let shard = spec.resolve()?;
            let path = shard.path(out);
            let Some(part) = train_part(o, &self.seeds, shard, &super::STOP, &show)? else {
                return Err(super::merge::interrupted(
                    shard,
                    " to resume from the checkpoints",
                ));
            };
            return super::merge::write_part(&path, &part, &part.part, "seeds");
        }
        let runs = train_seeds(o, &self.seeds, 0..self.seeds.len(), &super::STOP, &show)?;
        let interrupted = runs.iter().any(|(_, i)| *i);
        let runs: Vec<_> = runs.into_iter().map(|(r, _)| r).collect();
        let mut out = format_summary(&runs, o.eval_episodes, o.eval_seed);
        if interrupted {
            out.push_str("interrupted: rerun to resume every seed from its last checkpoint\n");
        }
        Ok(out)
    }

    /// Trains; a progress line on stderr every 10 episodes and at each checkpoint, the
    /// summary on stdout.
    pub fn run(&self) -> anyhow::Result<String> {
        super::install_ctrlc();
        let o = self.options();
        if !self.seeds.is_empty() {
            return self.run_seeds(&o);
        }
        let every = o.checkpoint_every.max(1);
        let mut show = |rows: &[CurveRow]| {
            let Some(r) = rows.last() else {
                return;
            };
            if (r.episode + 1) % 10 == 0 || r.eval.is_some() {
                let (n, mean) = recent_mean(rows);
                let eval = r.eval.map_or(String::new(), |e| format!(", greedy {e:.2}"));
                let ckpt = if (r.episode + 1) % every == 0 {
                    " [checkpoint]"
                } else {
                    ""
                };
                eprintln!(
                    "episode {:>5}: score {:.2} (mean of last {n}: {mean:.2}), φ {:.3}{eval}{ckpt}",
                    r.episode + 1,
                    r.score,
                    r.phi
                );
            }
        };
        let s = train(&o, &super::STOP, &mut show)?;
        let mut out = String::new();
        out.push_str(&format!(
            "{} on {}: {} episodes in {:.0} s{}\n",
            o.algo.name(),
            o.map.display(),
            s.episodes,
            s.seconds,
            if s.interrupted {
                " (interrupted: rerun to resume from the last checkpoint)"
            } else {
                ""
            }
        ));
        out.push_str(&format!(
            "evaluation ({} episodes, seed {}): expert {:.2}, model {:.2}, greedy policy {}\n",
            o.eval_episodes,
            o.eval_seed,
            s.levels.expert,
            s.levels.model,
            s.final_eval.map_or("-".to_string(), |e| format!("{e:.2}"))
        ));
        out.push_str(&format!(
            "wrote {}, {}, {}\n",
            o.out.display(),
            o.csv_path().display(),
            o.svg_path().display()
        ));
        Ok(out)
    }
}
