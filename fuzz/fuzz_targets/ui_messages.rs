//! Fuzzes the decoder of `qsrmicro ui`'s client messages (the protocol's and the UI's
//! own: speed, pause, restart, map, seek): any bytes give a message or an error naming its
//! line — never a panic — and every decoded UI request encodes to JSON that decodes to
//! the same request.
#![no_main]

use libfuzzer_sys::fuzz_target;
use qsrmicro::ui::messages::{ClientMessage, decode_client};

fuzz_target!(|data: &[u8]| {
    match decode_client(3, data) {
        Ok(ClientMessage::Ui(req)) => {
            let text = serde_json::to_vec(&req).expect("a request encodes");
            assert_eq!(decode_client(1, &text), Ok(ClientMessage::Ui(req)));
        }
        Ok(ClientMessage::Protocol(_)) => {}
        Err(e) => assert!(e.starts_with("line 3: "), "{e}"),
    }
});
