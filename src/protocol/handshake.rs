//! The handshake rules both sides apply: the first message is `hello` (bot) / `start`
//! (server), and a different protocol version is refused with a clear message.

use super::async_io::{AsyncMessageReader, AsyncMessageWriter};
use super::decode::DecodeError;
use super::message::{Hello, Message, PROTOCOL_VERSION, Start};
use tokio::io::{AsyncBufRead, AsyncWrite};

/// The peer speaks another protocol version.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "protocol version mismatch: the {peer} speaks version {theirs}, this side speaks version {ours}; run a bot and a server of matching qsrmicro releases"
)]
pub struct VersionMismatch {
    /// "bot" or "server".
    pub peer: &'static str,
    pub theirs: u32,
    pub ours: u32,
}

/// Why a handshake failed. [`HandshakeError::to_message`] is what to send to the peer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HandshakeError {
    #[error(transparent)]
    Version(#[from] VersionMismatch),
    #[error("handshake: {0}")]
    Decode(#[from] DecodeError),
    #[error("handshake: expected a `{expected}` message first, got `{found}`")]
    Unexpected {
        expected: &'static str,
        found: &'static str,
    },
    #[error("handshake: the peer reported an error: {0}")]
    Peer(String),
    #[error("handshake: the connection closed before `{expected}`")]
    Closed { expected: &'static str },
    #[error("handshake: {message}")]
    Io {
        kind: std::io::ErrorKind,
        message: String,
    },
}

impl From<std::io::Error> for HandshakeError {
    fn from(e: std::io::Error) -> Self {
        HandshakeError::Io {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

impl HandshakeError {
    /// The `error` message telling the peer why it was refused.
    pub fn to_message(&self) -> Message {
        Message::error(self.to_string())
    }
}

/// Server side: accept a bot's `hello` if it speaks our version.
pub fn check_hello(h: &Hello) -> Result<(), VersionMismatch> {
    check("bot", h.protocol)
}

/// Bot side: accept a server's `start` if it speaks our version.
pub fn check_start(s: &Start) -> Result<(), VersionMismatch> {
    check("server", s.protocol)
}

fn check(peer: &'static str, theirs: u32) -> Result<(), VersionMismatch> {
    if theirs == PROTOCOL_VERSION {
        Ok(())
    } else {
        Err(VersionMismatch {
            peer,
            theirs,
            ours: PROTOCOL_VERSION,
        })
    }
}

/// Server side: what the first received line means. `None` is the end of the stream.
pub fn accept_hello(first: Option<Result<Message, DecodeError>>) -> Result<Hello, HandshakeError> {
    match first {
        None => Err(HandshakeError::Closed { expected: "hello" }),
        Some(Err(e)) => Err(e.into()),
        Some(Ok(Message::Hello(h))) => {
            check_hello(&h)?;
            Ok(h)
        }
        Some(Ok(Message::Error(e))) => Err(HandshakeError::Peer(e.message)),
        Some(Ok(other)) => Err(HandshakeError::Unexpected {
            expected: "hello",
            found: other.kind(),
        }),
    }
}

/// Bot side: what the server's first line means.
pub fn accept_start(first: Option<Result<Message, DecodeError>>) -> Result<Start, HandshakeError> {
    match first {
        None => Err(HandshakeError::Closed { expected: "start" }),
        Some(Err(e)) => Err(e.into()),
        Some(Ok(Message::Start(s))) => {
            check_start(&s)?;
            Ok(s)
        }
        Some(Ok(Message::Error(e))) => Err(HandshakeError::Peer(e.message)),
        Some(Ok(other)) => Err(HandshakeError::Unexpected {
            expected: "start",
            found: other.kind(),
        }),
    }
}

/// Server side over tokio: reads the bot's first line and accepts it as `hello`; on
/// failure tells the bot why (best effort) and returns the error. The server then sends
/// its `start`.
pub async fn serve_handshake<R, W>(
    reader: &mut AsyncMessageReader<R>,
    writer: &mut AsyncMessageWriter<W>,
) -> Result<Hello, HandshakeError>
where
    R: AsyncBufRead + Unpin,
    W: AsyncWrite + Unpin,
{
    let first = reader.read().await?;
    let result = accept_hello(first);
    if let Err(e) = &result
        && !matches!(e, HandshakeError::Closed { .. } | HandshakeError::Peer(_))
    {
        let _ = writer.write(&e.to_message()).await;
    }
    result
}

/// Bot side over tokio: sends `hello` and waits for `start`; a server of another version
/// is told so (best effort) and refused.
pub async fn bot_handshake<R, W>(
    reader: &mut AsyncMessageReader<R>,
    writer: &mut AsyncMessageWriter<W>,
    name: &str,
) -> Result<Start, HandshakeError>
where
    R: AsyncBufRead + Unpin,
    W: AsyncWrite + Unpin,
{
    writer.write(&Message::Hello(Hello::new(name))).await?;
    let first = reader.read().await?;
    let result = accept_start(first);
    if let Err(e) = &result
        && !matches!(e, HandshakeError::Closed { .. } | HandshakeError::Peer(_))
    {
        let _ = writer.write(&e.to_message()).await;
    }
    result
}
