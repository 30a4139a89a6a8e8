//! One line of JSON → one [`Message`], or a [`DecodeError`] that names the line and what
//! was wrong with it (malformed JSON, no or unknown `type`, a missing or bad field with
//! its path such as `units[3].type`).

use super::framer::FramedLine;
use super::message::{
    Commands, End, ErrorMessage, FrameUpdate, Hello, MESSAGE_TYPES, Message, Start,
};
use serde::de::DeserializeOwned;

/// What was wrong with one line. The session goes on: the reader continues with the next
/// line, and the receiver answers with an `error` message carrying this text.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error(
        "line {line}: {len} bytes is over the maximum line length of {max} bytes; the line was skipped"
    )]
    TooLong { line: u64, len: usize, max: usize },
    #[error(
        "line {line}: the stream ended in the middle of a line ({len} bytes without a newline)"
    )]
    Truncated { line: u64, len: usize },
    #[error("line {line}: malformed JSON at column {column}: {reason}")]
    Malformed {
        line: u64,
        column: usize,
        reason: String,
    },
    #[error("line {line}: a message must be a JSON object, got {found}")]
    NotAnObject { line: u64, found: &'static str },
    #[error("line {line}: the message has no string field `type` (one of {known})", known = MESSAGE_TYPES.join(", "))]
    MissingType { line: u64 },
    #[error("line {line}: unknown message type `{found}` (known: {known})", known = MESSAGE_TYPES.join(", "))]
    UnknownType { line: u64, found: String },
    #[error("line {line}: `{kind}` message, field `{path}`: {reason}")]
    BadField {
        line: u64,
        kind: String,
        path: String,
        reason: String,
    },
}

impl DecodeError {
    /// The peer's line number the error is about (from 1).
    pub fn line(&self) -> u64 {
        match *self {
            DecodeError::TooLong { line, .. }
            | DecodeError::Truncated { line, .. }
            | DecodeError::Malformed { line, .. }
            | DecodeError::NotAnObject { line, .. }
            | DecodeError::MissingType { line }
            | DecodeError::UnknownType { line, .. }
            | DecodeError::BadField { line, .. } => line,
        }
    }

    /// The `error` message to send back to the peer.
    pub fn to_message(&self) -> Message {
        Message::error(self.to_string())
    }
}

/// Encodes one message as a line: compact JSON and `\n` (JSON strings escape newlines,
/// so the line has exactly one).
pub fn encode_line(msg: &Message) -> Vec<u8> {
    // Serialising these types cannot fail: every map key is a string. Non-finite floats
    // become `null`, which the peer reports as a bad field.
    let mut v = serde_json::to_vec(msg).unwrap_or_else(|e| {
        serde_json::to_vec(&Message::error(format!("could not encode message: {e}")))
            .unwrap_or_default()
    });
    v.push(b'\n');
    v
}

/// Only the `"type"` field of a message (the others are skipped unparsed).
#[derive(serde::Deserialize)]
struct Tag<'a> {
    #[serde(rename = "type", borrow)]
    kind: std::borrow::Cow<'a, str>,
}

/// Decodes one line (without its newline). `line` is its number, for the error.
///
/// Two streaming passes (the tag, then the body as its own struct) are about twice as fast
/// as serde's internally tagged enum, which buffers the whole message first.
pub fn decode_line(line: u64, bytes: &[u8]) -> Result<Message, DecodeError> {
    fn body<'a, T: serde::Deserialize<'a>>(
        bytes: &'a [u8],
        wrap: fn(T) -> Message,
    ) -> serde_json::Result<Message> {
        serde_json::from_slice::<T>(bytes).map(wrap)
    }
    let parsed = serde_json::from_slice::<Tag>(bytes).and_then(|t| match t.kind.as_ref() {
        "hello" => body(bytes, Message::Hello),
        "start" => body(bytes, Message::Start),
        "frame" => body(bytes, Message::Frame),
        "commands" => body(bytes, Message::Commands),
        "end" => body(bytes, Message::End),
        "error" => body(bytes, Message::Error),
        other => Err(serde::de::Error::custom(format!("unknown type `{other}`"))),
    });
    parsed.map_err(|e| diagnose(line, bytes, e))
}

