//! Reference frames (`qsr::frame`): the enemy frame makes the state and the action QSRs
//! rotation-invariant, labels and realisation agree in it, and the map frame (the
//! default) leaves shipped models and their play exactly as before.

use qsrmicro::act::{MoveSampler, Realiser, TargetMatcher};
use qsrmicro::game::{
    Command, MapInfo, Observation, Order, Position, Rect, Region, UnitState, UnitType,
};
use qsrmicro::learn::lbo::labels::{CommandLabeller, raw_action};
use qsrmicro::learn::lbo::{ActionKind, ActionSpec};
use qsrmicro::qsr::{Calculi, Config, Frame, FrameRefs, Perspective, StarConfig};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::path::Path;
use std::sync::Arc;

const W: i32 = 1024;
const H: i32 = 768;

/// A point rotated 90° clockwise on screen about the map: (x, y) → (H − 1 − y, x) on the
/// H × W map (east becomes south).
fn rot(x: i32, y: i32) -> (i32, i32) {
    (H - 1 - y, x)
}

fn rotate_unit(u: &UnitState) -> UnitState {
    let mut r = u.clone();
    (r.x, r.y) = rot(u.x, u.y);
    (r.vx, r.vy) = (-u.vy, u.vx);
    r.angle = u.angle + std::f64::consts::FRAC_PI_2;
    r.order_position = u.order_position.map(|p| {
        let (x, y) = rot(p.x, p.y);
        Position::new(x, y)
    });
    r
}

fn rotate_map(m: &MapInfo) -> MapInfo {
    let mut r = MapInfo::open(&m.name, m.height, m.width);
    let (tw, th) = (m.walk.width as i32, m.walk.height as i32);
    for ty in 0..th {
        for tx in 0..tw {
            r.walk.set(th - 1 - ty, tx, m.walk.walkable(tx, ty));
        }
    }
    r.regions = m
        .regions
        .iter()
        .map(|g| {
            let (l, t) = rot(g.rect.left, g.rect.bottom);
            let (rr, b) = rot(g.rect.right, g.rect.top);
            Region {
                name: g.name.clone(),
                rect: Rect::new(l, t, rr, b),
            }
        })
        .collect();
    r
}

fn rotate_obs(o: &Observation) -> Observation {
    Observation {
        frame: o.frame,
        player: o.player,
        map: Arc::new(rotate_map(&o.map)),
        own: o.own.iter().map(rotate_unit).collect(),
        enemies: o.enemies.iter().map(rotate_unit).collect(),
        score: o.score,
    }
}

fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32, v: (f64, f64)) -> UnitState {
    let mut u = UnitState::new(id, t, player, x, y);
    (u.vx, u.vy) = v;
    u.angle = 0.3 * id as f64;
    u
}

/// Two Dragoons, three Hydralisks, a wall along the west edge and two named regions with
/// exact centres, away from every ring and sector boundary.
fn arena() -> Observation {
    let mut map = MapInfo::open("arena", W as u32, H as u32);
    for ty in 0..(H / 8) {
        for tx in 0..4 {
            map.walk.set(tx, ty, false);
        }
    }
    map.regions = vec![
        Region {
            name: "west".into(),
            rect: Rect::new(40, 100, 300, 600),
        },
        Region {
            name: "east".into(),
            rect: Rect::new(700, 60, 1000, 400),
        },
    ];
    let mut hurt = unit(12, UnitType::ZergHydralisk, 1, 430, 620, (-1.3, 0.7));
    hurt.hp = 30;
    Observation {
        frame: 40,
        player: 0,
        map: Arc::new(map),
        own: vec![
            unit(1, UnitType::ProtossDragoon, 0, 500, 380, (1.7, -0.6)),
            unit(2, UnitType::ProtossDragoon, 0, 380, 430, (0.0, 0.0)),
        ],
        enemies: vec![
            unit(10, UnitType::ZergHydralisk, 1, 650, 470, (-2.1, -0.4)),
            unit(11, UnitType::ZergHydralisk, 1, 760, 290, (-1.0, 0.2)),
            hurt,
        ],
        score: Default::default(),
    }
}

