//! The emulator and the bot as two processes over TCP, speaking the wire protocol of
//! [`crate::protocol`] (spec: `bridge/PROTOCOL.md`).
//!
//! * [`serve`] — `qsrmicro serve`: the emulator as a server; the bot plays player 0, the
//!   map's opponent agent plays player 1 in-process; lock-step with a per-frame deadline,
//!   or real time; traces of whatever connects; the `bench` JSON at the end.
//! * [`bot`] — `qsrmicro bot`: any [`crate::agents::by_name`] agent as a network client,
//!   with reconnects and a latency report.
//! * [`convert`] — observation ⇄ `frame` message, and the `start` message of a scenario.
//! * [`latency`] — p50/p99/max summaries in microseconds.
//!
//! The emulator fills `start.seed` with the seed the bot's agent gets in
//! [`crate::agents::EpisodeInfo::seed`], the same as the in-process benchmark gives it, so a
//! seeded agent plays the same over the socket.

pub mod bot;
pub mod convert;
pub mod latency;
pub mod serve;

pub use bot::{BotOptions, BotReport, run_bot};
pub use latency::{Latencies, LatencySummary};
pub use serve::{ServeOptions, ServeReport, run_serve};

/// Runs a future to completion on a single-threaded tokio runtime (one connection at a
/// time needs no more; the emulator steps on this thread).
pub(crate) fn block_on<F: std::future::Future>(f: F) -> std::io::Result<F::Output> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()?;
    Ok(rt.block_on(f))
}
