//! The expert's decisions on hand-built observations: when it fires, whom it shoots,
//! where it runs, and that it never cancels a shot.

use qsrmicro::agents::expert::Expert;
use qsrmicro::agents::{Agent, EpisodeInfo};
use qsrmicro::game::{
    Command, MapInfo, Observation, Order, Rect, Region, UnitId, UnitState, UnitType,
    approx_distance,
};
use std::sync::Arc;

fn unit(id: UnitId, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    UnitState::new(id, t, player, x, y)
}

fn arena() -> Arc<MapInfo> {
    Arc::new(MapInfo::open("arena", 1024, 1024))
}

fn expert(map: &MapInfo, seed: u64) -> Expert {
    let mut e = Expert::new();
    e.start_episode(&EpisodeInfo {
        map,
        player: 0,
        seed,
        index: 0,
    });
    e
}

fn act(
    e: &mut Expert,
    map: &Arc<MapInfo>,
    frame: u32,
    own: &[UnitState],
    enemies: &[UnitState],
) -> Vec<Command> {
    let obs = Observation {
        frame,
        player: 0,
        map: map.clone(),
        own: own.to_vec(),
        enemies: enemies.to_vec(),
        score: Default::default(),
    };
    let mut out = Vec::new();
    e.act(&obs, &mut out);
    out
}

fn command_for(cmds: &[Command], id: UnitId) -> Option<Command> {
    cmds.iter().copied().find(|c| c.unit() == id)
}

fn dist(ax: i32, ay: i32, bx: i32, by: i32) -> i32 {
    approx_distance(ax - bx, ay - by)
}

#[test]
fn ready_dragoon_attacks_the_lowest_health_hydralisk_in_range() {
    let map = arena();
    let mut e = expert(&map, 1);
    let d = unit(1, UnitType::ProtossDragoon, 0, 400, 500);
    let full = unit(10, UnitType::ZergHydralisk, 1, 520, 500);
    let mut hurt = unit(11, UnitType::ZergHydralisk, 1, 540, 530);
    hurt.hp = 40;
    let far_weaker = {
        let mut h = unit(12, UnitType::ZergHydralisk, 1, 800, 500);
        h.hp = 5;
        h
    };
    let cmds = act(&mut e, &map, 0, &[d], &[full, hurt, far_weaker]);
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 11
        })
    );
}

#[test]
fn a_started_dragoon_shot_is_never_cancelled() {
    let map = arena();
    let mut e = expert(&map, 1);
    let mut d = unit(1, UnitType::ProtossDragoon, 0, 400, 500);
    let h = unit(10, UnitType::ZergHydralisk, 1, 520, 500);
    let cmds = act(
        &mut e,
        &map,
        0,
        std::slice::from_ref(&d),
        std::slice::from_ref(&h),
    );
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 10
        })
    );
    // Next frames: the order is on, the weapon not fired yet, then the animation plays.
    d.order = Order::AttackUnit;
    d.order_target = Some(10);
    for f in 1..4 {
        assert!(
            act(
                &mut e,
                &map,
                f,
                std::slice::from_ref(&d),
                std::slice::from_ref(&h)
            )
            .is_empty()
        );
    }
    d.attacking = true;
    for f in 4..11 {
        assert!(
            act(
                &mut e,
                &map,
                f,
                std::slice::from_ref(&d),
                std::slice::from_ref(&h)
            )
            .is_empty()
        );
    }
    // Fired: cooldown running, animation over. Now it runs from the Hydralisk.
    d.attacking = false;
    d.cooldown = 28;
    let cmds = act(
        &mut e,
        &map,
        11,
        std::slice::from_ref(&d),
        std::slice::from_ref(&h),
    );
    match command_for(&cmds, 1) {
        Some(Command::Move { x, y, .. }) => {
            assert!(
                dist(x, y, h.x, h.y) > dist(d.x, d.y, h.x, h.y),
                "({x},{y}) not away"
            );
        }
        other => panic!("expected a retreat, got {other:?}"),
    }
}

#[test]
fn vulture_fires_when_ready_and_the_zergling_is_in_range_but_not_close() {
    let map = arena();
    let mut e = expert(&map, 2);
    let v = unit(1, UnitType::TerranVulture, 0, 500, 500);
    let z = unit(10, UnitType::ZergZergling, 1, 620, 500); // gap ≈ 96 px: in range 160
    let cmds = act(&mut e, &map, 0, &[v], &[z]);
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 10
        })
    );
}

