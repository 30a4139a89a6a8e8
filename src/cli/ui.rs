//! `qsrmicro ui`: people play, and are recorded, in the browser.

use super::args::SeedArg;
use crate::run::perturb::Noise;
use crate::ui::UiOptions;
use std::path::PathBuf;

/// Options of `qsrmicro ui`.
#[derive(clap::Args)]
pub struct UiArgs {
    /// A map file to offer besides the bundled maps (repeatable); the first is the one
    /// the page starts on (default: kiting).
    #[arg(long)]
    pub map: Vec<PathBuf>,
    /// TCP port (0: any free port; the address is printed on stderr).
    #[arg(long, default_value_t = UiOptions::new().port)]
    pub port: u16,
    /// Address to listen on.
    #[arg(long, default_value_t = UiOptions::new().bind)]
    pub bind: std::net::IpAddr,
    /// Record every episode played as a learning trace in this directory
    /// (NAME_MAP.trace.gz, appended to if it exists).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// The player's name in the traces.
    #[arg(long, default_value_t = UiOptions::new().player)]
    pub player: String,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Speed a page starts at, as a factor of Fastest (23.81 frames/s), 0.25 to 16.
    #[arg(long, default_value_t = UiOptions::new().speed)]
    pub speed: f64,
    /// End every episode after this many frames at most (short episodes, e.g. for tests).
    #[arg(long)]
    pub frame_limit: Option<u32>,
    /// Lock-step connections (`/ws?lockstep=1`): milliseconds to wait for a frame's commands.
    #[arg(long, default_value_t = UiOptions::new().deadline_ms)]
    pub deadline_ms: u32,
    /// Replay this trace (any: expert, learned, human) with play, pause, speed and a
    /// timeline, instead of playing.
    #[arg(long, conflicts_with_all = ["spectate", "record"])]
    pub watch: Option<PathBuf>,
    /// Watch this agent play player 0 live (builtin, expert, learned:MODEL, ...).
    #[arg(long, conflicts_with = "record")]
    pub spectate: Option<String>,
    /// DART (Laskey et al. 2017), the noise a page starts with (it can turn it off or
    /// change it): turn each of the person's move, attack-move and patrol points about
    /// its unit with this probability before it is played (seeded by the episode's seed);
    /// the trace, NAME_MAP.dart-pP-tDEG.trace.gz, keeps the person's own commands as the
    /// labels, as `record --noise` does.
    #[arg(long, value_name = "P", conflicts_with_all = ["watch", "spectate"])]
    pub noise: Option<f64>,
    /// Largest turn of a perturbed point, degrees (with --noise).
    #[arg(long, value_name = "DEG", default_value_t = 90.0, requires = "noise")]
    pub noise_turn: f64,
}

impl UiArgs {
    /// The server's options.
    pub fn options(&self) -> anyhow::Result<UiOptions> {
        let (lo, hi) = crate::ui::messages::SPEED_RANGE;
        if !(lo..=hi).contains(&self.speed) {
            anyhow::bail!("--speed {} is outside {lo} to {hi}", self.speed);
        }
        Ok(UiOptions {
            maps: self.map.clone(),
            bind: self.bind,
            port: self.port,
            record: self.record.clone(),
            player: self.player.clone(),
            seed: self.seed.seed,
            speed: self.speed,
            frame_limit: self.frame_limit,
            deadline_ms: self.deadline_ms,
            watch: self.watch.clone(),
            spectate: self.spectate.clone(),
            noise: self.noise.map(|p| Noise {
                p,
                max_turn_deg: self.noise_turn,
            }),
            ..UiOptions::new()
        })
    }

    /// Serves until the process is stopped (Ctrl-C: every finished episode is on disk).
    pub fn run(&self) -> anyhow::Result<String> {
        let opts = self.options()?;
        // Ctrl-C ends the server at once: each episode is flushed to its trace when it
        // ends, and an unfinished one is not a trace. Installed, not left to the default
        // action, so that a server started with SIGINT ignored (a background job of a
        // non-interactive shell inherits that) still stops on it.
        let _ = ctrlc::set_handler(|| {
            eprintln!("\ninterrupted: every finished episode is on disk");
            std::process::exit(130);
        });
        crate::ui::run_ui(&opts)?;
        Ok(String::new())
    }
}