fn config(frame: Frame) -> Config {
    Config {
        star: StarConfig::Sectors(8),
        // Above QTC's floating-point noise for a unit standing still (QSRlib's
        // construction at threshold 0 gives it a sign that a rotation can flip).
        qtc: qsrmicro::qsr::QtcConfig {
            threshold: 0.1,
            ..Default::default()
        },
        k_enemies: 3,
        k_allies: 1,
        // Every calculus, so that each is walked through the frames' turns and reflections.
        calculi: Calculi::only(&Calculi::names().collect::<Vec<_>>()),
        frame,
        ..Config::default()
    }
}

#[test]
fn a_rotated_arena_has_the_same_enemy_frame_perspective_and_another_map_frame_one() {
    // Every calculus but danger: its step's box and the enemies' boxes stay axis-aligned
    // (and are not square) while the map turns, and here that moves a step across a
    // weapon's range.
    let config = |frame| {
        let mut c = config(frame);
        c.calculi.set("danger", false);
        c
    };
    let obs = arena();
    let turned = rotate_obs(&obs);
    let layout = config(Frame::Map).layout(&obs.map.regions);
    let star_of = |name: &str| layout.names.iter().position(|n| n == name).unwrap();
    for me in [1, 2] {
        let enemy = Perspective::compute(&config(Frame::Enemy), &obs, me).unwrap();
        let enemy_turned = Perspective::compute(&config(Frame::Enemy), &turned, me).unwrap();
        assert_eq!(
            enemy.qsr,
            enemy_turned.qsr,
            "unit {me}:\n{}\n{}",
            layout.describe(&enemy.qsr),
            layout.describe(&enemy_turned.qsr)
        );
        // The nearest enemy is the frame's sector 0.
        assert_eq!(enemy.qsr[star_of("enemy0.star")], 0);

        let map = Perspective::compute(&config(Frame::Map), &obs, me).unwrap();
        let map_turned = Perspective::compute(&config(Frame::Map), &turned, me).unwrap();
        assert_ne!(map.qsr, map_turned.qsr, "unit {me}");
        // In the map frame every direction turns by 90°: two of eight sectors.
        for f in [
            "enemy0.star",
            "enemy1.star",
            "enemy2.star",
            "ally0.star",
            "region.east.star",
            "own.motion",
        ] {
            let (a, b) = (map.qsr[star_of(f)], map_turned.qsr[star_of(f)]);
            if a < 8 {
                assert_eq!(b, (a + 2) % 8, "unit {me} {f}");
            }
        }
        // Where the walls are turns with the map: what lay in sector k lies in k + 2.
        for k in 0..8 {
            let (a, b) = (
                star_of(&format!("clear.s{k}")),
                star_of(&format!("clear.s{}", (k + 2) % 8)),
            );
            assert_eq!(map.qsr[a], map_turned.qsr[b], "unit {me} clear.s{k}");
        }
        // What no frame changes stays: the rings, QTC, health, reach.
        for (i, name) in layout.names.iter().enumerate() {
            let turns = name.ends_with(".star") || name == "own.motion";
            if !turns && !name.starts_with("clear.") {
                assert_eq!(map.qsr[i], enemy.qsr[i], "unit {me} {name}");
            }
        }
    }
    // The facing frame turns with the units too (their headings are rotated).
    let facing = Perspective::compute(&config(Frame::Facing), &obs, 1).unwrap();
    let facing_turned = Perspective::compute(&config(Frame::Facing), &turned, 1).unwrap();
    assert_eq!(facing.qsr, facing_turned.qsr);
    // With no enemy in sight the enemy frame is the map frame (the arena names no goal).
    let mut alone = obs.clone();
    alone.enemies.iter_mut().for_each(|e| e.visible = false);
    assert_eq!(
        Perspective::compute(&config(Frame::Enemy), &alone, 1)
            .unwrap()
            .qsr,
        Perspective::compute(&config(Frame::Map), &alone, 1)
            .unwrap()
            .qsr
    );
    // ... and towards `p0_goal` on a map that names it: before contact the enemy frame
    // still turns with the map.
    let mut map = (*alone.map).clone();
    map.regions.push(Region {
        name: "p0_goal".into(),
        rect: Rect::new(880, 300, 960, 380),
    });
    alone.map = Arc::new(map);
    let turned = rotate_obs(&alone);
    let cfg = config(Frame::Enemy);
    let layout = cfg.layout(&alone.map.regions);
    let goal_star = layout
        .names
        .iter()
        .position(|n| n == "region.p0_goal.star")
        .unwrap();
    for me in [1, 2] {
        let a = Perspective::compute(&cfg, &alone, me).unwrap();
        let b = Perspective::compute(&cfg, &turned, me).unwrap();
        assert_eq!(a.qsr, b.qsr, "unit {me}");
        assert_eq!(a.qsr[goal_star], 0, "unit {me}: the goal is sector 0");
        let m = Perspective::compute(&config(Frame::Map), &alone, me).unwrap();
        assert_ne!(a.qsr, m.qsr, "unit {me}");
    }
}