#[test]
fn vulture_runs_from_a_zergling_closing_in() {
    let map = arena();
    for (cooldown, zx) in [(20, 600), (0, 540)] {
        // On cooldown with a Zergling 80 px away, or ready but the Zergling already at
        // its claws: move away rather than fire.
        let mut e = expert(&map, 3);
        let mut v = unit(1, UnitType::TerranVulture, 0, 500, 500);
        v.cooldown = cooldown;
        let z = unit(10, UnitType::ZergZergling, 1, zx, 500);
        let cmds = act(
            &mut e,
            &map,
            0,
            std::slice::from_ref(&v),
            std::slice::from_ref(&z),
        );
        match command_for(&cmds, 1) {
            Some(Command::Move { x, y, .. }) => {
                let before = dist(v.x, v.y, z.x, z.y);
                assert!(
                    dist(x, y, z.x, z.y) > before + 50,
                    "cooldown {cooldown}: ({x},{y})"
                );
            }
            other => panic!("cooldown {cooldown}: expected a move, got {other:?}"),
        }
    }
}

#[test]
fn a_moving_vulture_keeps_its_heading_rather_than_zig_zagging() {
    let map = arena();
    let mut e = expert(&map, 4);
    // Running south at top speed; a Zergling chasing from the north-east.
    let mut v = unit(1, UnitType::TerranVulture, 0, 500, 400);
    v.vx = 0.0;
    v.vy = 6.4;
    v.cooldown = 15;
    let z = unit(10, UnitType::ZergZergling, 1, 560, 320);
    let cmds = act(&mut e, &map, 0, &[v], &[z]);
    match command_for(&cmds, 1) {
        Some(Command::Move { x, y, .. }) => {
            // Keeps going roughly south (within 90° of its heading).
            assert!(y > 400 + 40, "({x},{y})");
        }
        other => panic!("expected a move, got {other:?}"),
    }
}

#[test]
fn move_points_are_walkable_and_clear_of_walls() {
    // A walled pocket: everything but a 300 × 300 box is blocked.
    let mut m = MapInfo::open("pocket", 1024, 1024);
    for ty in 0..128 {
        for tx in 0..128 {
            if !(20..58).contains(&tx) || !(20..58).contains(&ty) {
                m.walk.set(tx, ty, false);
            }
        }
    }
    let map = Arc::new(m);
    let mut e = expert(&map, 5);
    let mut moves = 0;
    for f in 0..200u32 {
        let mut v = unit(
            1,
            UnitType::TerranVulture,
            0,
            200 + (f as i32 % 7) * 10,
            230,
        );
        v.cooldown = 10;
        let z = unit(10, UnitType::ZergZergling, 1, 300, 300);
        for c in act(&mut e, &map, f, &[v], &[z]) {
            if let Command::Move { x, y, .. } = c {
                let r = Rect::unit_box(UnitType::TerranVulture, x, y);
                assert!(
                    map.walk.rect_walkable(&r),
                    "frame {f}: ({x},{y}) not walkable"
                );
                moves += 1;
            }
        }
    }
    // The Vulture is cooling down with a Zergling near: it keeps running, so the check
    // above saw real move points.
    assert!(moves >= 20, "only {moves} moves in 200 frames");
}

#[test]
fn hurt_dragoon_is_pulled_back_while_a_healthy_friend_fires() {
    let map = arena();
    let mut e = expert(&map, 6);
    let mut hurt = unit(1, UnitType::ProtossDragoon, 0, 400, 500);
    hurt.shields = 0;
    hurt.hp = 50;
    let healthy = unit(2, UnitType::ProtossDragoon, 0, 420, 600);
    let h1 = unit(10, UnitType::ZergHydralisk, 1, 520, 500);
    let h2 = unit(11, UnitType::ZergHydralisk, 1, 530, 560);
    let cmds = act(&mut e, &map, 0, &[hurt.clone(), healthy], &[h1.clone(), h2]);
    match command_for(&cmds, 1) {
        Some(Command::Move { x, y, .. }) => {
            assert!(dist(x, y, h1.x, h1.y) > dist(hurt.x, hurt.y, h1.x, h1.y));
        }
        other => panic!("hurt Dragoon should retreat, got {other:?}"),
    }
    assert!(matches!(
        command_for(&cmds, 2),
        Some(Command::Attack { .. })
    ));
}

