//! The relay's bot connection over real loopback TCP: handshake, version refusal, frames
//! that never wait for a slow bot, and commands that arrive late.

use qsrmicro::game::{Command, MapInfo, Score, UnitState, UnitType};
use qsrmicro::protocol::{
    Commands, DEFAULT_MAX_LINE, FrameUpdate, Hello, Message, MessageReader, MessageWriter,
    PROTOCOL_VERSION, Start,
};
use qsrmicro_bridge::link::{BotLink, LinkError};
use qsrmicro_bridge::relay::gather;
use std::io::{BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::time::Duration;

fn start() -> Start {
    Start {
        protocol: PROTOCOL_VERSION,
        map: MapInfo::open("test", 256, 256),
        players: vec![],
        self_player: 0,
        unit_types: Start::unit_types_of([UnitType::TerranVulture]),
        frame_rate: 23.81,
        lockstep: false,
        deadline_ms: None,
        seed: None,
    }
}

fn frame(n: u32, units: usize) -> Message {
    let u = UnitState {
        id: 1,
        unit_type: UnitType::TerranVulture,
        player: 0,
        x: 10,
        y: 10,
        vx: 0.0,
        vy: 0.0,
        angle: 0.0,
        hp: 80,
        shields: 0,
        cooldown: 0,
        attacking: false,
        order: Default::default(),
        order_target: None,
        order_position: None,
        visible: true,
    };
    Message::Frame(FrameUpdate {
        frame: n,
        units: vec![u; units],
        score: Score::default(),
    })
}

/// A relay-side link and the bot's socket, after a handshake with `hello`.
fn connect(hello: Hello) -> (Result<BotLink, LinkError>, TcpStream) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let bot = std::thread::spawn(move || {
        let s = TcpStream::connect(addr).unwrap();
        MessageWriter::new(s.try_clone().unwrap())
            .write(&Message::Hello(hello))
            .unwrap();
        s
    });
    let (stream, _) = listener.accept().unwrap();
    let link = BotLink::handshake(stream, &start(), Duration::from_secs(10), DEFAULT_MAX_LINE);
    (link, bot.join().unwrap())
}

#[test]
fn handshake_then_frames_out_and_commands_in() {
    let (link, bot) = connect(Hello::new("tester"));
    let link = link.unwrap();
    assert_eq!(link.hello.name, "tester");
    let mut from_relay = MessageReader::new(BufReader::new(bot.try_clone().unwrap()));
    assert_eq!(
        from_relay.read().unwrap(),
        Some(Ok(Message::Start(start())))
    );
    assert!(link.send_frame(frame(1, 1)));
    assert_eq!(from_relay.read().unwrap(), Some(Ok(frame(1, 1))));

    let mut to_relay = MessageWriter::new(bot.try_clone().unwrap());
    let cmds = Commands {
        frame: 1,
        commands: vec![Command::Move {
            unit: 1,
            x: 5,
            y: 6,
        }],
    };
    to_relay.write(&Message::Commands(cmds.clone())).unwrap();
    // A bad line in between is answered with an error and does not end the session.
    (&bot).write_all(b"{\"type\":\"commands\"}\n").unwrap();
    let late = Commands {
        frame: 2,
        commands: vec![Command::Stop { unit: 1 }],
    };
    to_relay.write(&Message::Commands(late.clone())).unwrap();
    let err = from_relay.read().unwrap().unwrap().unwrap();
    let Message::Error(e) = err else {
        panic!("{err:?}")
    };
    assert!(e.message.contains("missing field `frame`"), "{}", e.message);
    // Both batches wait in the inbox until the game's next frame takes them.
    let mut got = Vec::new();
    for _ in 0..500 {
        got.extend(link.take_commands());
        if got.len() == 2 {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(got, vec![cmds, late]);
    assert_eq!(link.bad_lines(), 1);
    assert!(link.is_alive());
    drop(to_relay);
    bot.shutdown(std::net::Shutdown::Both).unwrap();
    for _ in 0..500 {
        if !link.is_alive() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(!link.is_alive(), "a disconnect is noticed");
}

#[test]
fn a_bot_of_another_protocol_version_is_refused_with_an_error_message() {
    let (link, bot) = connect(Hello {
        protocol: PROTOCOL_VERSION + 1,
        name: "future".into(),
    });
    let e = link.err().expect("refused");
    assert!(e.to_string().contains("version mismatch"), "{e}");
    let mut from_relay = MessageReader::new(BufReader::new(bot));
    let Some(Ok(Message::Error(m))) = from_relay.read().unwrap() else {
        panic!("expected an error message")
    };
    assert!(m.message.contains("bot speaks version 3"), "{}", m.message);
    assert_eq!(from_relay.read().unwrap(), None, "then the relay closes");
}

#[test]
fn a_bot_that_reads_nothing_never_blocks_the_game() {
    let (link, _bot) = connect(Hello::new("asleep"));
    let link = link.unwrap();
    // ~40 kB per frame, 2000 frames = 80 MB: far beyond any socket buffer. Every call
    // returns at once; frames the bot did not take are replaced by newer ones.
    let mut replaced = 0;
    for n in 0..2000 {
        if !link.send_frame(frame(n, 200)) {
            replaced += 1;
        }
    }
    assert!(replaced > 0);
    assert_eq!(link.dropped_frames(), replaced);
    assert!(link.is_alive());
}

#[test]
fn late_commands_apply_on_the_frame_they_arrive_and_are_counted() {
    let batch = |frame, unit| Commands {
        frame,
        commands: vec![Command::Stop { unit }],
    };
    let (cmds, late) = gather(vec![batch(7, 1), batch(9, 2), batch(10, 3)], 10);
    assert_eq!(
        cmds,
        vec![
            Command::Stop { unit: 1 },
            Command::Stop { unit: 2 },
            Command::Stop { unit: 3 }
        ]
    );
    assert_eq!(
        late, 1,
        "frame 7 answered on frame 10 is late; 9 is the usual one-frame lag"
    );
}
