//! The relay's conversion on real BWAPI 4.4 game data: frame-0 buffers of tournament maps
//! recorded by rsbwapi (see tests/data/README.md).

use qsrmicro::game::UnitType;
use qsrmicro::protocol::{DEFAULT_MAX_LINE, Message, decode_line, encode_line};
use qsrmicro_bridge::commands::{Rejected, check};
use qsrmicro_bridge::convert::{convert_units, frame_message, map_info, start_message, unit_state};
use qsrmicro_bridge::game_data::{GameDataBuffer, LoadError};
use qsrmicro_bridge::map_file::{read_map, write_map};
use qsrmicro_bridge::source::GameSource;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Case {
    file: &'static str,
    name: &'static str,
    tiles: (u32, u32),
    starts: usize,
}

const CASES: &[Case] = &[
    Case {
        file: "benzene",
        name: "Benzene1.1",
        tiles: (128, 112),
        starts: 2,
    },
    Case {
        file: "heartbreak_ridge",
        name: "(2)Heartbreak Ridge",
        tiles: (128, 96),
        starts: 2,
    },
    Case {
        file: "circuit_breaker",
        name: "Circuit Breakers 1.0",
        tiles: (128, 128),
        starts: 4,
    },
];

fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/{file}_frame0_buffer.bin"))
}

/// The three buffers, inflated once (33 MB each).
fn buffers() -> &'static Vec<GameDataBuffer> {
    static B: OnceLock<Vec<GameDataBuffer>> = OnceLock::new();
    B.get_or_init(|| {
        CASES
            .iter()
            .map(|c| GameDataBuffer::load_zlib(&data(c.file)).unwrap())
            .collect()
    })
}

#[test]
fn real_maps_have_their_sizes_and_a_plausible_walk_grid() {
    for (c, b) in CASES.iter().zip(buffers()) {
        assert_eq!(b.map_size_tiles(), c.tiles, "{}", c.file);
        let m = map_info(b);
        assert_eq!(m.name, c.name, "{}", c.file);
        assert_eq!((m.width, m.height), (c.tiles.0 * 32, c.tiles.1 * 32));
        assert_eq!(
            (m.walk.width, m.walk.height),
            (c.tiles.0 * 4, c.tiles.1 * 4)
        );
        let cells = (m.walk.width * m.walk.height) as usize;
        let walkable = m
            .walk
            .to_rows()
            .iter()
            .map(|r| r.bytes().filter(|&b| b == b'.').count())
            .sum::<usize>();
        let frac = walkable as f64 / cells as f64;
        assert!(
            (0.6..0.9).contains(&frac),
            "{}: walkable fraction {frac}",
            c.file
        );
        // The grid is BWAPI's, tile by tile ([x][y] in BWAPI, row-major here).
        for (wx, wy) in [
            (0, 0),
            (100, 37),
            (m.walk.width - 1, m.walk.height - 1),
            (250, 200),
        ] {
            assert_eq!(m.walk.walkable(wx as i32, wy as i32), b.is_walkable(wx, wy));
        }
        // Start locations and accessible BWAPI regions become named regions.
        let starts = m
            .regions
            .iter()
            .filter(|r| r.name.starts_with("start_"))
            .count();
        assert_eq!(starts, c.starts, "{}", c.file);
        let regions = m
            .regions
            .iter()
            .filter(|r| r.name.starts_with("bwapi_region_"))
            .count();
        assert!(
            regions > 100 && regions < b.regions().len(),
            "{}: {regions}",
            c.file
        );
        for r in &m.regions {
            assert!(
                r.rect.right < m.width as i32 && r.rect.bottom < m.height as i32,
                "{r:?}"
            );
        }
    }
}

#[test]
fn starting_units_convert_with_known_types_and_the_rest_is_counted() {
    for (c, b) in CASES.iter().zip(buffers()) {
        let me = b.self_player().expect("a game buffer, not a replay") as u8;
        let conv = convert_units(b);
        // Frame 0 of a Terran game: four SCVs; the Command Center is not a qsrmicro type,
        // and the enemy base is under fog (BWAPI does not give it to the client).
        assert_eq!(conv.units.len(), 4, "{}", c.file);
        assert_eq!(
            conv.skipped.get("Terran_Command_Center"),
            Some(&1),
            "{}",
            c.file
        );
        assert!(
            conv.neutral > 100,
            "{}: minerals and geysers {}",
            c.file,
            conv.neutral
        );
        let m = map_info(b);
        let home = m
            .regions
            .iter()
            .filter(|r| r.name.starts_with("start_"))
            .min_by_key(|r| {
                let (x, y) = r.rect.centre();
                (x - conv.units[0].x).abs() + (y - conv.units[0].y).abs()
            })
            .unwrap();
        for u in &conv.units {
            assert_eq!((u.unit_type, u.player, u.hp), (UnitType::TerranScv, me, 60));
            assert!(
                m.walk.walkable_px(u.x, u.y),
                "{}: SCV on blocked ground {u:?}",
                c.file
            );
            let (hx, hy) = home.rect.centre();
            assert!(
                (u.x - hx).abs() < 160 && (u.y - hy).abs() < 160,
                "{}: {u:?} far from {home:?}",
                c.file
            );
            assert!((0.0..7.0).contains(&u.angle));
        }
    }
}