/// The Fall of the Empire's map and its mirror image (x -> 1279 - x), as the scenarios load
/// them.
fn fall_of_the_empire_and_its_mirror_image() -> (Arc<MapInfo>, Arc<MapInfo>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let load = |name: &str| {
        qsrmicro::sim::Scenario::load(&root.join(format!("maps/{name}.json")))
            .unwrap()
            .map()
            .clone()
    };
    (
        load("fall_of_the_empire"),
        load("fall_of_the_empire_mirrored"),
    )
}

/// Between fights on The Fall of the Empire the enemy frame points along the corridor
/// (where the walk on goes), not at the goal region behind the wall below the start, and
/// on the mirrored map it points the mirrored way: "move forward" walks on in both.
#[test]
fn between_fights_the_enemy_frame_follows_the_corridor_on_the_map_and_its_mirror_image() {
    let (map, mirror) = fall_of_the_empire_and_its_mirror_image();
    let star = StarConfig::Sectors(8);
    // The start region's centre, and the same place on the mirrored map (x -> 1279 - x).
    let (sx, sy) = map.region("start").unwrap().rect.centre();
    let me = unit(1, UnitType::ProtossDragoon, 0, sx, sy, (0.0, 0.0));
    let me_m = unit(1, UnitType::ProtossDragoon, 0, 1279 - sx, sy, (0.0, 0.0));
    let (dx, dy) = FrameRefs::of(&me, &[], &map).goal.unwrap();
    let (mx, my) = FrameRefs::of(&me_m, &[], &mirror).goal.unwrap();
    // Along corridor 1 (east on the map, west on its mirror image), not south to the goal.
    assert!(dx > 2 * dy.abs(), "heading ({dx}, {dy}) on the map");
    assert!(
        (mx + dx).abs() <= 16 && (my - dy).abs() <= 16,
        "({mx}, {my}) mirrored"
    );
    let (gx, gy) = map.region("p0_goal").unwrap().rect.centre();
    assert!(gy - sy > 4 * (gx - sx).abs(), "the goal is below the start");
    // Sector 0 of the enemy frame starts at that heading; the goal's centre, which it
    // started at before, is two sectors round (clockwise: south of east).
    let axis = FrameRefs::of(&me, &[], &map).axis(Frame::Enemy);
    assert_eq!(axis.star(&star, dx, dy), 0);
    assert_eq!(axis.star(&star, gx - sx, gy - sy), 1);
    let axis_m = FrameRefs::of(&me_m, &[], &mirror).axis(Frame::Enemy);
    assert_eq!(axis_m.star(&star, mx, my), 0);
    // Across the map the mirror image of every heading is the mirrored map's heading, up
    // to a tile or two of the path's tie-breaks, wherever a unit can stand in a corridor.
    let mut checked = 0;
    for y in (24..768).step_by(40) {
        for x in (24..1256).step_by(40) {
            if !map.walk.walkable_px(x, y) || !mirror.walk.walkable_px(1279 - x, y) {
                continue;
            }
            let a = FrameRefs::of(
                &unit(1, UnitType::ProtossDragoon, 0, x, y, (0.0, 0.0)),
                &[],
                &map,
            );
            let b = FrameRefs::of(
                &unit(1, UnitType::ProtossDragoon, 0, 1279 - x, y, (0.0, 0.0)),
                &[],
                &mirror,
            );
            let ((ax, ay), (bx, by)) = (a.goal.unwrap(), b.goal.unwrap());
            let angle = |x: i32, y: i32| (y as f64).atan2(x as f64).to_degrees();
            let diff = (angle(ax, ay) - angle(-bx, by) + 540.0) % 360.0 - 180.0;
            assert!(
                diff.abs() < 20.0,
                "at ({x}, {y}): ({ax}, {ay}) against ({bx}, {by})"
            );
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} points checked");
}

/// A unit mirrored left-right on a 1280 px wide map (x -> 1279 - x).
fn mirror_unit(u: &UnitState) -> UnitState {
    let mut m = u.clone();
    m.x = 1279 - u.x;
    m.vx = -u.vx;
    m.angle = std::f64::consts::PI - u.angle;
    m
}

/// On The Fall of the Empire the route turns right, left, right from corridor to corridor
/// (left, right, left on the mirrored map), and the last corridor keeps the last turn. The
/// handed frame reflects where it turns left, so a fight and its mirror image have the
/// same handed perspective, and the same action labels; the enemy frame, which only
/// rotates, sees a fight beside the wall on its right as one beside a wall on its left.
#[test]
fn the_handed_frame_sees_a_fight_on_the_mirrored_fall_of_the_empire_as_on_the_map() {
    use qsrmicro::game::Turn;
    let (map, mirror) = fall_of_the_empire_and_its_mirror_image();
    // A point in each corridor (its middle row), away from the pillars and the gaps.
    let corridors = [(400, 84), (900, 284), (400, 484), (900, 684)];
    let want = [Turn::Right, Turn::Left, Turn::Right, Turn::Right];
    let flip = |t: Turn| match t {
        Turn::Right => Turn::Left,
        Turn::Left => Turn::Right,
        Turn::Straight => Turn::Straight,
    };
    for (&(x, y), &turn) in corridors.iter().zip(&want) {
        let me = unit(1, UnitType::ProtossDragoon, 0, x, y, (0.0, 0.0));
        assert_eq!(map.goal_turn(&me), turn, "at ({x}, {y})");
        assert_eq!(
            mirror.goal_turn(&mirror_unit(&me)),
            flip(turn),
            "mirrored ({x}, {y})"
        );
    }
    // Two Dragoons near the wall of corridor 2 fighting Hydralisks and a Zealot, off every
    // sector and ring boundary; on the map the route turns left next there.
    let (cx, cy) = corridors[1];
    let own = vec![
        unit(1, UnitType::ProtossDragoon, 0, cx, cy + 53, (2.3, -0.9)),
        unit(
            2,
            UnitType::ProtossDragoon,
            0,
            cx + 37,
            cy + 11,
            (-0.4, 1.6),
        ),
    ];
    let mut hurt = unit(
        11,
        UnitType::ZergHydralisk,
        1,
        cx - 171,
        cy - 37,
        (1.1, 0.6),
    );
    hurt.hp = 31;
    let enemies = vec![
        unit(
            10,
            UnitType::ZergHydralisk,
            1,
            cx - 143,
            cy + 29,
            (1.9, -0.3),
        ),
        hurt,
        unit(12, UnitType::ProtossZealot, 1, cx - 89, cy - 61, (3.1, 1.2)),
    ];
    let obs = Observation {
        frame: 40,
        player: 0,
        map: map.clone(),
        own: own.clone(),
        enemies: enemies.clone(),
        score: Default::default(),
    };
    let mirrored = Observation {
        map: mirror.clone(),
        own: own.iter().map(mirror_unit).collect(),
        enemies: enemies.iter().map(mirror_unit).collect(),
        ..obs.clone()
    };
    let cfg = |frame| Config {
        qtc: qsrmicro::qsr::QtcConfig {
            variant: qsrmicro::qsr::QtcVariant::C,
            ..config(frame).qtc
        },
        ..config(frame)
    };
    let layout = cfg(Frame::Handed).layout(&obs.map.regions);
    for me in [1, 2] {
        let a = Perspective::compute(&cfg(Frame::Handed), &obs, me).unwrap();
        let b = Perspective::compute(&cfg(Frame::Handed), &mirrored, me).unwrap();
        assert_eq!(
            a.qsr,
            b.qsr,
            "unit {me}:\n{}\n{}",
            layout.describe(&a.qsr),
            layout.describe(&b.qsr)
        );
        let e = Perspective::compute(&cfg(Frame::Enemy), &obs, me).unwrap();
        let f = Perspective::compute(&cfg(Frame::Enemy), &mirrored, me).unwrap();
        assert_ne!(e.qsr, f.qsr, "unit {me}: the enemy frame tells them apart");
        // Where the route turns left, the handed frame counts the enemy frame's sectors
        // the other way round: sector k (k·45° to (k+1)·45° clockwise) is sector 7 - k.
        for slot in ["enemy1.star", "enemy2.star", "ally0.star"] {
            let star = layout.names.iter().position(|n| n == slot).unwrap();
            assert_eq!(a.qsr[star], 7 - e.qsr[star], "unit {me} {slot}");
        }
    }
    // The actions' labels agree too: a move to a mirrored point, an attack on the
    // mirrored target.
    let spec = ActionSpec {
        health_bins: 3,
        frame: Frame::Handed,
        ..ActionSpec::default()
    };
    for me in 0..2 {
        let (u, v) = (&obs.own[me], &mirrored.own[me]);
        for (px, py) in [(u.x + 70, u.y - 45), (u.x - 130, u.y + 20)] {
            assert_eq!(
                spec.point_label(&obs, u, px, py),
                spec.point_label(&mirrored, v, 1279 - px, py),
                "unit {me} to ({px}, {py})"
            );
        }
        for t in 0..3 {
            assert_eq!(
                spec.target_label(&obs, u, &obs.enemies[t]),
                spec.target_label(&mirrored, v, &mirrored.enemies[t]),
                "unit {me} at enemy {t}"
            );
        }
    }
}

/// The observation of the next frame with own unit `id` carrying out `order`.
fn next_with(
    obs: &Observation,
    id: u32,
    order: Order,
    target: Option<u32>,
    p: Option<Position>,
) -> Observation {
    let mut next = obs.clone();
    next.frame += 1;
    let u = next.own.iter_mut().find(|u| u.id == id).unwrap();
    u.order = order;
    u.order_target = target;
    u.order_position = p;
    next
}

#[test]
fn enemy_frame_labels_are_realised_where_they_were_seen() {
    let spec = ActionSpec {
        health_bins: 3,
        frame: Frame::Enemy,
        ..ActionSpec::default()
    };
    let map_spec = ActionSpec {
        frame: Frame::Map,
        ..spec.clone()
    };
    let obs = arena();
    let turned = rotate_obs(&obs);
    let me = obs.own_unit(1).unwrap().clone();
    // Retreating west, 150 px, from the nearest Hydralisk (south-east of the Dragoon).
    let retreat = Position::new(350, 380);
    let next = next_with(&obs, 1, Order::Move, None, Some(retreat));
    let raw = raw_action(&obs.map, &obs, &me, &next).unwrap();
    let want = spec.qsr(&raw);
    assert_eq!(want.kind, ActionKind::Move);
    assert_ne!(want.sector, map_spec.qsr(&raw).sector, "the frame matters");
    // The labeller of commands (DAgger, the oracle) says the same.
    let cmd = [Command::Move {
        unit: 1,
        x: retreat.x,
        y: retreat.y,
    }];
    let by_command = CommandLabeller::new()
        .label(&obs.map, &obs, &me, &cmd)
        .unwrap();
    assert_eq!(spec.qsr(&by_command), want);
    assert_eq!(spec.point_label(&obs, &me, retreat.x, retreat.y), want);

    // The sampler realises it in the same frame, on the arena and on its rotation: the
    // point's own description is the label, and it lies west (north once rotated).
    let mut sampler = MoveSampler::new(&spec);
    for (o, west) in [(&obs, (-1, 0)), (&turned, (0, -1))] {
        let me = o.own_unit(1).unwrap();
        let refs = FrameRefs::of(me, &o.enemies, &o.map);
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let p = sampler
            .pick(&mut rng, &o.map, me, &refs, &want)
            .expect("open ground");
        assert_eq!(p.distance, 0);
        assert_eq!(spec.point_label(o, me, p.point.x, p.point.y), want);
        let (dx, dy) = (p.point.x - me.x, p.point.y - me.y);
        assert!(dx * west.0 + dy * west.1 > 0, "{p:?} from {me:?}");
        // And the whole realisation step gives a command with those QSRs.
        let mut r = Realiser::new(&spec);
        r.start_episode(5);
        let mut out = Vec::new();
        assert_eq!(r.realise(o, me, &want, &mut out), Some(0));
        match out[..] {
            [Command::Move { x, y, .. }] => assert_eq!(spec.point_label(o, me, x, y), want),
            ref c => panic!("{c:?}"),
        }
    }

    // Attacking the wounded Hydralisk: the target matcher finds it from its enemy-frame
    // description on both arenas.
    let next = next_with(&obs, 1, Order::AttackUnit, Some(12), None);
    let want = spec.qsr(&raw_action(&obs.map, &obs, &me, &next).unwrap());
    assert_eq!(want.kind, ActionKind::Attack);
    let matcher = TargetMatcher::new(&spec);
    for o in [&obs, &turned] {
        let me = o.own_unit(1).unwrap();
        let t = o.enemy(12).unwrap();
        assert_eq!(spec.target_label(o, me, t), want);
        let refs = FrameRefs::of(me, &o.enemies, &o.map);
        let pick = matcher.pick(me, &o.enemies, &refs, &want).unwrap();
        assert_eq!((pick.target, pick.distance), (12, 0));
    }
}

/// The hash of every command of `episodes` recorded episodes (seed 7) of `agent` on `map`:
/// FNV-1a of the frames' `commands` JSON joined by newlines.
fn play_hash(root: &Path, map: &str, agent: String, episodes: u32) -> (u64, usize) {
    let dir = std::env::temp_dir().join(format!(
        "qsr_frame_{}_{map}_{:x}",
        std::process::id(),
        fnv(agent.as_bytes())
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("t.jsonl");
    let _ = std::fs::remove_file(&out);
    let opts = qsrmicro::run::record::RecordOptions {
        map: root.join(format!("maps/{map}.json")),
        agent,
        episodes,
        seed: 7,
        out: out.clone(),
        noise: None,
        progress: false,
    };
    qsrmicro::run::record::record(&opts, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let mut r = qsrmicro::trace::TraceReader::open(&out).unwrap();
    let mut parts = Vec::new();
    while let Some(ep) = r.next_episode().unwrap() {
        for f in &ep.frames {
            parts.push(serde_json::to_string(&f.commands).unwrap());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    (fnv(parts.join("\n").as_bytes()), parts.len())
}

/// FNV-1a, 64 bits.
fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The shipped models load; a file that names no frame is in the map frame everywhere; each
/// writes its action and state specs back exactly as read (a map frame is not written, so
/// files written before frames stay as they were); and a model without frame fields plays
/// exactly as the same model with `"frame": "map"` written out in its action spec and every
/// state (the hash of every command of a few recorded episodes). That the map frame plays as
/// the code before frames did was checked when frames came in: the 2v3 and kiting-DAgger
/// models of commit 5eaeead gave the command hashes of traces recorded with that commit.
#[test]
fn shipped_models_load_in_their_frame_and_the_map_frame_plays_as_before() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let models = root.join("models");
    let mut seen = 0;
    for entry in std::fs::read_dir(&models).unwrap() {
        let path = entry.unwrap().path();
        if !path.to_string_lossy().ends_with(".json.gz") {
            continue;
        }
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut flate2::read::GzDecoder::new(std::fs::File::open(&path).unwrap()),
            &mut text,
        )
        .unwrap();
        let file: serde_json::Value = serde_json::from_str(&text).unwrap();
        if file["format"] == "qsrmicro-rl" {
            continue; // an RL policy, not a behaviour model (tests/rl.rs)
        }
        seen += 1;
        let m = qsrmicro::agents::learned::load_model(&path).unwrap();
        if file["actions"]["spec"].get("frame").is_none() {
            assert_eq!(m.actions.spec.frame, Frame::Map, "{}", path.display());
        }
        for (c, f) in m
            .components
            .iter()
            .zip(file["components"].as_array().unwrap())
        {
            if f["state"]["qsr"].get("frame").is_none() {
                assert_eq!(c.state.qsr.frame, Frame::Map, "{}", path.display());
            }
        }
        let back = serde_json::to_value(&*m).unwrap();
        // What frames touch: the action spec and each component's state spec.
        assert_eq!(
            back["actions"]["spec"],
            file["actions"]["spec"],
            "{}",
            path.display()
        );
        let states = |v: &serde_json::Value| -> Vec<serde_json::Value> {
            v["components"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["state"].clone())
                .collect()
        };
        assert_eq!(states(&back), states(&file), "{}", path.display());
    }
    assert!(seen >= 4, "only {seen} models in {}", models.display());

    for (map, model, episodes) in [
        ("dragoons_vs_hydralisks", "dragoons_vs_hydralisks-qsr", 3),
        ("kiting", "kiting-qsr-dagger", 2),
    ] {
        let path = models.join(format!("{model}.json.gz"));
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut flate2::read::GzDecoder::new(std::fs::File::open(&path).unwrap()),
            &mut text,
        )
        .unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert!(v["actions"]["spec"].get("frame").is_none(), "{model}");
        v["actions"]["spec"]["frame"] = "map".into();
        for c in v["components"].as_array_mut().unwrap() {
            c["state"]["qsr"]["frame"] = "map".into();
        }
        let explicit = std::env::temp_dir().join(format!(
            "qsr_frame_{}_{model}_explicit.json",
            std::process::id()
        ));
        std::fs::write(&explicit, serde_json::to_string(&v).unwrap()).unwrap();
        let (a, n) = play_hash(root, map, format!("learned:{}", path.display()), episodes);
        let (b, _) = play_hash(
            root,
            map,
            format!("learned:{}", explicit.display()),
            episodes,
        );
        let _ = std::fs::remove_file(&explicit);
        assert!(n > 0);
        assert_eq!(a, b, "{model} on {map}: {n} frames");
    }
}
