//! The QSR state of a unit: layout, slot order, empty slots, QTC from velocities,
//! regions, weapon readiness, buffer reuse.

use qsrmicro::game::{MapInfo, Observation, Rect, Region, UnitState, UnitType};
use qsrmicro::qsr::{Calculi, Config, Perspective, PerspectiveBuf, QtcConfig, QtcVariant};
use qsrmicro::qsr::{PerspectiveError, RingConfig, StarConfig};
use std::sync::Arc;

fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    UnitState::new(id, t, player, x, y)
}

fn map() -> Arc<MapInfo> {
    let mut m = MapInfo::open("test", 1024, 1024);
    m.regions.push(Region {
        name: "base".into(),
        rect: Rect::new(0, 0, 255, 255),
    });
    m.regions.push(Region {
        name: "goal".into(),
        rect: Rect::new(800, 800, 1023, 1023),
    });
    Arc::new(m)
}

fn cfg() -> Config {
    Config {
        star: StarConfig::Sectors(4),
        ring: RingConfig {
            width: 32,
            count: 4,
        },
        qtc: QtcConfig {
            variant: QtcVariant::C,
            threshold: 0.0,
            speed: true,
            bc_distance: 64,
        },
        k_enemies: 3,
        k_allies: 1,
        calculi: Calculi::default(),
        ..Config::default()
    }
}

fn value(cfg: &Config, obs: &Observation, p: &PerspectiveBuf, name: &str) -> u8 {
    let names = cfg.feature_names(&obs.map.regions);
    let i = names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no feature {name} in {names:?}"));
    p.qsr[i]
}

