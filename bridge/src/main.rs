//! `qsrmicro-bridge`: the BWAPI relay's command line; parses arguments and calls the library.

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};
use qsrmicro::protocol::{DEFAULT_MAX_LINE, Message, encode_line};
use qsrmicro_bridge::convert::{convert_units, frame_message, start_message};
use qsrmicro_bridge::game_data::GameDataBuffer;
use qsrmicro_bridge::map_file::{DEFAULT_FRAME_LIMIT, default_player, write_map};
use qsrmicro_bridge::relay::{Relay, RelayConfig, run};
use qsrmicro_bridge::source::GameSource;
use std::io::Write;
use std::path::PathBuf;

/// Relay a real Brood War game (BWAPI 4.4 client mode) to a qsrmicro bot over TCP.
#[derive(Parser)]
#[command(name = "qsrmicro-bridge", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Join the running BWAPI game as a client. In a game: serve one bot (it connects to
    /// --listen); in a replay (or a folder of them, one after another): record learning
    /// traces into --trace-dir.
    Run {
        /// Address bots connect to.
        #[arg(long, default_value = "127.0.0.1:7777")]
        listen: std::net::SocketAddr,
        /// Do not hold the game at its start until a bot has connected.
        #[arg(long)]
        no_wait: bool,
        /// Write the map (walkability, regions, starting units) as an emulator map file
        /// (maps/*.json format) at the game's start; `{map}` in the path becomes the
        /// map's name.
        #[arg(long)]
        save_map: Option<PathBuf>,
        /// Frame limit of the saved map, frames.
        #[arg(long, default_value_t = DEFAULT_FRAME_LIMIT)]
        map_frame_limit: u32,
        /// Replay mode: directory of the learning traces, one per player and map
        /// (PLAYER_MAP.trace.gz, appended to: one episode per replay).
        #[arg(long, default_value = "replay-traces")]
        trace_dir: PathBuf,
        /// Replay mode: record only this BWAPI player index (player 0 of --save-map).
        #[arg(long)]
        trace_player: Option<i32>,
        /// Maximum line length of the protocol, bytes.
        #[arg(long, default_value_t = DEFAULT_MAX_LINE)]
        max_line: usize,
        /// Seconds a new connection may take to send `hello`.
        #[arg(long, default_value_t = 10)]
        hello_timeout: u64,
    },
    /// Convert a zlib-compressed BWAPI game-data dump (e.g. rsbwapi's
    /// `*_frame0_buffer.bin`) offline: print a summary, optionally save its map and print
    /// the `start` and `frame` messages a bot would get.
    Buffer {
        file: PathBuf,
        #[arg(long)]
        save_map: Option<PathBuf>,
        /// BWAPI player that becomes player 0 of --save-map (default: the dump's own).
        #[arg(long)]
        map_player: Option<i32>,
        /// Frame limit of the saved map, frames.
        #[arg(long, default_value_t = DEFAULT_FRAME_LIMIT)]
        map_frame_limit: u32,
        /// Print the `start` and `frame` messages as JSON lines on stdout.
        #[arg(long)]
        messages: bool,
    },
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    match Cli::parse().command {
        Cmd::Run {
            listen,
            no_wait,
            save_map,
            map_frame_limit,
            trace_dir,
            trace_player,
            max_line,
            hello_timeout,
        } => {
            // rsbwapi panics on a malformed pid; say it clearly instead.
            if let Ok(pid) = std::env::var("RSBWAPI_SERVER_PID")
                && pid.parse::<u32>().is_err()
            {
                bail!("RSBWAPI_SERVER_PID=`{pid}` is not a process id");
            }
            let relay = Relay::new(RelayConfig {
                listen,
                wait_for_bot: !no_wait,
                save_map,
                map_frame_limit,
                trace_dir,
                trace_player,
                max_line,
                hello_timeout: std::time::Duration::from_secs(hello_timeout),
            })
            .with_context(|| format!("listening on {listen}"))?;
            tracing::info!("bots connect to {listen}; looking for a BWAPI server");
            run(relay);
            Ok(())
        }
        Cmd::Buffer {
            file,
            save_map,
            map_player,
            map_frame_limit,
            messages,
        } => {
            let b = GameDataBuffer::load_zlib(&file)?;
            let conv = convert_units(&b);
            let (w, h) = b.map_size_tiles();
            eprintln!(
                "{}: map `{}` {w}×{h} build tiles, frame {}, {} units converted, skipped {:?}, {} neutral",
                file.display(),
                qsrmicro_bridge::convert::display_map_name(&b),
                b.frame(),
                conv.units.len(),
                conv.skipped,
                conv.neutral
            );
            if let Some(path) = save_map {
                let Some(player) = map_player.or_else(|| default_player(&b)) else {
                    bail!(
                        "{}: no player has units qsrmicro models; nothing to save",
                        file.display()
                    );
                };
                let m = write_map(&b, player, map_frame_limit, &path)?;
                eprintln!(
                    "saved {} ({} regions; BWAPI player {player} as player 0: {} units, player 1: {}) to {}",
                    m.file.name,
                    m.file.regions.len(),
                    m.file.players[0].units.len(),
                    m.file.players[1].units.len(),
                    path.display()
                );
            }
            if messages {
                let me = b.self_player().unwrap_or(0).clamp(0, 255) as u8;
                let mut out = std::io::stdout().lock();
                out.write_all(&encode_line(&Message::Start(start_message(&b, &conv, me))))?;
                out.write_all(&encode_line(&Message::Frame(frame_message(
                    &b,
                    &conv,
                    Default::default(),
                ))))?;
            }
            Ok(())
        }
    }
}