/// Turns a framed line into a message or an error; `None` for a blank line (blank lines
/// are allowed and ignored, e.g. as keep-alives).
pub fn decode_framed(framed: FramedLine, max_line: usize) -> Option<Result<Message, DecodeError>> {
    match framed {
        FramedLine::Line { number, bytes } => {
            if bytes.iter().all(u8::is_ascii_whitespace) {
                None
            } else {
                Some(decode_line(number, &bytes))
            }
        }
        FramedLine::TooLong { number, len } => Some(Err(DecodeError::TooLong {
            line: number,
            len,
            max: max_line,
        })),
        FramedLine::Truncated { number, len } => {
            Some(Err(DecodeError::Truncated { line: number, len }))
        }
    }
}

/// The slow path, only taken for a bad line: find out what exactly is wrong.
fn diagnose(line: u64, bytes: &[u8], first: serde_json::Error) -> DecodeError {
    let value: serde_json::Value = match serde_json::from_slice(bytes) {
        Ok(v) => v,
        Err(e) => {
            return DecodeError::Malformed {
                line,
                column: e.column(),
                reason: strip_position(&e),
            };
        }
    };
    let found = match &value {
        serde_json::Value::Object(_) => None,
        serde_json::Value::Null => Some("null"),
        serde_json::Value::Bool(_) => Some("a boolean"),
        serde_json::Value::Number(_) => Some("a number"),
        serde_json::Value::String(_) => Some("a string"),
        serde_json::Value::Array(_) => Some("an array"),
    };
    if let Some(found) = found {
        return DecodeError::NotAnObject { line, found };
    }
    let Some(kind) = value
        .get("type")
        .and_then(|t| t.as_str())
        .map(str::to_string)
    else {
        return DecodeError::MissingType { line };
    };
    let located = match kind.as_str() {
        "hello" => locate::<Hello>(value),
        "start" => locate::<Start>(value),
        "frame" => locate::<FrameUpdate>(value),
        "commands" => locate::<Commands>(value),
        "end" => locate::<End>(value),
        "error" => locate::<ErrorMessage>(value),
        _ => return DecodeError::UnknownType { line, found: kind },
    };
    let (path, reason) = located.unwrap_or_else(|| (".".to_string(), strip_position(&first)));
    DecodeError::BadField {
        line,
        kind,
        path,
        reason,
    }
}

/// Deserialises the message body again with path tracking: the failing field's path and
/// the reason, or None if it deserialises this way.
fn locate<T: DeserializeOwned>(value: serde_json::Value) -> Option<(String, String)> {
    match serde_path_to_error::deserialize::<_, T>(value) {
        Ok(_) => None,
        Err(e) => {
            let path = e.path().to_string();
            Some((path, e.into_inner().to_string()))
        }
    }
}

/// serde_json's message without its " at line 1 column N" suffix (we report our own line).
fn strip_position(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_bad_lines() {
        let e = decode_line(3, b"{\"type\":\"hello\",").unwrap_err();
        assert!(matches!(e, DecodeError::Malformed { line: 3, .. }), "{e}");
        let e = decode_line(1, b"[1,2]").unwrap_err();
        assert!(
            matches!(
                e,
                DecodeError::NotAnObject {
                    found: "an array",
                    ..
                }
            ),
            "{e}"
        );
        let e = decode_line(1, br#"{"protocol":1}"#).unwrap_err();
        assert!(matches!(e, DecodeError::MissingType { .. }), "{e}");
        let e = decode_line(1, br#"{"type":"launch_nukes"}"#).unwrap_err();
        assert!(e.to_string().contains("`launch_nukes`"), "{e}");
        let e = decode_line(7, br#"{"type":"hello","protocol":1}"#).unwrap_err();
        assert!(e.to_string().contains("missing field `name`"), "{e}");
        assert_eq!(e.line(), 7);
    }
}
