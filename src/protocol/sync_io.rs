//! Blocking message reader and writer over `std::io` (the BWAPI relay uses these; the
//! tokio versions are in [`super::async_io`]).

use super::decode::{DecodeError, decode_framed, encode_line};
use super::framer::{DEFAULT_MAX_LINE, LineFramer};
use super::message::Message;
use std::io::{self, BufRead, Write};

/// One received line: a message, or what was wrong with the line (the stream goes on).
pub type Incoming = Result<Message, DecodeError>;

/// Reads messages, one per line, from a buffered byte stream.
pub struct MessageReader<R> {
    inner: R,
    framer: LineFramer,
    eof: bool,
}

impl<R: BufRead> MessageReader<R> {
    /// A reader with the default maximum line length ([`DEFAULT_MAX_LINE`], 4 MiB).
    pub fn new(inner: R) -> Self {
        Self::with_max_line(inner, DEFAULT_MAX_LINE)
    }

    /// A reader that skips and reports lines longer than `max_line` bytes.
    pub fn with_max_line(inner: R, max_line: usize) -> Self {
        MessageReader {
            inner,
            framer: LineFramer::new(max_line),
            eof: false,
        }
    }

    /// The next line: `Ok(None)` at the end of the stream, `Ok(Some(Err(_)))` for a bad
    /// line (call again for the next one), `Err(_)` when the connection fails (after which
    /// the reader is at its end, except after a read timeout, which may be retried).
    pub fn read(&mut self) -> io::Result<Option<Incoming>> {
        loop {
            if self.eof {
                return Ok(None);
            }
            let chunk = match self.inner.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    // A timeout can be retried; any other failure ends the stream, so a
                    // loop over the reader cannot spin on the same error.
                    if !is_timeout(&e) {
                        self.eof = true;
                    }
                    return Err(e);
                }
            };
            if chunk.is_empty() {
                self.eof = true;
                return Ok(self
                    .framer
                    .finish()
                    .and_then(|l| decode_framed(l, self.framer.max_line())));
            }
            let (used, line) = self.framer.push(chunk);
            self.inner.consume(used);
            if let Some(l) = line
                && let Some(incoming) = decode_framed(l, self.framer.max_line())
            {
                return Ok(Some(incoming));
            }
        }
    }

    /// Lines read so far (the number the next error would be off by one from).
    pub fn lines(&self) -> u64 {
        self.framer.lines()
    }

    pub fn get_ref(&self) -> &R {
        &self.inner
    }
}

impl<R: BufRead> Iterator for MessageReader<R> {
    type Item = io::Result<Incoming>;
    fn next(&mut self) -> Option<Self::Item> {
        self.read().transpose()
    }
}

/// Whether an I/O error is a read timeout (`set_read_timeout`), which leaves the stream usable.
pub(super) fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
    )
}

/// Writes messages, one per line, flushing after each.
pub struct MessageWriter<W> {
    inner: W,
    max_line: usize,
}

impl<W: Write> MessageWriter<W> {
    /// A writer that refuses messages over [`DEFAULT_MAX_LINE`] (the peer would skip them).
    pub fn new(inner: W) -> Self {
        Self::with_max_line(inner, DEFAULT_MAX_LINE)
    }

    pub fn with_max_line(inner: W, max_line: usize) -> Self {
        MessageWriter { inner, max_line }
    }

    /// Sends one message and flushes. A message longer than the maximum line is not sent
    /// (an `InvalidInput` error says by how much).
    pub fn write(&mut self, msg: &Message) -> io::Result<()> {
        let line = checked_line(msg, self.max_line)?;
        self.inner.write_all(&line)?;
        self.inner.flush()
    }

    pub fn get_ref(&self) -> &W {
        &self.inner
    }

    pub fn into_inner(self) -> W {
        self.inner
    }
}

/// The encoded line, or an error if it is over `max_line` bytes (newline excluded).
pub(super) fn checked_line(msg: &Message, max_line: usize) -> io::Result<Vec<u8>> {
    let line = encode_line(msg);
    if line.len() - 1 > max_line {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "`{}` message is {} bytes, over the maximum line length of {max_line} bytes",
                msg.kind(),
                line.len() - 1
            ),
        ));
    }
    Ok(line)
}