#[test]
fn perspective_layout_slots_and_relations() {
    let me = {
        let mut u = unit(1, UnitType::ProtossDragoon, 0, 100, 100);
        u.vx = 4.0; // moving east, towards the first enemy
        u.cooldown = 12;
        u
    };
    let ally = unit(2, UnitType::ProtossDragoon, 0, 100, 40);
    // Enemies: a hydralisk east at 60 px, a wounded one south at 150 px, an invisible one
    // very close (ignored), none else: the third slot is empty.
    let e1 = {
        let mut u = unit(10, UnitType::ZergHydralisk, 1, 160, 100);
        u.vx = -3.0; // coming towards me
        u
    };
    let e2 = {
        let mut u = unit(11, UnitType::ZergHydralisk, 1, 96, 250);
        u.hp = 10; // 12 %: low
        u
    };
    let hidden = {
        let mut u = unit(12, UnitType::ZergHydralisk, 1, 110, 110);
        u.visible = false;
        u
    };
    let obs = Observation {
        frame: 5,
        player: 0,
        map: map(),
        own: vec![ally, me],
        enemies: vec![e2, hidden, e1],
        score: Default::default(),
    };
    let c = cfg();
    c.validate().unwrap();
    let layout = c.layout(&obs.map.regions);
    let p = Perspective::compute(&c, &obs, 1).unwrap();
    assert_eq!(p.qsr.len(), layout.len());
    assert_eq!(p.metric.len(), layout.metric_names.len());
    for (i, (&v, &card)) in p.qsr.iter().zip(&layout.cards).enumerate() {
        assert!(v < card, "{} = {v} ≥ cardinality {card}", layout.names[i]);
        assert_eq!(
            layout.value_names[i].len(),
            card as usize,
            "{}",
            layout.names[i]
        );
    }
    let text = layout.describe(&p.qsr);
    assert!(
        text.starts_with("enemy0.star=s0 enemy0.ring=ring1 enemy0.qtc_q1=- "),
        "{text}"
    );
    assert!(text.contains("enemy2.star=empty") && text.contains("own.weapon=cooling"));
    assert!(text.contains("region.base.rcc5=pp"), "{text}");
    let star0 = layout
        .names
        .iter()
        .position(|n| n == "enemy0.star")
        .unwrap();
    assert_eq!(layout.value_names[star0][4], "same");
    assert_eq!(layout.value_names[star0][5], "empty");
    // Slot 0 is the nearer enemy (east), slot 1 the southern one.
    assert_eq!(value(&c, &obs, &p, "enemy0.star"), 0); // east: sector [0°, 90°)
    assert_eq!(value(&c, &obs, &p, "enemy1.star"), 1); // south (y down): [90°, 180°)
    // Box distance to e1: dragoon right edge 116, hydralisk left edge 150 → 33 px.
    assert_eq!(value(&c, &obs, &p, "enemy0.ring"), 1);
    assert_eq!(value(&c, &obs, &p, "enemy1.ring"), 3); // open-ended last ring
    // QTC: I move towards e1 (−), e1 towards me (−); values are sign + 1.
    assert_eq!(value(&c, &obs, &p, "enemy0.qtc_q1"), 0);
    assert_eq!(value(&c, &obs, &p, "enemy0.qtc_q2"), 0);
    // Both move: dragoon 5.25 px/frame vs hydralisk 3.71: I am faster (+).
    assert_eq!(value(&c, &obs, &p, "enemy0.qtc_q3"), 2);
    // e2 stands still: q2 = 0. My previous position (96, 100) is straight north of e2;
    // I move east, perpendicular to that line: q1 = 0 and, seen on screen, moving east
    // while facing south is to the left (−).
    assert_eq!(value(&c, &obs, &p, "enemy1.qtc_q1"), 1);
    assert_eq!(value(&c, &obs, &p, "enemy1.qtc_q2"), 1);
    assert_eq!(value(&c, &obs, &p, "enemy1.qtc_q3"), 2); // only I move
    assert_eq!(value(&c, &obs, &p, "enemy1.qtc_q4"), 0);
    assert_eq!(value(&c, &obs, &p, "enemy0.health"), 4);
    assert_eq!(value(&c, &obs, &p, "enemy1.health"), 0);
    // The third enemy slot is empty: each feature holds its last value.
    let names = c.feature_names(&obs.map.regions);
    for (i, n) in names.iter().enumerate() {
        if n.starts_with("enemy2.") {
            assert_eq!(p.qsr[i], layout.cards[i] - 1, "{n}");
        }
    }
    assert_eq!(value(&c, &obs, &p, "ally0.star"), 3); // north
    assert_eq!(value(&c, &obs, &p, "own.health"), 4);
    assert_eq!(value(&c, &obs, &p, "own.weapon"), 1); // cooling
    assert_eq!(value(&c, &obs, &p, "region.base.rcc5"), 2); // pp: inside the base
    assert_eq!(value(&c, &obs, &p, "region.goal.rcc5"), 0); // dr
    // Metric: enemy0 dx = 60, dy = 0, dist = 33.
    assert_eq!(&p.metric[..4], &[1.0, 60.0, 0.0, 33.0]);
    assert!(matches!(
        Perspective::compute(&c, &obs, 99),
        Err(PerspectiveError::UnknownUnit(99))
    ));
    let mut bad = c.clone();
    bad.star = StarConfig::Sectors(0);
    let e = Perspective::compute(&bad, &obs, 1).unwrap_err().to_string();
    assert!(e.contains("star sectors = 0"), "{e}");
}

#[test]
fn buffer_is_reused_without_reallocation_and_results_are_repeatable() {
    let mut own = vec![unit(1, UnitType::ProtossDragoon, 0, 500, 500)];
    let mut enemies = Vec::new();
    for i in 0..50u32 {
        let x = 100 + (i as i32 * 37) % 800;
        let y = 100 + (i as i32 * 91) % 800;
        if i % 5 == 0 {
            own.push(unit(100 + i, UnitType::ProtossDragoon, 0, x, y));
        } else {
            let mut e = unit(200 + i, UnitType::ZergZergling, 1, x, y);
            e.vx = (i % 3) as f64 - 1.0;
            e.vy = (i % 7) as f64 / 3.0 - 1.0;
            enemies.push(e);
        }
    }
    let obs = Observation {
        frame: 0,
        player: 0,
        map: map(),
        own,
        enemies,
        score: Default::default(),
    };
    let c = cfg();
    let mut buf = PerspectiveBuf::default();
    Perspective::compute_into(&c, &obs, 1, &mut buf).unwrap();
    let first = buf.qsr.clone();
    let (pq, pm) = (buf.qsr.as_ptr(), buf.metric.as_ptr());
    for id in [100, 105, 1] {
        Perspective::compute_into(&c, &obs, id, &mut buf).unwrap();
    }
    assert_eq!(buf.qsr, first);
    assert_eq!((buf.qsr.as_ptr(), buf.metric.as_ptr()), (pq, pm));
    // Nearest first: enemy slot distances ascend.
    let layout = c.layout(&obs.map.regions);
    let d: Vec<f32> = (0..3)
        .map(|s| {
            let i = layout
                .metric_names
                .iter()
                .position(|n| *n == format!("enemy{s}.dist"))
                .unwrap();
            buf.metric[i]
        })
        .collect();
    assert!(d[0] <= d[1] && d[1] <= d[2], "{d:?}");
    // The CN distance of a perspective to itself is 0, to another unit's it is not.
    let m = layout.metric();
    assert_eq!(m.distance(&buf.qsr, &first), 0);
    Perspective::compute_into(&c, &obs, 105, &mut buf).unwrap();
    assert!(m.distance(&buf.qsr, &first) > 0);
}