#[test]
fn dragoons_focus_the_same_hydralisk() {
    let map = arena();
    let mut e = expert(&map, 7);
    let a = unit(1, UnitType::ProtossDragoon, 0, 400, 450);
    let b = unit(2, UnitType::ProtossDragoon, 0, 400, 550);
    let h1 = unit(10, UnitType::ZergHydralisk, 1, 510, 440);
    let mut h2 = unit(11, UnitType::ZergHydralisk, 1, 510, 500);
    h2.hp = 70;
    let h3 = unit(12, UnitType::ZergHydralisk, 1, 510, 560);
    let cmds = act(&mut e, &map, 0, &[a, b], &[h1, h2, h3]);
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 11
        })
    );
    assert_eq!(
        command_for(&cmds, 2),
        Some(Command::Attack {
            unit: 2,
            target: 11
        })
    );
}

#[test]
fn without_enemies_it_routes_around_walls_to_the_goal() {
    // A wall across the middle (y 480..520) with a gap on the right (x 800..900); the goal
    // is straight below the start, so the straight line is blocked.
    let mut m = MapInfo::open("corridor", 1024, 1024);
    for tx in 0..128 {
        if !(100..113).contains(&tx) {
            for ty in 60..65 {
                m.walk.set(tx, ty, false);
            }
        }
    }
    m.regions.push(Region {
        name: "goal".into(),
        rect: Rect::new(150, 850, 250, 950),
    });
    let map = Arc::new(m);
    let mut e = expert(&map, 8);
    let d = unit(1, UnitType::ProtossDragoon, 0, 200, 300);
    let cmds = act(&mut e, &map, 0, &[d], &[]);
    match command_for(&cmds, 1) {
        Some(Command::Move { x, y, .. }) => {
            assert!(x > 200 + 40, "should head right toward the gap: ({x},{y})");
            assert!(
                map.walk
                    .rect_walkable(&Rect::unit_box(UnitType::ProtossDragoon, x, y))
            );
        }
        other => panic!("expected a move, got {other:?}"),
    }
}

#[test]
fn between_fights_dragoons_wait_for_their_shields_before_walking_on() {
    // The same walled map: with shields down and no enemy in sight the expert holds (the
    // next group of a scripted map only comes when it walks on); with shields back it
    // routes on to the goal.
    let mut m = MapInfo::open("corridor", 1024, 1024);
    for tx in 0..128 {
        if !(100..113).contains(&tx) {
            for ty in 60..65 {
                m.walk.set(tx, ty, false);
            }
        }
    }
    m.regions.push(Region {
        name: "goal".into(),
        rect: Rect::new(150, 850, 250, 950),
    });
    let map = Arc::new(m);
    let mut e = expert(&map, 8);
    let mut d = unit(1, UnitType::ProtossDragoon, 0, 200, 300);
    d.shields = 30;
    d.order = Order::Move;
    let cmds = act(&mut e, &map, 0, &[d.clone()], &[]);
    assert!(
        matches!(command_for(&cmds, 1), Some(Command::Stop { .. })),
        "holds while its shields regenerate: {cmds:?}"
    );
    d.order = Order::Idle;
    assert!(
        act(&mut e, &map, 1, &[d.clone()], &[]).is_empty(),
        "keeps holding"
    );
    d.shields = 80;
    assert!(
        matches!(
            command_for(&act(&mut e, &map, 2, &[d], &[]), 1),
            Some(Command::Move { .. })
        ),
        "walks on with full shields"
    );
}

#[test]
fn same_seed_same_decisions() {
    let map = arena();
    let run = |seed| {
        let mut e = expert(&map, seed);
        let mut all = Vec::new();
        for f in 0..50u32 {
            let mut v = unit(1, UnitType::TerranVulture, 0, 500 + f as i32, 500);
            v.cooldown = (30 - f as i32 % 31).max(0);
            // It faces Zergling 10 (a Vulture fires only at what it faces).
            v.angle = ((60 - f as i32) as f64).atan2((100 - f as i32) as f64);
            let zs = [
                unit(10, UnitType::ZergZergling, 1, 600, 560 - f as i32),
                unit(11, UnitType::ZergZergling, 1, 380, 420 + f as i32),
            ];
            all.extend(act(&mut e, &map, f, &[v], &zs));
        }
        all
    };
    let nine = run(9);
    assert_eq!(nine, run(9));
    // The comparison sees real decisions: the Vulture both shoots and runs ...
    assert!(
        nine.iter().any(|c| matches!(c, Command::Attack { .. }))
            && nine.iter().any(|c| matches!(c, Command::Move { .. })),
        "{nine:?}"
    );
    // ... and the seed matters (the expert's retreat points are drawn from it).
    assert!(
        (0..8).any(|seed| run(seed) != nine),
        "no other seed changes a decision"
    );
}

