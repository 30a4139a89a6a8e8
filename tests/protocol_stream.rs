//! The line readers and writers under garbage, truncated lines and huge messages: no
//! panic, a typed error per bad line, and the session goes on with the next line.

use proptest::prelude::*;
use qsrmicro::game::{Command, Score};
use qsrmicro::protocol::{
    AsyncMessageReader, AsyncMessageWriter, Commands, DecodeError, FrameUpdate, Hello, Incoming,
    Message, MessageReader, MessageWriter, encode_line,
};
use rand::{RngExt, SeedableRng};
use std::io::{BufReader, Cursor};

fn commands(frame: u32) -> Message {
    Message::Commands(Commands {
        frame,
        commands: vec![Command::Attack { unit: 1, target: 2 }],
    })
}

/// Everything a reader yields for `bytes`, read through a `BufReader` of `cap` bytes.
fn read_all(bytes: &[u8], max_line: usize, cap: usize) -> Vec<Incoming> {
    let r = BufReader::with_capacity(cap, Cursor::new(bytes.to_vec()));
    MessageReader::with_max_line(r, max_line)
        .map(|x| x.expect("reading from memory does not fail"))
        .collect()
}

#[test]
fn a_bad_line_is_reported_and_the_next_line_is_read() {
    let mut input = Vec::new();
    input.extend(encode_line(&Message::Hello(Hello::new("b"))));
    input.extend(b"this is not json\n");
    input.extend(b"\n   \n"); // blank lines are keep-alives, not errors
    input.extend(b"{\"type\":\"commands\",\"frame\":\n");
    input.extend(b"{\"type\":\"fly\"}\r\n");
    input.extend(encode_line(&commands(4)));
    let got = read_all(&input, 1 << 20, 8);
    assert_eq!(got.len(), 5, "{got:?}");
    assert_eq!(got[0], Ok(Message::Hello(Hello::new("b"))));
    assert!(
        matches!(
            &got[1],
            Err(DecodeError::Malformed {
                line: 2,
                column: 2,
                ..
            })
        ),
        "{:?}",
        got[1]
    );
    assert!(
        matches!(&got[2], Err(DecodeError::Malformed { line: 5, .. })),
        "{:?}",
        got[2]
    );
    assert!(
        got[2]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("EOF while parsing")
    );
    assert!(matches!(&got[3], Err(DecodeError::UnknownType { line: 6, found }) if found == "fly"));
    assert_eq!(got[4], Ok(commands(4)));
}

#[test]
fn a_connection_closed_mid_line_is_a_truncated_error_at_every_cut() {
    let line = encode_line(&Message::Frame(FrameUpdate {
        frame: 9,
        units: vec![],
        score: Score::default(),
    }));
    let first = encode_line(&commands(1));
    for cut in 1..line.len() - 1 {
        let mut input = first.clone();
        input.extend(&line[..cut]);
        let got = read_all(&input, 1 << 20, 16);
        assert_eq!(got.len(), 2, "cut {cut}");
        assert_eq!(got[0], Ok(commands(1)));
        assert_eq!(
            got[1],
            Err(DecodeError::Truncated { line: 2, len: cut }),
            "cut {cut}"
        );
    }
}

#[test]
fn a_huge_line_is_skipped_to_its_newline_and_reported_with_its_size() {
    let max = 1 << 20;
    let mut input = Vec::new();
    // A 5 MiB "frame" (one string field): over the limit.
    input.extend(b"{\"type\":\"error\",\"message\":\"");
    input.extend(std::iter::repeat_n(b'x', 5 << 20));
    input.extend(b"\"}\n");
    let huge_len = input.len() - 1;
    input.extend(encode_line(&commands(2)));
    // Endless garbage without a newline at the end.
    input.extend(std::iter::repeat_n(b'y', 3 << 20));
    let got = read_all(&input, max, 64 * 1024);
    assert_eq!(
        got,
        vec![
            Err(DecodeError::TooLong {
                line: 1,
                len: huge_len,
                max
            }),
            Ok(commands(2)),
            Err(DecodeError::Truncated {
                line: 3,
                len: 3 << 20
            }),
        ]
    );
    assert!(
        got[0]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("maximum line length of 1048576 bytes")
    );
}

#[test]
fn the_writer_refuses_a_message_the_peer_would_skip() {
    let mut w = MessageWriter::with_max_line(Vec::new(), 96);
    w.write(&commands(1)).unwrap();
    let e = w.write(&Message::error("z".repeat(100))).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("`error` message is"), "{e}");
    assert_eq!(w.into_inner(), encode_line(&commands(1)));
}

#[test]
fn seeded_random_garbage_never_stops_the_reader() {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    for round in 0..200 {
        let mut input = Vec::new();
        let n = rng.random_range(0..2000);
        for _ in 0..n {
            // Bias towards JSON punctuation and newlines so lines are short and varied.
            let b = match rng.random_range(0..6) {
                0 => b'\n',
                1 => b"{}[]\":,"[rng.random_range(0..7)],
                2 => b"typehloframecomnd"[rng.random_range(0..17)],
                _ => rng.random::<u8>(),
            };
            input.push(b);
        }
        input.push(b'\n');
        input.extend(encode_line(&commands(round)));
        let got = read_all(&input, 256, 7);
        assert_eq!(got.last(), Some(&Ok(commands(round))), "round {round}");
        for g in &got {
            if let Err(e) = g {
                assert!(e.to_string().starts_with(&format!("line {}:", e.line())));
            }
        }
    }
}