#[test]
fn start_and_frame_messages_from_real_data_cross_the_wire() {
    for (c, b) in CASES.iter().zip(buffers()) {
        let conv = convert_units(b);
        let me = b.self_player().unwrap() as u8;
        let start = start_message(b, &conv, me);
        assert_eq!(start.players.len(), 2, "{}", c.file);
        assert_eq!(start.unit_types.len(), 1);
        assert_eq!(start.unit_types[0].unit_type, UnitType::TerranScv);
        let line = encode_line(&Message::Start(start.clone()));
        assert!(
            line.len() < DEFAULT_MAX_LINE,
            "{}: start is {} bytes",
            c.file,
            line.len()
        );
        assert_eq!(
            decode_line(1, &line[..line.len() - 1]).unwrap(),
            Message::Start(start)
        );
        let frame = frame_message(b, &conv, Default::default());
        assert_eq!(frame.frame, 0);
        let line = encode_line(&Message::Frame(frame.clone()));
        assert_eq!(
            decode_line(2, &line[..line.len() - 1]).unwrap(),
            Message::Frame(frame)
        );
    }
}

#[test]
fn save_map_writes_an_emulator_map_with_the_real_walkability_regions_and_units() {
    let b = &buffers()[0];
    let dir = std::env::temp_dir().join(format!("qsrmicro-bridge-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("benzene.json");
    let me = b.self_player().unwrap();
    let written = write_map(b, me, 500, &path).unwrap();
    // The emulator loads it as it loads maps/*.json.
    let s = read_map(&path).unwrap();
    assert_eq!(s.map().walk, map_info(b).walk);
    assert_eq!((s.map().width, s.map().height), (4096, 3584));
    assert_eq!(s.file().players[0].units.len(), 4, "the four SCVs");
    assert!(
        s.file().players[1].units.is_empty(),
        "the enemy is under fog"
    );
    assert_eq!(s.file().end.frame_limit, 500);
    // Goals: player 1 heads for player 0's start location.
    let home = s.map().region("p1_goal").unwrap().rect;
    let (hx, hy) = home.centre();
    let u = &s.file().players[0].units[0];
    assert!((u.x.unwrap() - hx).abs() < 160 && (u.y.unwrap() - hy).abs() < 160);
    assert!(s.map().region("p0_goal").is_some());
    assert_eq!(written.skipped.get("Terran_Command_Center"), Some(&1));
    assert!(
        s.file().description.contains("(2)Benzene.scx")
            && s.file().description.contains("1 Terran_Command_Center"),
        "{}",
        s.file().description
    );
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"walk_rows\""),
        "walk rows are readable text"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn commands_are_checked_against_the_real_frame() {
    let b = &buffers()[0];
    let conv = convert_units(b);
    let me = b.self_player().unwrap() as u8;
    let scv = conv.units[0].id;
    let px = b.map_size_px();
    use qsrmicro::game::Command;
    assert_eq!(
        check(
            &Command::Move {
                unit: scv,
                x: 100,
                y: 100
            },
            &conv.units,
            me,
            px
        ),
        Ok(())
    );
    assert_eq!(
        check(
            &Command::Move {
                unit: scv,
                x: 4096,
                y: 10
            },
            &conv.units,
            me,
            px
        ),
        Err(Rejected::OffMap {
            unit: scv,
            x: 4096,
            y: 10,
            w: 4096,
            h: 3584
        })
    );
    assert_eq!(
        check(&Command::Stop { unit: 9999 }, &conv.units, me, px),
        Err(Rejected::NoSuchUnit(9999))
    );
    assert!(matches!(
        check(&Command::Stop { unit: scv }, &conv.units, 1 - me, px),
        Err(Rejected::NotOwn { .. })
    ));
    assert_eq!(
        check(
            &Command::Attack {
                unit: scv,
                target: 0
            },
            &conv.units,
            me,
            px
        ),
        Err(Rejected::NoSuchTarget {
            unit: scv,
            target: 0
        })
    );
}

#[test]
fn corrupt_files_are_clear_errors() {
    use flate2::{Compression, write::ZlibEncoder};
    use std::io::Write;
    let dir = std::env::temp_dir().join(format!("qsrmicro-bridge-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Not zlib at all.
    let p = dir.join("garbage.bin");
    std::fs::write(&p, b"this is not a zlib stream").unwrap();
    let e = GameDataBuffer::load_zlib(&p).err().unwrap();
    assert!(matches!(e, LoadError::Io { .. }), "{e}");
    assert!(e.to_string().contains("garbage.bin"), "{e}");
    // zlib, but far too small.
    let mut z = ZlibEncoder::new(Vec::new(), Compression::fast());
    z.write_all(&[0u8; 1000]).unwrap();
    let p = dir.join("small.bin");
    std::fs::write(&p, z.finish().unwrap()).unwrap();
    let e = GameDataBuffer::load_zlib(&p).err().unwrap();
    assert!(e.to_string().contains("inflates to 1000 bytes"), "{e}");
    // Right size, but zero map width: not a game.
    let mut z = ZlibEncoder::new(Vec::new(), Compression::fast());
    z.write_all(&vec![0u8; qsrmicro_bridge::game_data::GAME_DATA_SIZE])
        .unwrap();
    let p = dir.join("zeros.bin");
    std::fs::write(&p, z.finish().unwrap()).unwrap();
    let e = GameDataBuffer::load_zlib(&p).err().unwrap();
    assert!(e.to_string().contains("`mapWidth` is 0"), "{e}");
    // A real buffer cut short.
    let real = std::fs::read(data("benzene")).unwrap();
    let p = dir.join("cut.bin");
    std::fs::write(&p, &real[..real.len() / 2]).unwrap();
    assert!(GameDataBuffer::load_zlib(&p).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unknown_bwapi_types_are_named_not_fatal() {
    let b = &buffers()[0];
    let mut u = b.units().into_iter().find(|u| u.bwapi_type == 7).unwrap();
    u.bwapi_type = 9999;
    assert_eq!(unit_state(&u).unwrap_err(), "#9999");
    u.bwapi_type = 176; // a mineral field
    assert_eq!(unit_state(&u).unwrap_err(), "Resource_Mineral_Field");
}
