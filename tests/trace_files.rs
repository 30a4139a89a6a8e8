//! Trace files: round trip, torn tails keep whole episodes, bad lines name their line.

use qsrmicro::game::{Command, MapInfo, Observation, Order, Score, UnitState, UnitType};
use qsrmicro::trace::{
    EpisodeEnd, FrameRecord, TraceError, TraceHeader, TraceSource, TraceWriter, read_trace,
};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("qsrmicro-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn header() -> TraceHeader {
    TraceHeader::new(
        MapInfo::open("arena", 640, 480),
        "expert",
        0,
        7,
        TraceSource::Emulator,
    )
}

fn frame(episode: u32, f: u32) -> FrameRecord {
    let unit = UnitState {
        id: 1,
        unit_type: UnitType::TerranVulture,
        player: 0,
        x: 100 + f as i32,
        y: 200,
        vx: 1.5,
        vy: 0.0,
        angle: 0.0,
        hp: 80,
        shields: 0,
        cooldown: (f % 30) as i32,
        attacking: false,
        order: Order::Move,
        order_target: None,
        order_position: Some(qsrmicro::game::Position::new(300, 200)),
        visible: true,
    };
    FrameRecord {
        episode,
        obs: Observation {
            frame: f,
            player: 0,
            own: vec![unit],
            score: Score {
                kills: f / 10,
                losses: 0,
            },
            ..Default::default()
        },
        commands: vec![Command::Move {
            unit: 1,
            x: 300,
            y: 200,
        }],
    }
}

fn end(episode: u32, frames: u32) -> EpisodeEnd {
    EpisodeEnd {
        episode,
        seed: 100 + episode as u64,
        frames,
        score: vec![
            Score {
                kills: 3,
                losses: 1,
            },
            Score {
                kills: 1,
                losses: 3,
            },
        ],
        winner: Some(0),
        score_value: 3.0,
        disconnected: false,
    }
}

fn write(path: &std::path::Path, episodes: u32, frames: u32) {
    let mut w = TraceWriter::create(path, &header()).unwrap();
    for e in 0..episodes {
        let ep = w.start_episode(100 + e as u64).unwrap();
        assert_eq!(ep, e);
        for f in 0..frames {
            w.frame(&frame(e, f)).unwrap();
        }
        w.end_episode(&end(e, frames)).unwrap();
    }
}

#[test]
fn round_trip_plain_and_gzip() {
    for name in ["rt.jsonl", "rt.jsonl.gz"] {
        let p = tmp(name);
        write(&p, 3, 20);
        let t = read_trace(&p).unwrap();
        assert_eq!(t.header, header());
        assert_eq!(t.episodes.len(), 3, "{name}");
        assert!(t.dropped.is_none());
        for (e, ep) in t.episodes.iter().enumerate() {
            assert_eq!(ep.seed, 100 + e as u64);
            assert_eq!(ep.frames.len(), 20);
            assert_eq!(ep.frames[5], frame(e as u32, 5));
            assert_eq!(ep.end, end(e as u32, 20));
        }
    }
}

#[test]
fn torn_tail_keeps_whole_episodes_and_says_what_it_dropped() {
    for name in ["torn.jsonl", "torn.jsonl.gz"] {
        let p = tmp(name);
        write(&p, 3, 20);
        let full = std::fs::read(&p).unwrap();
        // Cut inside the third episode: two whole episodes remain.
        // (A gzip member cut only in its 8-byte trailer still holds every line whole.)
        let mut cuts = vec![full.len() - 30, full.len() - 60];
        if !name.ends_with(".gz") {
            // Cut exactly at a line end inside the last episode (no end record).
            let text = String::from_utf8(full.clone()).unwrap();
            let last_end = text.rfind("\"type\":\"frame\"").unwrap();
            cuts.push(text[..last_end].rfind('\n').unwrap() + 1);
        }
        for cut in cuts {
            std::fs::write(&p, &full[..cut]).unwrap();
            let t = read_trace(&p).unwrap_or_else(|e| panic!("{name} cut {cut}: {e}"));
            assert_eq!(t.episodes.len(), 2, "{name} cut at {cut}");
            let d = t.dropped.expect("reports the dropped episode");
            assert!(d.to_string().contains("dropped"), "{d}");
        }
    }
    // Only the final newline missing: the last record is whole and kept.
    let p = tmp("nl.jsonl");
    write(&p, 3, 20);
    let full = std::fs::read(&p).unwrap();
    std::fs::write(&p, &full[..full.len() - 1]).unwrap();
    let t = read_trace(&p).unwrap();
    assert_eq!(t.episodes.len(), 3);
    assert!(t.dropped.is_none());
}

#[test]
fn bad_line_in_the_middle_names_its_line() {
    let p = tmp("bad.jsonl");
    write(&p, 2, 3);
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"type\":\"frame\",\"episode\":0,\"obs\":{\"frame\":\"x\"}}";
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let e = read_trace(&p).unwrap_err();
    assert!(matches!(e, TraceError::Parse { line: 4, .. }), "{e}");
    assert!(e.to_string().contains("bad.jsonl:4"), "{e}");
}

#[test]
fn wrong_version_or_missing_header_is_an_error() {
    let p = tmp("ver.jsonl");
    write(&p, 1, 2);
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, text.replacen("\"version\":1", "\"version\":99", 1)).unwrap();
    let e = read_trace(&p).unwrap_err().to_string();
    assert!(e.contains("version 99"), "{e}");
    let body: String = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
    std::fs::write(&p, body).unwrap();
    let e = read_trace(&p).unwrap_err().to_string();
    assert!(e.contains("header"), "{e}");
}

#[test]
fn append_continues_numbering_and_rejects_another_agent() {
    for name in ["app.jsonl", "app.jsonl.gz"] {
        let p = tmp(name);
        write(&p, 2, 4);
        let mut w = TraceWriter::append(&p, &header()).unwrap();
        assert_eq!(w.next_episode(), 2);
        let frames: Vec<_> = (0..4).map(|f| frame(2, f)).collect();
        w.write_episode(102, &frames, &end(2, 4)).unwrap();
        drop(w);
        let t = read_trace(&p).unwrap();
        assert_eq!(t.episodes.len(), 3, "{name}");
        assert_eq!(t.episodes[2].episode, 2);
        let mut other = header();
        other.agent = "random".into();
        assert!(matches!(
            TraceWriter::append(&p, &other),
            Err(TraceError::Mismatch { .. })
        ));
    }
}

#[test]
fn append_after_a_crash_drops_the_torn_episode_first() {
    let p = tmp("crash.jsonl");
    write(&p, 2, 4);
    let full = std::fs::read(&p).unwrap();
    std::fs::write(&p, &full[..full.len() - 10]).unwrap();
    let mut w = TraceWriter::append(&p, &header()).unwrap();
    assert_eq!(w.next_episode(), 1);
    let frames: Vec<_> = (0..4).map(|f| frame(1, f)).collect();
    w.write_episode(101, &frames, &end(1, 4)).unwrap();
    drop(w);
    let t = read_trace(&p).unwrap();
    assert_eq!(t.episodes.len(), 2);
    assert!(t.dropped.is_none());
}