#[test]
fn qtc_bc_gives_left_right_only_near() {
    let mut c = cfg();
    c.qtc.variant = QtcVariant::Bc;
    c.qtc.bc_distance = 40;
    let mut me = unit(1, UnitType::ProtossDragoon, 0, 100, 100);
    me.vy = 2.0; // moving south on screen
    let near = unit(10, UnitType::ZergHydralisk, 1, 160, 100); // 33 px between boxes
    let far = unit(11, UnitType::ZergHydralisk, 1, 300, 100);
    let obs = Observation {
        frame: 0,
        player: 0,
        map: map(),
        own: vec![me],
        enemies: vec![far, near],
        score: Default::default(),
    };
    let p = Perspective::compute(&c, &obs, 1).unwrap();
    let layout = c.layout(&obs.map.regions);
    let get = |n: &str| p.qsr[layout.names.iter().position(|x| x == n).unwrap()];
    // Near: facing east, moving south (down on screen) is to the right (+ → 2).
    assert_eq!(get("enemy0.qtc_q4"), 2);
    assert_eq!(
        layout.value_names[layout
            .names
            .iter()
            .position(|x| x == "enemy1.qtc_q4")
            .unwrap()][3],
        "far"
    );
    assert_eq!(get("enemy1.qtc_q4"), 3); // far: no left/right
    assert_eq!(get("enemy1.qtc_q5"), 3);
    assert_eq!(get("enemy2.qtc_q4"), 4); // empty slot
}

/// A learner's view keeps only the nearest allies; the team's shields must still be
/// the whole team's (the expert waits for all of its units' shields): 6 Dragoons, the
/// 3 nearest full, the 2 farthest without shields, is not a `full` team.
#[test]
fn a_view_sees_the_whole_teams_shields() {
    use qsrmicro::game::{MapInfo, Observation, UnitState, UnitType};
    use qsrmicro::learn::lbo::features::UnitView;
    use qsrmicro::qsr::{Config, Perspective, PerspectiveBuf};
    let mut own: Vec<UnitState> = (0..6)
        .map(|i| UnitState::new(i + 1, UnitType::ProtossDragoon, 0, 100 + 40 * i as i32, 100))
        .collect();
    own[4].shields = 0;
    own[5].shields = 0;
    let obs = Observation {
        frame: 0,
        player: 0,
        map: std::sync::Arc::new(MapInfo::open("t", 640, 640)),
        own,
        enemies: vec![],
        score: Default::default(),
    };
    let mut cfg = Config::default();
    cfg.calculi.set("shields", true);
    let names = cfg.feature_names(&[]);
    let team = names.iter().position(|n| n == "team.shields").unwrap();
    let mut whole = PerspectiveBuf::default();
    Perspective::compute_into(&cfg, &obs, 1, &mut whole).unwrap();
    let view = UnitView::from_obs(&obs, &obs.own[0]);
    assert!(
        (view.n_allies as usize) < 5,
        "the view keeps fewer allies than the team has"
    );
    let mut seen = PerspectiveBuf::default();
    view.perspective(&cfg, &[], &mut seen);
    // 4 · 80 of 6 · 80 = 66 %: charging, from the observation and from the view alike.
    assert_eq!(whole.qsr[team], 1);
    assert_eq!(seen.qsr, whole.qsr);
}
