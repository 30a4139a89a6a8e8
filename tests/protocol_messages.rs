//! The wire protocol's messages: round trips, version checks, and bad messages that must
//! come back as typed errors naming the line and the field.

use qsrmicro::game::{
    Command, MapInfo, Order, Position, Rect, Region, Score, UnitState, UnitType, WalkGrid,
};
use qsrmicro::protocol::{
    Commands, DecodeError, End, FrameUpdate, GameResult, HandshakeError, Hello, Message,
    PROTOCOL_VERSION, PlayerInfo, Start, accept_hello, accept_start, decode_line, encode_line,
};

fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    UnitState {
        id,
        unit_type: t,
        player,
        x,
        y,
        vx: 1.5,
        vy: -0.25,
        angle: 0.5,
        hp: t.data().hp,
        shields: t.data().shields,
        cooldown: 3,
        attacking: false,
        order: Order::AttackUnit,
        order_target: Some(9),
        order_position: Some(Position::new(10, 20)),
        visible: true,
    }
}

fn start() -> Start {
    let mut map = MapInfo::open("corridor", 64, 32);
    map.walk = WalkGrid::from_rows(&[
        "........".to_string(),
        "..##....".to_string(),
        "........".to_string(),
        "#......#".to_string(),
    ])
    .unwrap();
    map.regions.push(Region {
        name: "goal".into(),
        rect: Rect::new(40, 0, 63, 31),
    });
    Start {
        protocol: PROTOCOL_VERSION,
        map,
        players: vec![
            PlayerInfo {
                id: 0,
                name: "bot".into(),
                race: Some(qsrmicro::game::Race::Protoss),
            },
            PlayerInfo {
                id: 1,
                name: "enemy".into(),
                race: None,
            },
        ],
        self_player: 0,
        unit_types: Start::unit_types_of([
            UnitType::ZergHydralisk,
            UnitType::ProtossDragoon,
            UnitType::ZergHydralisk,
        ]),
        frame_rate: 23.81,
        lockstep: true,
        deadline_ms: Some(40),
        seed: None,
    }
}

fn all_messages() -> Vec<Message> {
    vec![
        Message::Hello(Hello::new("test-bot")),
        Message::Start(start()),
        Message::Frame(FrameUpdate {
            frame: 17,
            units: vec![
                unit(1, UnitType::ProtossDragoon, 0, 100, 200),
                unit(9, UnitType::ZergHydralisk, 1, 300, 210),
            ],
            score: Score {
                kills: 2,
                losses: 1,
            },
        }),
        Message::Commands(Commands {
            frame: 17,
            commands: vec![
                Command::Move {
                    unit: 1,
                    x: 50,
                    y: 60,
                },
                Command::Attack { unit: 1, target: 9 },
                Command::Stop { unit: 1 },
                Command::AttackMove {
                    unit: 1,
                    x: -4,
                    y: 0,
                },
                Command::Hold { unit: 2 },
                Command::Patrol {
                    unit: 3,
                    x: 120,
                    y: 40,
                },
            ],
        }),
        Message::End(End {
            result: GameResult::Win,
            score: Score {
                kills: 3,
                losses: 0,
            },
            frames: 1234,
        }),
        Message::error("line 3: something"),
    ]
}

#[test]
fn every_message_round_trips_as_one_tagged_line() {
    for (i, m) in all_messages().into_iter().enumerate() {
        let line = encode_line(&m);
        assert_eq!(line.iter().filter(|&&b| b == b'\n').count(), 1);
        assert_eq!(*line.last().unwrap(), b'\n');
        let text = std::str::from_utf8(&line).unwrap();
        assert!(
            text.starts_with(&format!("{{\"type\":\"{}\"", m.kind())),
            "{text}"
        );
        let back = decode_line(i as u64 + 1, &line[..line.len() - 1]).unwrap();
        assert_eq!(back, m);
    }
}

