//! DAgger traces: the learner's observations with the expert's commands as labels. A small
//! synthetic trace shows which label each frame gets, and that the header switches the
//! label source (the same frames read as an ordinary trace are labelled by next orders).

use qsrmicro::game::{Command, MapInfo, Observation, Order, Position, Score, UnitState, UnitType};
use qsrmicro::learn::lbo::labels::{LABEL_MOVE_MEMORY, LABELS_COMMANDS};
use qsrmicro::learn::lbo::{ActionKind, ActionSpec, Observed, RawAction};
use qsrmicro::trace::{EpisodeEnd, FrameRecord, TraceHeader, TraceSource, TraceWriter};
use std::path::PathBuf;
use std::sync::Arc;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("qsrmicro-dagger-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Our Dragoon (id 1) at (200 + frame, 200) with the given order; a Hydralisk (id 9) at
/// (200, 300).
fn frame(map: &Arc<MapInfo>, f: u32, order: Order, commands: Vec<Command>) -> FrameRecord {
    let mut me = UnitState::new(1, UnitType::ProtossDragoon, 0, 200 + f as i32, 200);
    me.order = order;
    match order {
        Order::Move => me.order_position = Some(Position::new(500, 200)), // the learner's point
        Order::AttackUnit => me.order_target = Some(9),
        _ => {}
    }
    let hydra = UnitState::new(9, UnitType::ZergHydralisk, 1, 200, 300);
    FrameRecord {
        episode: 0,
        obs: Observation {
            frame: f,
            player: 0,
            map: map.clone(),
            own: vec![me],
            enemies: vec![hydra],
            score: Score::default(),
        },
        commands,
    }
}

fn write(
    path: &std::path::Path,
    labels_from_commands: bool,
    frames: &[FrameRecord],
    map: &MapInfo,
) {
    let mut h = TraceHeader::new(map.clone(), "learned:m.json", 0, 1, TraceSource::Emulator);
    if labels_from_commands {
        h.labels = Some(LABELS_COMMANDS.into());
        h.labeller = Some("expert".into());
    }
    let mut w = TraceWriter::create(path, &h).unwrap();
    let end = EpisodeEnd {
        episode: 0,
        seed: 5,
        frames: frames.len() as u32,
        score: vec![Score::default(); 2],
        winner: None,
        score_value: 0.0,
        disconnected: false,
    };
    w.write_episode(5, frames, &end).unwrap();
}

#[test]
fn dagger_labels_are_the_experts_commands_else_the_current_order() {
    let m = MapInfo::open("arena", 1024, 1024);
    let map = Arc::new(m.clone());
    let up = Command::Move {
        unit: 1,
        x: 200,
        y: 50,
    };
    let frames = vec![
        // 0: the expert would move north; the learner is walking east.
        frame(&map, 0, Order::Move, vec![up]),
        // 1: no expert command, the unit still walks (to the learner's point): the label
        // is the expert's own move, still under way.
        frame(&map, 1, Order::Move, vec![]),
        // 2: the expert would attack the Hydralisk.
        frame(
            &map,
            2,
            Order::Move,
            vec![Command::Attack { unit: 1, target: 9 }],
        ),
        // 3: no command, the unit attacks: the label is its current order.
        frame(&map, 3, Order::AttackUnit, vec![]),
        // 4: no command, idle.
        frame(&map, 4, Order::Idle, vec![]),
        // 5: no command, the unit walks to the learner's point, long after any expert
        // move: the label is the current order.
        frame(&map, 5 + LABEL_MOVE_MEMORY, Order::Move, vec![]),
    ];
    let dagger = tmp("dagger.trace.gz");
    write(&dagger, true, &frames, &m);
    let o = Observed::from_traces(&[&dagger]).unwrap();
    let got: Vec<Option<RawAction>> = o.samples.iter().map(|s| s.action).collect();
    assert_eq!(got.len(), 6);
    let kinds: Vec<ActionKind> = got.iter().map(|a| a.unwrap().kind).collect();
    use ActionKind::*;
    assert_eq!(kinds, vec![Move, Move, Attack, Attack, Idle, Move]);
    let a0 = got[0].unwrap();
    assert_eq!((a0.dx, a0.dy), (0, -150));
    let a1 = got[1].unwrap();
    assert_eq!(
        (a1.dx, a1.dy),
        (-1, -150),
        "the expert's point, from where the unit is"
    );
    let a2 = got[2].unwrap();
    assert_eq!((a2.dx, a2.dy), (-2, 100));
    let a5 = got[5].unwrap();
    assert_eq!((a5.dx, a5.dy), (500 - 213, 0), "the current order's point");
    // The last frame is labelled too (no next frame needed).
    let spec = ActionSpec::default();
    assert_eq!(spec.qsr(&a0).sector, 6, "north is sector 6 of 8");

    // The same frames as an ordinary trace: labels are the next frame's orders (the
    // learner's), and the last frame has none.
    let plain = tmp("plain.trace.gz");
    write(&plain, false, &frames, &m);
    let o = Observed::from_traces(&[&plain]).unwrap();
    let got: Vec<Option<RawAction>> = o.samples.iter().map(|s| s.action).collect();
    assert_eq!(got[0].unwrap().dx, 300, "the learner's point east");
    assert_eq!(got[2].unwrap().kind, Attack);
    assert!(got[5].is_none());
    let _ = std::fs::remove_dir_all(dagger.parent().unwrap());
}
