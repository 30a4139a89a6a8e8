//! The bot's TCP connection on the relay side. The game thread never waits for the bot:
//! frames go into a one-slot mailbox (a frame the bot has not taken yet is replaced by the
//! newer one, and counted as dropped), commands arrive on a reader thread and wait in an
//! inbox until the next game frame takes them.

use qsrmicro::protocol::{
    Commands, HandshakeError, Hello, Message, MessageReader, MessageWriter, Start, accept_hello,
};
use std::collections::VecDeque;
use std::io::BufReader;
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Control messages (start, error, end) waiting beyond this are dropped: a bot that
/// reads nothing must not make the relay's memory grow.
const MAX_QUEUED_CONTROL: usize = 256;

#[derive(Default)]
struct Outbox {
    control: VecDeque<Message>,
    frame: Option<Message>,
    closed: bool,
}

struct Shared {
    outbox: Mutex<Outbox>,
    ready: Condvar,
    inbox: Mutex<Vec<Commands>>,
    alive: AtomicBool,
    dropped_frames: AtomicU64,
    bad_lines: AtomicU64,
}

/// A connected bot that completed the handshake.
pub struct BotLink {
    shared: Arc<Shared>,
    /// The bot's `hello`.
    pub hello: Hello,
    stream: TcpStream,
}

/// Why a connection did not become a bot.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("bot connection: {0}")]
    Io(#[from] std::io::Error),
    #[error("bot refused: {0}")]
    Handshake(#[from] HandshakeError),
}

impl BotLink {
    /// Reads the bot's `hello` (waiting at most `timeout`), refuses it with an `error`
    /// message if it is bad or speaks another version, else sends `start` and starts the
    /// reader and writer threads.
    pub fn handshake(
        stream: TcpStream,
        start: &Start,
        timeout: Duration,
        max_line: usize,
    ) -> Result<BotLink, LinkError> {
        stream.set_nodelay(true)?;
        stream.set_read_timeout(Some(timeout))?;
        let mut reader =
            MessageReader::with_max_line(BufReader::new(stream.try_clone()?), max_line);
        let mut writer = MessageWriter::with_max_line(stream.try_clone()?, max_line);
        let hello = match reader.read() {
            Ok(first) => accept_hello(first),
            Err(e) => return Err(e.into()),
        };
        let hello = match hello {
            Ok(h) => h,
            Err(e) => {
                // Best effort: tell the bot why before closing.
                let _ = writer.write(&e.to_message());
                return Err(e.into());
            }
        };
        stream.set_read_timeout(None)?;
        writer.write(&Message::Start(start.clone()))?;
        let shared = Arc::new(Shared {
            outbox: Mutex::new(Outbox::default()),
            ready: Condvar::new(),
            inbox: Mutex::new(Vec::new()),
            alive: AtomicBool::new(true),
            dropped_frames: AtomicU64::new(0),
            bad_lines: AtomicU64::new(0),
        });
        let s = shared.clone();
        std::thread::spawn(move || write_loop(writer, &s));
        let s = shared.clone();
        std::thread::spawn(move || read_loop(reader, &s));
        Ok(BotLink {
            shared,
            hello,
            stream,
        })
    }

    /// Offers this frame to the bot; never blocks. Returns false if the previous frame
    /// had not been sent yet (it is replaced and counted as dropped).
    pub fn send_frame(&self, frame: Message) -> bool {
        let mut out = lock(&self.shared.outbox);
        let replaced = out.frame.replace(frame).is_some();
        if replaced {
            self.shared.dropped_frames.fetch_add(1, Ordering::Relaxed);
        }
        self.shared.ready.notify_one();
        !replaced
    }

    /// Queues a control message (`error`, `end`); never blocks.
    pub fn send(&self, msg: Message) {
        let mut out = lock(&self.shared.outbox);
        if out.control.len() < MAX_QUEUED_CONTROL {
            out.control.push_back(msg);
            self.shared.ready.notify_one();
        }
    }

    /// Every `commands` message that arrived since the last call, oldest first.
    pub fn take_commands(&self) -> Vec<Commands> {
        std::mem::take(&mut *lock(&self.shared.inbox))
    }

    /// False once the bot disconnected or the connection failed.
    pub fn is_alive(&self) -> bool {
        self.shared.alive.load(Ordering::Relaxed)
    }

    /// Frames replaced before the bot took them.
    pub fn dropped_frames(&self) -> u64 {
        self.shared.dropped_frames.load(Ordering::Relaxed)
    }

    /// Bad lines the bot sent (each was answered with an `error`).
    pub fn bad_lines(&self) -> u64 {
        self.shared.bad_lines.load(Ordering::Relaxed)
    }

    /// Sends what is queued (waiting at most `timeout`), then closes the connection.
    pub fn close(self, timeout: Duration) {
        {
            let mut out = lock(&self.shared.outbox);
            out.closed = true;
            self.shared.ready.notify_one();
        }
        let deadline = std::time::Instant::now() + timeout;
        while self.is_alive() && std::time::Instant::now() < deadline {
            let empty = {
                let out = lock(&self.shared.outbox);
                out.control.is_empty() && out.frame.is_none()
            };
            if empty {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
    }
}

/// A poisoned lock only means another thread panicked mid-update of plain data; go on.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn write_loop(mut w: MessageWriter<TcpStream>, s: &Shared) {
    loop {
        let msg = {
            let mut out = lock(&s.outbox);
            loop {
                if let Some(m) = out.control.pop_front() {
                    break Some(m);
                }
                if let Some(m) = out.frame.take() {
                    break Some(m);
                }
                if out.closed || !s.alive.load(Ordering::Relaxed) {
                    break None;
                }
                out = s.ready.wait(out).unwrap_or_else(|p| p.into_inner());
            }
        };
        let Some(msg) = msg else { return };
        if let Err(e) = w.write(&msg) {
            tracing::warn!("bot connection lost while sending: {e}");
            s.alive.store(false, Ordering::Relaxed);
            return;
        }
    }
}

fn read_loop(mut r: MessageReader<BufReader<TcpStream>>, s: &Shared) {
    let reply = |msg: Message| {
        let mut out = lock(&s.outbox);
        if out.control.len() < MAX_QUEUED_CONTROL {
            out.control.push_back(msg);
            s.ready.notify_one();
        }
    };
    loop {
        match r.read() {
            Ok(Some(Ok(Message::Commands(c)))) => lock(&s.inbox).push(c),
            Ok(Some(Ok(Message::Error(e)))) => tracing::warn!("bot reports: {}", e.message),
            Ok(Some(Ok(other))) => {
                s.bad_lines.fetch_add(1, Ordering::Relaxed);
                reply(Message::error(format!(
                    "line {}: unexpected `{}` message during the game (expected `commands`)",
                    r.lines(),
                    other.kind()
                )));
            }
            Ok(Some(Err(e))) => {
                s.bad_lines.fetch_add(1, Ordering::Relaxed);
                tracing::warn!("bad line from bot: {e}");
                reply(e.to_message());
            }
            Ok(None) => {
                tracing::info!("bot disconnected");
                break;
            }
            Err(e) => {
                tracing::warn!("bot connection lost: {e}");
                break;
            }
        }
    }
    s.alive.store(false, Ordering::Relaxed);
    // Wake the writer so it sees the link is dead (holding the lock avoids a lost wake-up).
    let _guard = lock(&s.outbox);
    s.ready.notify_one();
}
