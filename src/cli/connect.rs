//! Connect: `serve` (the emulator as a server) and `bot` (a bot process). Each command's
//! `run` returns the text to print on stdout.

use super::args::SeedArg;
use crate::net::{BotOptions, ServeOptions};
use std::path::PathBuf;

/// Options of `qsrmicro serve`.
#[derive(clap::Args)]
pub struct ServeArgs {
    /// Map file (maps/*.json).
    #[arg(long)]
    pub map: PathBuf,
    /// TCP port (0: any free port; the address is printed on stderr).
    #[arg(long)]
    pub port: u16,
    /// Address to listen on.
    #[arg(long, default_value_t = defaults().bind)]
    pub bind: std::net::IpAddr,
    /// Episodes to play, then exit.
    #[arg(long, default_value_t = defaults().episodes)]
    pub episodes: u32,
    #[command(flatten)]
    pub seed: SeedArg,
    /// Record traces of the connected bot into this file (.gz: gzip).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Print the `bench --json` object (plus network counts) at the end.
    #[arg(long)]
    pub json: bool,
    /// Step at 23.81 frames per second, never waiting for the bot.
    #[arg(long)]
    pub realtime: bool,
    /// Lock-step: milliseconds to wait for a frame's commands.
    #[arg(long, default_value_t = defaults().deadline_ms)]
    pub deadline_ms: u32,
    /// Milliseconds a connection has to say hello.
    #[arg(long, default_value_t = defaults().handshake_timeout_ms)]
    pub handshake_timeout_ms: u64,
    /// Maximum line length, bytes.
    #[arg(long, default_value_t = defaults().max_line)]
    pub max_line: usize,
}

/// The library's server defaults (map and port aside).
fn defaults() -> ServeOptions {
    ServeOptions::new(PathBuf::new(), 0)
}

impl ServeArgs {
    /// The server's options.
    pub fn options(&self) -> ServeOptions {
        ServeOptions {
            bind: self.bind,
            episodes: self.episodes,
            seed: self.seed.seed,
            record: self.record.clone(),
            realtime: self.realtime,
            deadline_ms: self.deadline_ms,
            handshake_timeout_ms: self.handshake_timeout_ms,
            max_line: self.max_line,
            ..ServeOptions::new(self.map.clone(), self.port)
        }
    }

    /// Serves the episodes; the report.
    pub fn run(&self) -> anyhow::Result<String> {
        crate::net::serve::serve_cli(&self.options(), self.json)
    }
}

/// Options of `qsrmicro bot`.
#[derive(clap::Args)]
pub struct BotArgs {
    /// Server address, HOST:PORT.
    #[arg(long)]
    pub connect: String,
    /// Agent spec (builtin, expert, random, learned:PATH, …).
    #[arg(long, default_value = "builtin")]
    pub agent: String,
    /// Episodes to play, then exit (default: until the server is gone).
    #[arg(long)]
    pub episodes: Option<u32>,
    /// Connection attempts after a failed one.
    #[arg(long, default_value_t = BotOptions::new("", "").retries)]
    pub retries: u32,
    /// Milliseconds between connection attempts.
    #[arg(long, default_value_t = BotOptions::new("", "").retry_ms)]
    pub retry_ms: u64,
    /// Maximum line length, bytes.
    #[arg(long, default_value_t = BotOptions::new("", "").max_line)]
    pub max_line: usize,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl BotArgs {
    /// The bot's options.
    pub fn options(&self) -> BotOptions {
        BotOptions {
            episodes: self.episodes,
            retries: self.retries,
            retry_ms: self.retry_ms,
            max_line: self.max_line,
            ..BotOptions::new(&self.connect, &self.agent)
        }
    }

    /// Plays until done; the report.
    pub fn run(&self) -> anyhow::Result<String> {
        crate::net::bot::bot_cli(&self.options(), self.json)
    }
}