#[test]
fn dragoon_fights_zerglings_it_cannot_outrun_instead_of_fleeing() {
    // Zerglings (5.57 px/frame) outrun Dragoons (5.25): running only gives free hits.
    let map = arena();
    let mut e = expert(&map, 10);
    let d = unit(1, UnitType::ProtossDragoon, 0, 500, 500);
    let z1 = unit(10, UnitType::ZergZergling, 1, 560, 500);
    let mut z2 = unit(11, UnitType::ZergZergling, 1, 540, 540);
    z2.hp = 20;
    let cmds = act(&mut e, &map, 0, &[d], &[z1, z2]);
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 11
        })
    );
}

#[test]
fn dragoon_kites_zealots_it_outruns() {
    // Zealots (4.00 px/frame) are slower: on cooldown the Dragoon steps away.
    let map = arena();
    let mut e = expert(&map, 11);
    let mut d = unit(1, UnitType::ProtossDragoon, 0, 500, 500);
    d.cooldown = 20;
    let z = unit(10, UnitType::ProtossZealot, 1, 560, 500);
    let cmds = act(
        &mut e,
        &map,
        0,
        std::slice::from_ref(&d),
        std::slice::from_ref(&z),
    );
    match command_for(&cmds, 1) {
        Some(Command::Move { x, y, .. }) => {
            assert!(
                dist(x, y, z.x, z.y) > dist(d.x, d.y, z.x, z.y) + 40,
                "({x},{y})"
            );
        }
        other => panic!("expected a retreat, got {other:?}"),
    }
}

#[test]
fn kiting_vulture_circles_the_open_centre_instead_of_running_into_a_wall() {
    // North-east of the centre, running east toward the east wall, chased from the west:
    // the circle bends it south-east around the centre.
    let map = arena();
    let mut e = expert(&map, 12);
    let mut v = unit(1, UnitType::TerranVulture, 0, 800, 200);
    v.vx = 6.4;
    v.cooldown = 20;
    let z = unit(10, UnitType::ZergZergling, 1, 600, 200);
    let mut moves = Vec::new();
    for f in 0..4 {
        let cmds = act(
            &mut e,
            &map,
            f,
            std::slice::from_ref(&v),
            std::slice::from_ref(&z),
        );
        if let Some(Command::Move { x, y, .. }) = command_for(&cmds, 1) {
            moves.push((x, y));
        }
    }
    assert!(!moves.is_empty());
    for &(x, y) in &moves {
        assert!(x > v.x && y > v.y + 20, "should bend south-east: {moves:?}");
    }
}

#[test]
fn a_running_vulture_turns_toward_its_target_before_it_orders_the_shot() {
    // BW: a moving Vulture's facing turns only toward where it moves
    // (`update_unit_heading`), and an attack order on a target it does not face stops it
    // to slide 57 px and turn at rest. So with its weapon ready and a Zergling in range
    // behind it, the expert moves toward the Zergling (its facing turns at 40/256 per
    // frame) and orders the attack only once it faces it.
    let map = arena();
    let mut e = expert(&map, 1);
    let mut v = unit(1, UnitType::TerranVulture, 0, 500, 500);
    v.vx = 6.4;
    let z = unit(10, UnitType::ZergZergling, 1, 400, 500);
    let cmds = act(
        &mut e,
        &map,
        0,
        std::slice::from_ref(&v),
        std::slice::from_ref(&z),
    );
    assert!(
        matches!(command_for(&cmds, 1), Some(Command::Move { x, .. }) if x < 400),
        "turns toward it by moving past it: {cmds:?}"
    );
    v.angle = std::f64::consts::PI;
    let cmds = act(&mut e, &map, 1, &[v], &[z]);
    assert_eq!(
        command_for(&cmds, 1),
        Some(Command::Attack {
            unit: 1,
            target: 10
        }),
        "facing it, fires"
    );
}
