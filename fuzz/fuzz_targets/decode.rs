//! Fuzzes the wire protocol's decoder: any bytes, cut into lines by the bounded framer and
//! read through chunks of any size, must give messages or typed errors — never a panic —
//! and every decoded message must encode to a line that decodes again.
#![no_main]

use libfuzzer_sys::fuzz_target;
use qsrmicro::protocol::{Message, MessageReader, decode_line, encode_line};
use std::io::{BufReader, Cursor};

fuzz_target!(|data: &[u8]| {
    // The first byte picks the transport's chunk size, so splits land everywhere.
    let (cap, body) = match data.split_first() {
        Some((&c, rest)) => (usize::from(c % 64) + 1, rest),
        None => (1, data),
    };
    // A small maximum line so the oversize path is exercised too.
    let reader = MessageReader::with_max_line(BufReader::with_capacity(cap, Cursor::new(body)), 4096);
    for item in reader {
        match item.expect("reading from memory cannot fail") {
            Ok(m) => round_trip(&m),
            Err(e) => {
                let text = e.to_string();
                assert!(text.starts_with("line "), "{text}");
                // The error we would send back is itself a valid message.
                round_trip(&e.to_message());
            }
        }
    }
    // The whole input as one line, without framing.
    if let Ok(m) = decode_line(1, body) {
        round_trip(&m);
    }
});

fn round_trip(m: &Message) {
    let line = encode_line(m);
    let back = decode_line(1, &line[..line.len() - 1])
        .unwrap_or_else(|e| panic!("re-encoded {} does not decode: {e}", m.kind()));
    assert_eq!(back.kind(), m.kind());
}
