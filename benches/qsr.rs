//! Speed of the QSR stage: the perspective of one unit among 50 others (target < 20 µs),
//! the CN distance between two QSR tuples (target < 100 ns), and the goal routes of a map
//! of corridors (the enemy frame's axis between fights; once per map, target < 100 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::game::{GoalRoutes, MapInfo, Observation, Rect, Region, UnitState, UnitType};
use qsrmicro::qsr::{Calculi, Config, Perspective, PerspectiveBuf, QtcConfig, QtcVariant};
use qsrmicro::qsr::{RingConfig, StarConfig, action};
use std::hint::black_box;
use std::sync::Arc;

fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32, vx: f64, vy: f64) -> UnitState {
    let d = t.data();
    UnitState {
        id,
        unit_type: t,
        player,
        x,
        y,
        vx,
        vy,
        angle: 0.0,
        hp: d.hp,
        shields: d.shields,
        cooldown: (id % 3) as i32,
        attacking: false,
        order: Default::default(),
        order_target: None,
        order_position: None,
        visible: true,
    }
}

/// One Dragoon among 50 others: 10 allies and 40 moving Zerglings, 4 named regions.
fn scene() -> Observation {
    let mut map = MapInfo::open("bench", 2048, 2048);
    for (i, name) in ["corridor1", "corridor2", "corridor3", "goal"]
        .iter()
        .enumerate()
    {
        let x = 200 + i as i32 * 400;
        map.regions.push(Region {
            name: name.to_string(),
            rect: Rect::new(x, 0, x + 300, 2047),
        });
    }
    let mut own = vec![unit(1, UnitType::ProtossDragoon, 0, 1000, 1000, 3.0, 1.0)];
    let mut enemies = Vec::new();
    for i in 0..50u32 {
        let x = 600 + ((i * 173) % 800) as i32;
        let y = 600 + ((i * 311) % 800) as i32;
        let (vx, vy) = ((i % 5) as f64 - 2.0, (i % 7) as f64 / 2.0 - 1.5);
        if i < 10 {
            own.push(unit(100 + i, UnitType::ProtossDragoon, 0, x, y, vx, vy));
        } else {
            enemies.push(unit(200 + i, UnitType::ZergZergling, 1, x, y, vx, vy));
        }
    }
    Observation {
        frame: 100,
        player: 0,
        map: Arc::new(map),
        own,
        enemies,
        score: Default::default(),
    }
}

/// A rich configuration: every calculus on, QTC_C with faster/slower, 4 + 2 slots.
fn rich() -> Config {
    Config {
        star: StarConfig::Sectors(16),
        ring: RingConfig {
            width: 32,
            count: 8,
        },
        qtc: QtcConfig {
            variant: QtcVariant::C,
            threshold: 0.5,
            speed: true,
            bc_distance: 128,
        },
        k_enemies: 4,
        k_allies: 2,
        calculi: Calculi::default(),
        ..Config::default()
    }
}

fn bench(c: &mut Criterion) {
    let obs = scene();
    let cfg = rich();
    let mut buf = PerspectiveBuf::default();
    c.bench_function("perspective_1_of_51_units", |b| {
        b.iter(|| {
            Perspective::compute_into(black_box(&cfg), black_box(&obs), 1, &mut buf).unwrap();
            black_box(&buf.qsr);
        })
    });

    let layout = cfg.layout(&obs.map.regions);
    let metric = layout.metric();
    Perspective::compute_into(&cfg, &obs, 1, &mut buf).unwrap();
    let a = buf.qsr.clone();
    Perspective::compute_into(&cfg, &obs, 105, &mut buf).unwrap();
    let b2 = buf.qsr.clone();
    let name = format!("cn_distance_perspective_{}_features", a.len());
    c.bench_function(&name, |b| {
        b.iter(|| black_box(metric.distance(black_box(&a), black_box(&b2))))
    });

    let query = metric.query(&a);
    let name = format!("cn_query_distance_perspective_{}_features", a.len());
    c.bench_function(&name, |b| {
        b.iter(|| black_box(query.distance(black_box(&b2))))
    });

    let pm = action::point_metric(&cfg);
    let (p, q) = ([3u8, 2, 0], [9u8, 6, 2]);
    c.bench_function("cn_distance_point_action_3_features", |b| {
        b.iter(|| black_box(pm.distance(black_box(&p), black_box(&q))))
    });

    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/fall_of_the_empire.json");
    let fote = qsrmicro::sim::Scenario::load(&path).unwrap();
    c.bench_function("goal_routes_fall_of_the_empire_dragoon", |b| {
        b.iter(|| black_box(GoalRoutes::of(black_box(fote.map()), 3)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
