//! The relay's frame loop end to end on real BWAPI data: a bot over loopback TCP gets
//! `start` and `frame` built from a recorded Benzene buffer, its commands reach the game
//! (a recording sink standing in for rsbwapi), refusals come back as `error`, and the
//! game's end as `end`.

use qsrmicro::game::Command;
use qsrmicro::protocol::{
    Commands, DEFAULT_MAX_LINE, GameResult, Hello, Message, MessageReader, MessageWriter,
};
use qsrmicro_bridge::commands::{CommandSink, Rejected};
use qsrmicro_bridge::game_data::GameDataBuffer;
use qsrmicro_bridge::relay::{RelayConfig, RelayCore};
use std::io::BufReader;
use std::net::TcpStream;
use std::path::Path;
use std::time::Duration;

#[derive(Default)]
struct Recorder(Vec<Command>);

impl CommandSink for Recorder {
    fn issue(&mut self, cmd: &Command) -> Result<(), Rejected> {
        self.0.push(*cmd);
        Ok(())
    }
}

/// The real Benzene frame-0 buffer and a relay on a free local port that waits for a bot.
fn benzene_relay() -> (GameDataBuffer, RelayCore) {
    let buf = GameDataBuffer::load_zlib(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/benzene_frame0_buffer.bin"),
    )
    .unwrap();
    let relay = RelayCore::new(RelayConfig {
        listen: "127.0.0.1:0".parse().unwrap(),
        wait_for_bot: true,
        save_map: None,
        map_frame_limit: 14_400,
        trace_dir: "unused".into(),
        trace_player: None,
        max_line: DEFAULT_MAX_LINE,
        hello_timeout: Duration::from_secs(10),
    })
    .unwrap();
    (buf, relay)
}

/// A bot's two ends of a connection to the relay at `addr`, its `hello` sent.
fn connect_bot(
    addr: std::net::SocketAddr,
) -> (
    MessageWriter<TcpStream>,
    MessageReader<BufReader<TcpStream>>,
) {
    let s = TcpStream::connect(addr).unwrap();
    let mut w = MessageWriter::new(s.try_clone().unwrap());
    let r = MessageReader::new(BufReader::new(s));
    w.write(&Message::Hello(Hello::new("e2e"))).unwrap();
    (w, r)
}

#[test]
fn a_bot_plays_a_real_frame_through_the_relay() {
    let (buf, mut relay) = benzene_relay();
    let addr = relay.local_addr();

    let bot = std::thread::spawn(move || {
        let (mut w, mut r) = connect_bot(addr);
        let Some(Ok(Message::Start(start))) = r.read().unwrap() else {
            panic!("no start")
        };
        let Some(Ok(Message::Frame(frame))) = r.read().unwrap() else {
            panic!("no frame")
        };
        let mine: Vec<u32> = frame
            .units
            .iter()
            .filter(|u| u.player == start.self_player)
            .map(|u| u.id)
            .collect();
        w.write(&Message::Commands(Commands {
            frame: frame.frame,
            commands: vec![
                Command::Move {
                    unit: mine[0],
                    x: 500,
                    y: 3000,
                },
                Command::Stop { unit: mine[1] },
                Command::Attack {
                    unit: mine[2],
                    target: mine[3],
                },
                Command::Stop { unit: 4242 },
            ],
        }))
        .unwrap();
        // Everything after: errors for refused commands, more frames, then `end`.
        let mut errors = Vec::new();
        loop {
            match r.read().unwrap() {
                Some(Ok(Message::Error(e))) => errors.push(e.message),
                Some(Ok(Message::Frame(_))) => {}
                Some(Ok(Message::End(end))) => return (start, mine, errors, end),
                other => panic!("unexpected {other:?}"),
            }
        }
    });

    let start = relay.begin(&buf);
    assert_eq!(start.map.name, "Benzene1.1");
    let mut sink = Recorder::default();
    for _ in 0..500 {
        relay.step(&buf, &mut sink);
        if !sink.0.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    relay.unit_destroyed(0, false); // an enemy unit died
    relay.unit_destroyed(2, true); // a mineral field: not counted
    relay.finish(true, 7);
    let (bot_start, mine, errors, end) = bot.join().unwrap();

    assert_eq!(bot_start, start);
    assert_eq!(mine.len(), 4);
    assert_eq!(
        sink.0,
        vec![
            Command::Move {
                unit: mine[0],
                x: 500,
                y: 3000
            },
            Command::Stop { unit: mine[1] },
            Command::Attack {
                unit: mine[2],
                target: mine[3]
            },
        ],
        "the valid commands reach the game in order"
    );
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("unit 4242: no such unit"), "{errors:?}");
    assert_eq!(end.result, GameResult::Win);
    assert_eq!((end.score.kills, end.score.losses, end.frames), (1, 0, 7));
    assert_eq!(relay.stats.commands_applied, 3);
    assert_eq!(relay.stats.commands_rejected, 1);
    assert_eq!(
        relay.stats.skipped_unit_types.get("Terran_Command_Center"),
        Some(&1)
    );
}

#[test]
fn when_the_games_pipe_closes_the_bot_gets_end_unfinished() {
    use qsrmicro_bridge::relay::{Step, guard};
    // rsbwapi's panic on a closed pipe is caught and told apart from other panics.
    assert!(matches!(guard(|| {}), Step::Ok));
    assert!(matches!(
        guard(|| panic!("Pipe closed while reading: {}", "broken pipe")),
        Step::PipeClosed
    ));
    assert!(matches!(
        guard(|| std::panic::panic_any("Pipe closed while writing")),
        Step::PipeClosed
    ));
    assert!(matches!(
        guard(|| panic!("index out of bounds")),
        Step::Panicked(_)
    ));

    // What the relay does then: `end` with no winner to the bot, which can tell.
    let (buf, mut relay) = benzene_relay();
    let addr = relay.local_addr();
    let bot = std::thread::spawn(move || {
        let (_w, mut r) = connect_bot(addr);
        loop {
            match r.read().unwrap() {
                Some(Ok(Message::End(end))) => return end,
                Some(Ok(_)) => {}
                other => panic!("unexpected {other:?}"),
            }
        }
    });
    relay.begin(&buf);
    relay.step(&buf, &mut Recorder::default());
    relay.unit_destroyed(0, false);
    relay.finish_with(GameResult::Unfinished, 3);
    let end = bot.join().unwrap();
    assert_eq!(end.result, GameResult::Unfinished);
    assert_eq!((end.score.kills, end.frames), (1, 3));
}
