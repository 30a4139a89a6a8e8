//! `qsrmicro ui`: people play the micro maps in a browser. A local web server runs the
//! game (the emulator, authoritative, at BW's speeds) and serves a page that is its
//! client: the page speaks the wire protocol of `bridge/PROTOCOL.md` over the WebSocket
//! `/ws`, so a person is just another bot to the game, and any bot can connect there too.
//! Every episode played is recorded as a learning trace.
//!
//! * [`routes`] — the page's files, `/ws`, the origin check and the one-player seat.
//! * [`session`] — one connection: handshake, then episodes at the chosen speed.
//! * [`messages`] — the UI's additions to the protocol (speed, pause, restart, map).
//! * [`recording`] — the traces of people's episodes, flushed per episode.
//! * [`catalogue`] — the maps a page can pick.
//! * [`watch`] — replaying a recorded trace (`--watch`) with a timeline.
//!
//! The page (`src/ui/page/`: HTML, CSS, plain JavaScript modules, no build step) is
//! compiled into the binary.

pub mod catalogue;
pub mod messages;
pub mod recording;
pub mod routes;
pub mod session;
pub mod watch;

use catalogue::Catalogue;
use recording::Recording;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};

/// How to run the UI server.
#[derive(Clone, Debug)]
pub struct UiOptions {
    /// Maps added to the bundled ones; the first is the one a page starts on.
    pub maps: Vec<PathBuf>,
    /// Address to listen on (127.0.0.1 unless told otherwise).
    pub bind: IpAddr,
    /// TCP port; 0 picks a free one (the address is printed on stderr).
    pub port: u16,
    /// Directory of the traces of the episodes played (none: no recording).
    pub record: Option<PathBuf>,
    /// The person's name in the traces.
    pub player: String,
    /// Run seed: episode i of a map's trace is seeded `episode_seed(seed, i)`.
    pub seed: u64,
    /// Speed a page starts at, factor of Fastest (23.81 frames/s).
    pub speed: f64,
    /// Caps every map's episodes at this many frames (short episodes for tests).
    pub frame_limit: Option<u32>,
    /// Lock-step connections: milliseconds to wait for a frame's `commands`.
    pub deadline_ms: u32,
    /// Milliseconds a new connection has to send its `hello`.
    pub handshake_timeout_ms: u64,
    /// Replay this trace instead of playing (`--watch`).
    pub watch: Option<PathBuf>,
    /// An agent plays player 0 and the page watches (`--spectate`); nothing is recorded.
    pub spectate: Option<String>,
    /// DART noise every connection starts with (`--noise`; a page's `noise` message
    /// changes its own from the next episode on): `None`, commands played as given.
    pub noise: Option<crate::run::perturb::Noise>,
}

impl UiOptions {
    /// Defaults: the bundled maps, 127.0.0.1:8080, no recording, player `human`, seed 0,
    /// Fastest, lock-step deadline 1000 ms, 10 s for the handshake.
    pub fn new() -> Self {
        UiOptions {
            maps: Vec::new(),
            bind: IpAddr::from([127, 0, 0, 1]),
            port: 8080,
            record: None,
            player: "human".to_string(),
            seed: 0,
            speed: 1.0,
            frame_limit: None,
            deadline_ms: 1000,
            handshake_timeout_ms: 10_000,
            watch: None,
            spectate: None,
            noise: None,
        }
    }
}

impl Default for UiOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// What every connection shares.
pub struct App {
    pub catalogue: Catalogue,
    pub recording: Mutex<Recording>,
    pub speed: f64,
    pub deadline_ms: u32,
    pub handshake_timeout_ms: u64,
    /// The trace being replayed, when watching.
    pub watch: Option<Arc<crate::trace::Trace>>,
    /// The agent playing player 0, when spectating.
    pub spectate: Option<String>,
    /// DART noise a connection starts with.
    pub noise: Option<crate::run::perturb::Noise>,
    /// Who plays now (the peer address), if anyone.
    seat: Mutex<Option<String>>,
}

/// The one player's seat, freed when the connection ends.
pub struct Seat(Arc<App>);

impl Drop for Seat {
    fn drop(&mut self) {
        *self.0.seat.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }
}

impl App {
    /// Takes the seat for `peer`, unless someone has it.
    pub fn take_seat(self: &Arc<Self>, peer: &str) -> Option<Seat> {
        let mut s = self.seat.lock().unwrap_or_else(|p| p.into_inner());
        if s.is_some() {
            return None;
        }
        *s = Some(peer.to_string());
        Some(Seat(Arc::clone(self)))
    }

    /// Who has the seat.
    pub fn seat_holder(&self) -> Option<String> {
        self.seat.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    pub(crate) fn lock_recording(&self) -> MutexGuard<'_, Recording> {
        self.recording.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// Runs the UI server until the process is stopped; prints the page's address on stderr.
pub fn run_ui(opts: &UiOptions) -> anyhow::Result<()> {
    if let Some(spec) = &opts.spectate {
        crate::agents::by_name(spec)?;
        if opts.record.is_some() {
            anyhow::bail!("spectating records nothing (`qsrmicro record` records an agent)");
        }
        if opts.noise.is_some() {
            anyhow::bail!(
                "spectating plays an agent's commands as it gives them (`qsrmicro record --noise` perturbs an agent's)"
            );
        }
    }
    if let Some(n) = &opts.noise {
        if opts.watch.is_some() {
            anyhow::bail!("watching a trace plays no commands, so none is perturbed");
        }
        n.check().map_err(anyhow::Error::msg)?;
    }
    let watch = match &opts.watch {
        Some(p) => {
            let t = crate::trace::read_trace(p)?;
            if t.episodes.is_empty() {
                anyhow::bail!("{}: the trace holds no whole episode to watch", p.display());
            }
            Some(Arc::new(t))
        }
        None => None,
    };
    let app = Arc::new(App {
        watch,
        spectate: opts.spectate.clone(),
        noise: opts.noise,
        catalogue: Catalogue::load(&opts.maps, opts.frame_limit)?,
        recording: Mutex::new(Recording::new(
            opts.record.clone(),
            &opts.player,
            opts.seed,
        )?),
        speed: opts.speed,
        deadline_ms: opts.deadline_ms,
        handshake_timeout_ms: opts.handshake_timeout_ms,
        seat: Mutex::new(None),
    });
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind((opts.bind, opts.port))
            .await
            .map_err(|e| anyhow::anyhow!("cannot listen on {}:{}: {e}", opts.bind, opts.port))?;
        let addr = listener.local_addr()?;
        eprintln!("qsrmicro ui: listening on {addr}; open http://{addr}/");
        axum::serve(
            listener,
            routes::router(app).into_make_service_with_connect_info::<SocketAddr>(),
        )
        .await?;
        Ok(())
    })
}