proptest! {
    /// However the bytes are chunked by the transport, the same lines come out.
    #[test]
    fn chunking_does_not_change_what_is_read(
        data in proptest::collection::vec(prop_oneof![Just(b'\n'), Just(b'{'), Just(b'}'), any::<u8>()], 0..400),
        cap in 1usize..64,
    ) {
        prop_assert_eq!(read_all(&data, 32, cap), read_all(&data, 32, 4096));
    }
}

#[tokio::test]
async fn async_reader_and_writer_over_a_duplex_pipe() {
    let (client, server) = tokio::io::duplex(64);
    let writer = tokio::spawn(async move {
        let mut w = AsyncMessageWriter::new(client);
        w.write(&Message::Hello(Hello::new("async"))).await.unwrap();
        let mut raw = w.into_inner();
        use tokio::io::AsyncWriteExt;
        raw.write_all(b"{\"type\":\"hello\"}\n").await.unwrap();
        let mut w = AsyncMessageWriter::new(raw);
        for f in 0..50 {
            w.write(&commands(f)).await.unwrap();
        }
        let mut raw = w.into_inner();
        raw.write_all(b"{\"type\":").await.unwrap();
        // dropping `raw` closes the pipe mid-line
    });
    let mut r = AsyncMessageReader::with_max_line(tokio::io::BufReader::new(server), 1024);
    assert_eq!(
        r.read().await.unwrap(),
        Some(Ok(Message::Hello(Hello::new("async"))))
    );
    let e = r.read().await.unwrap().unwrap().unwrap_err();
    assert!(e.to_string().contains("missing field `protocol`"), "{e}");
    for f in 0..50 {
        assert_eq!(r.read().await.unwrap(), Some(Ok(commands(f))));
    }
    assert_eq!(
        r.read().await.unwrap(),
        Some(Err(DecodeError::Truncated { line: 53, len: 8 }))
    );
    assert_eq!(r.read().await.unwrap(), None);
    writer.await.unwrap();
}

/// A transport that fails every read.
struct Broken;
impl std::io::Read for Broken {
    fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
        Err(std::io::Error::new(
            std::io::ErrorKind::ConnectionReset,
            "reset",
        ))
    }
}

#[test]
fn a_failed_connection_ends_the_stream_instead_of_repeating_the_error() {
    let mut r = MessageReader::new(BufReader::new(Broken));
    assert_eq!(
        r.read().unwrap_err().kind(),
        std::io::ErrorKind::ConnectionReset
    );
    assert!(r.read().unwrap().is_none());
    assert_eq!(MessageReader::new(BufReader::new(Broken)).count(), 1);
}

#[tokio::test]
async fn async_handshakes_agree_and_refuse_another_version() {
    use qsrmicro::protocol::{PROTOCOL_VERSION, Start, bot_handshake, serve_handshake};
    let start = Start {
        protocol: PROTOCOL_VERSION,
        map: qsrmicro::game::MapInfo::open("m", 64, 64),
        players: vec![],
        self_player: 0,
        unit_types: vec![],
        frame_rate: 23.81,
        lockstep: true,
        deadline_ms: Some(40),
        seed: None,
    };
    let (a, b) = tokio::io::duplex(4096);
    let (ar, aw) = tokio::io::split(a);
    let (br, bw) = tokio::io::split(b);
    let s = start.clone();
    let server = tokio::spawn(async move {
        let mut r = AsyncMessageReader::new(tokio::io::BufReader::new(ar));
        let mut w = AsyncMessageWriter::new(aw);
        let hello = serve_handshake(&mut r, &mut w).await.unwrap();
        w.write(&Message::Start(s)).await.unwrap();
        hello
    });
    let mut r = AsyncMessageReader::new(tokio::io::BufReader::new(br));
    let mut w = AsyncMessageWriter::new(bw);
    let got = bot_handshake(&mut r, &mut w, "async-bot").await.unwrap();
    assert_eq!(got, start);
    assert_eq!(server.await.unwrap().name, "async-bot");

    // A bot of version 2 gets an error message naming both versions.
    let (a, b) = tokio::io::duplex(4096);
    let (ar, aw) = tokio::io::split(a);
    let server = tokio::spawn(async move {
        let mut r = AsyncMessageReader::new(tokio::io::BufReader::new(ar));
        let mut w = AsyncMessageWriter::new(aw);
        serve_handshake(&mut r, &mut w).await
    });
    let (br, bw) = tokio::io::split(b);
    let mut w = AsyncMessageWriter::new(bw);
    w.write(&Message::Hello(Hello {
        protocol: 3,
        name: "new".into(),
    }))
    .await
    .unwrap();
    let mut r = AsyncMessageReader::new(tokio::io::BufReader::new(br));
    let reply = r.read().await.unwrap().unwrap().unwrap();
    let Message::Error(e) = reply else {
        panic!("{reply:?}")
    };
    assert!(e.message.contains("bot speaks version 3"), "{}", e.message);
    assert!(server.await.unwrap().is_err());
}
