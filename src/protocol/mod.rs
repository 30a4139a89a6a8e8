//! Wire messages (newline-delimited JSON) shared by the emulator server, the bot and the
//! BWAPI relay. The spec is `bridge/PROTOCOL.md`.
//!
//! * [`message`] — the messages (`hello`, `start`, `frame`, `commands`, `end`, `error`).
//! * [`framer`] — splits a byte stream into lines with a maximum length.
//! * [`decode`] — one line → one [`Message`] or a typed [`DecodeError`] naming what was wrong.
//! * [`sync_io`] / [`async_io`] — line reader and writer over `std::io` and tokio.
//! * [`handshake`] — the version checks both sides apply to `hello` and `start`.
//!
//! A decode error is per line: the reader keeps going, so a session answers a bad line
//! with an `error` message and continues.

pub mod async_io;
pub mod decode;
pub mod framer;
pub mod handshake;
pub mod message;
pub mod sync_io;

pub use async_io::{AsyncMessageReader, AsyncMessageWriter};
pub use decode::{DecodeError, decode_framed, decode_line, encode_line};
pub use framer::{DEFAULT_MAX_LINE, FramedLine, LineFramer};
pub use handshake::{
    HandshakeError, VersionMismatch, accept_hello, accept_start, bot_handshake, check_hello,
    check_start, serve_handshake,
};
pub use message::{
    Commands, End, ErrorMessage, FrameUpdate, GameResult, Hello, MESSAGE_TYPES, Message,
    PROTOCOL_VERSION, PlayerInfo, Start, UnitTypeInfo, WeaponInfo,
};
pub use sync_io::{Incoming, MessageReader, MessageWriter};
