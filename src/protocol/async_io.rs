//! The tokio message reader and writer; same behaviour as [`super::sync_io`].
//!
//! [`AsyncMessageReader::read`] is cancel-safe (the partial line lives in the framer and
//! no bytes are consumed across an await), so it can sit in a `tokio::select!` with a
//! frame deadline.

use super::decode::decode_framed;
use super::framer::{DEFAULT_MAX_LINE, FramedLine, LineFramer};
use super::message::Message;
use super::sync_io::{Incoming, checked_line, is_timeout};
use std::io;
use tokio::io::{AsyncBufRead, AsyncBufReadExt, AsyncWrite, AsyncWriteExt};

/// Reads messages, one per line, from a tokio buffered stream.
pub struct AsyncMessageReader<R> {
    inner: R,
    framer: LineFramer,
    eof: bool,
}

impl<R: AsyncBufRead + Unpin> AsyncMessageReader<R> {
    pub fn new(inner: R) -> Self {
        Self::with_max_line(inner, DEFAULT_MAX_LINE)
    }

    pub fn with_max_line(inner: R, max_line: usize) -> Self {
        AsyncMessageReader {
            inner,
            framer: LineFramer::new(max_line),
            eof: false,
        }
    }

    /// The next line: `Ok(None)` at the end of the stream, `Ok(Some(Err(_)))` for a bad
    /// line (call again), `Err(_)` when the connection fails.
    pub async fn read(&mut self) -> io::Result<Option<Incoming>> {
        loop {
            match self.read_framed().await? {
                None => return Ok(None),
                Some(l) => {
                    if let Some(incoming) = decode_framed(l, self.framer.max_line()) {
                        return Ok(Some(incoming));
                    }
                }
            }
        }
    }

    /// The next line as cut by the framer, not decoded (blank lines included), for a
    /// receiver that also reads fields the typed message does not hold. Cancel-safe.
    pub async fn read_framed(&mut self) -> io::Result<Option<FramedLine>> {
        loop {
            if self.eof {
                return Ok(None);
            }
            let chunk = match self.inner.fill_buf().await {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    if !is_timeout(&e) {
                        self.eof = true;
                    }
                    return Err(e);
                }
            };
            if chunk.is_empty() {
                self.eof = true;
                return Ok(self.framer.finish());
            }
            let (used, line) = self.framer.push(chunk);
            self.inner.consume(used);
            if line.is_some() {
                return Ok(line);
            }
        }
    }

    /// The maximum line length, bytes.
    pub fn max_line(&self) -> usize {
        self.framer.max_line()
    }

    pub fn lines(&self) -> u64 {
        self.framer.lines()
    }
}

/// Writes messages, one per line, flushing after each.
pub struct AsyncMessageWriter<W> {
    inner: W,
    max_line: usize,
}

impl<W: AsyncWrite + Unpin> AsyncMessageWriter<W> {
    pub fn new(inner: W) -> Self {
        Self::with_max_line(inner, DEFAULT_MAX_LINE)
    }

    pub fn with_max_line(inner: W, max_line: usize) -> Self {
        AsyncMessageWriter { inner, max_line }
    }

    /// Sends one message and flushes; a message over the maximum line is refused.
    pub async fn write(&mut self, msg: &Message) -> io::Result<()> {
        let line = checked_line(msg, self.max_line)?;
        self.inner.write_all(&line).await?;
        self.inner.flush().await
    }

    /// The stream underneath, to write a line this writer does not encode or to shut it down.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.inner
    }

    pub fn into_inner(self) -> W {
        self.inner
    }
}
