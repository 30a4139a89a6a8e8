//! A raw wire-protocol peer for the tests that speak to `qsrmicro serve` or `qsrmicro bot`
//! line by line (`#[path = "common/raw.rs"] mod raw;`): what a bot in another language
//! would send and see.

// Each test file uses its own part of the helper.
#![allow(dead_code)]

use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::time::Duration;

/// One end of a protocol connection, read and written as JSON lines.
pub struct Raw {
    pub reader: BufReader<TcpStream>,
    pub writer: TcpStream,
}

impl Raw {
    /// Connects to `addr` (reads time out after 60 s).
    pub fn connect(addr: &str) -> Raw {
        Raw::of(TcpStream::connect(addr).unwrap())
    }

    /// The peer on an accepted or connected stream (reads time out after 60 s).
    pub fn of(s: TcpStream) -> Raw {
        s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        Raw {
            reader: BufReader::new(s.try_clone().unwrap()),
            writer: s,
        }
    }

    /// Sends a typed protocol message.
    pub fn send_message(&mut self, m: qsrmicro::protocol::Message) {
        self.writer
            .write_all(&qsrmicro::protocol::encode_line(&m))
            .unwrap();
    }

    /// Sends one line as it is (a newline is added).
    pub fn send(&mut self, line: &str) {
        self.writer.write_all(line.as_bytes()).unwrap();
        self.writer.write_all(b"\n").unwrap();
    }

    /// The next message as JSON; `None` at the end of the stream or when the peer reset
    /// it; a read that times out fails the test.
    pub fn recv(&mut self) -> Option<Value> {
        let mut line = String::new();
        match self.reader.read_line(&mut line) {
            Ok(0) => None,
            Ok(_) => Some(serde_json::from_str(&line).unwrap()),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => None,
            Err(e) => panic!("{e}"),
        }
    }

    /// The next message, which must be an `error`: its text.
    pub fn recv_error(&mut self) -> String {
        let m = self.recv().expect("an error message");
        assert_eq!(m["type"], "error", "{m}");
        m["message"].as_str().unwrap().to_string()
    }

    /// Says `hello` as bot `name`; the `start` the server answers with.
    pub fn hello(&mut self, name: &str) -> Value {
        self.send(&format!(
            r#"{{"type":"hello","protocol":2,"name":"{name}"}}"#
        ));
        let start = self.recv().unwrap();
        assert_eq!(start["type"], "start", "{start}");
        start
    }

    /// Answers frame `frame` with no commands.
    pub fn answer(&mut self, frame: u64) {
        self.send(&format!(
            r#"{{"type":"commands","frame":{frame},"commands":[]}}"#
        ));
    }
}