#[test]
fn start_lists_present_unit_types_once_with_their_figures() {
    let s = start();
    let names: Vec<_> = s.unit_types.iter().map(|u| u.unit_type).collect();
    assert_eq!(
        names,
        vec![UnitType::ZergHydralisk, UnitType::ProtossDragoon]
    );
    let dragoon = &s.unit_types[1];
    assert_eq!((dragoon.hp, dragoon.shields, dragoon.armor), (100, 80, 1));
    assert_eq!(dragoon.weapon.as_ref().unwrap().max_range, 128);
    assert!(
        (dragoon.top_speed - 5.25).abs() < 1e-9,
        "42 px per 8-frame walk loop"
    );
    // The walk grid travels as readable rows.
    let text = String::from_utf8(encode_line(&Message::Start(s))).unwrap();
    assert!(text.contains(r#""rows":["........","..##....""#), "{text}");
}

#[test]
fn wrong_protocol_versions_are_refused_both_ways_with_both_numbers() {
    let hello = Message::Hello(Hello {
        protocol: PROTOCOL_VERSION + 1,
        name: "future-bot".into(),
    });
    let e = accept_hello(Some(Ok(hello))).unwrap_err();
    assert!(matches!(e, HandshakeError::Version(_)));
    let text = e.to_string();
    assert!(text.contains("bot speaks version 3"), "{text}");
    assert!(text.contains("this side speaks version 2"), "{text}");
    // What goes back to the peer is an `error` message with the same text.
    assert_eq!(e.to_message(), Message::error(text));

    let mut s = start();
    s.protocol = 0;
    let e = accept_start(Some(Ok(Message::Start(s)))).unwrap_err();
    assert!(e.to_string().contains("server speaks version 0"), "{e}");

    assert!(accept_hello(Some(Ok(Message::Hello(Hello::new("ok"))))).is_ok());
    assert!(accept_start(Some(Ok(Message::Start(start())))).is_ok());
}

#[test]
fn handshake_refuses_other_first_messages_and_a_closed_connection() {
    let e = accept_hello(Some(Ok(Message::Commands(Commands {
        frame: 0,
        commands: vec![],
    }))))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "handshake: expected a `hello` message first, got `commands`"
    );
    assert!(matches!(
        accept_hello(None),
        Err(HandshakeError::Closed { expected: "hello" })
    ));
    let e = accept_start(Some(Ok(Message::error("map not found")))).unwrap_err();
    assert!(e.to_string().contains("map not found"));
    let bad = decode_line(1, b"hello").unwrap_err();
    assert!(matches!(
        accept_hello(Some(Err(bad))),
        Err(HandshakeError::Decode(DecodeError::Malformed { .. }))
    ));
}

#[test]
fn unknown_unit_type_names_the_unit_and_the_type() {
    let frame = r#"{"type":"frame","frame":3,"score":{"kills":0,"losses":0},"units":[
        {"id":1,"type":"Protoss_Dragoon","player":0,"x":1,"y":2,"hp":100},
        {"id":2,"type":"Zerg_Queen","player":1,"x":1,"y":2,"hp":120}]}"#
        .replace('\n', "");
    let e = decode_line(5, frame.as_bytes()).unwrap_err();
    match &e {
        DecodeError::BadField {
            line, kind, path, ..
        } => {
            assert_eq!(
                (*line, kind.as_str(), path.as_str()),
                (5, "frame", "units[1].type")
            );
        }
        other => panic!("expected BadField, got {other:?}"),
    }
    let text = e.to_string();
    assert!(text.contains("Zerg_Queen"), "{text}");
    assert!(
        text.contains("Protoss_Dragoon"),
        "known types listed: {text}"
    );

    let start = r#"{"type":"start","protocol":1,"map":{"name":"m","width":8,"height":8,"walk":{"width":1,"height":1,"rows":["."]}},"players":[],"self_player":0,"frame_rate":23.81,"unit_types":[{"type":"Terran_Battlecruiser"}]}"#;
    let e = decode_line(1, start.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("unit_types[0].type"), "{e}");
    assert!(e.to_string().contains("Terran_Battlecruiser"), "{e}");
}

#[test]
fn missing_and_mistyped_fields_are_named_with_their_path() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{"type":"commands","commands":[]}"#,
            ".",
            "missing field `frame`",
        ),
        (
            r#"{"type":"commands","frame":1,"commands":[{"type":"move","unit":1,"x":5}]}"#,
            "commands[0]",
            "missing field `y`",
        ),
        (
            r#"{"type":"commands","frame":1,"commands":[{"type":"teleport","unit":1}]}"#,
            "commands[0].type",
            "teleport",
        ),
        (
            r#"{"type":"commands","frame":-1,"commands":[]}"#,
            "frame",
            "-1",
        ),
        (
            r#"{"type":"end","result":"victory","score":{"kills":1,"losses":0},"frames":9}"#,
            "result",
            "victory",
        ),
        (
            r#"{"type":"start","protocol":1,"map":{"name":"m","width":8,"height":8,"walk":{"width":2,"height":1,"rows":["."]}},"players":[],"self_player":0,"unit_types":[],"frame_rate":24}"#,
            "map.walk",
            "declares 2×1",
        ),
        (
            r#"{"type":"hello","protocol":"1","name":"x"}"#,
            "protocol",
            "expected u32",
        ),
    ];
    for (line, path, reason) in cases {
        let e = decode_line(1, line.as_bytes()).unwrap_err();
        let DecodeError::BadField {
            path: p, reason: r, ..
        } = &e
        else {
            panic!("{line}: expected BadField, got {e:?}");
        };
        assert_eq!(p, path, "{line}: {e}");
        assert!(r.contains(reason), "{line}: {e}");
    }
}

#[test]
fn extra_fields_are_ignored_for_forward_compatibility() {
    let m = decode_line(
        1,
        br#"{"type":"hello","protocol":2,"name":"x","colour":"red"}"#,
    )
    .unwrap();
    assert_eq!(m, Message::Hello(Hello::new("x")));
}

#[test]
fn hold_and_patrol_are_commands_by_their_bridge_protocol_names() {
    // bridge/PROTOCOL.md, version 2: `hold {unit}` and `patrol {unit, x, y}`.
    let line = br#"{"type":"commands","frame":3,"commands":[{"type":"hold","unit":2},{"type":"patrol","unit":3,"x":120,"y":40}]}"#;
    let m = decode_line(1, line).unwrap();
    let Message::Commands(c) = m else {
        panic!("{m:?}")
    };
    assert_eq!(
        c.commands,
        vec![
            Command::Hold { unit: 2 },
            Command::Patrol {
                unit: 3,
                x: 120,
                y: 40
            }
        ]
    );
}
