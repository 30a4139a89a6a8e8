//! The emulator's mechanics through its public API: movement, turning, acceleration,
//! collisions, pathing, ranges, combat timing, determinism.

use qsrmicro::game::{Command, Order, UnitType, box_distance};
use qsrmicro::sim::{Scenario, World};

fn step(w: &mut World, n: u32) {
    for _ in 0..n {
        w.step([&[], &[]]);
    }
}

#[test]
fn dragoon_walks_by_the_steps_of_its_walking_animation() {
    // BW moves a Dragoon by its iscript: the Walking loop's `move 4, 6, 8, 8, 2, 2, 6,
    // 6`, one step per frame (OpenBW `opc_move`), restarted each time it sets off: 42 px
    // every 8 frames, 5.25 px/frame (BWAPI's `topSpeed` says 5.00).
    let mut w = World::open(2048, 512, 1);
    let d = w.spawn(0, UnitType::ProtossDragoon, 100, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 1900,
            y: 256,
        },
    );
    let mut waited = 0;
    while w.unit(d).unwrap().x == 100 {
        step(&mut w, 1);
        waited += 1;
        assert!(waited <= 3, "sets off within its start delay");
    }
    let steps = [4, 6, 8, 8, 2, 2, 6, 6];
    let mut x = 100;
    for (f, &s) in steps.iter().cycle().take(24).enumerate() {
        if f > 0 {
            step(&mut w, 1);
        }
        x += s;
        let u = w.unit(d).unwrap();
        assert_eq!(u.x, x, "frame {f} of the walk");
        assert_eq!(u.vx, s as f64, "frame {f}: this frame's step");
        assert_eq!(u.vy, 0.0);
    }
    assert_eq!(x - 100, 3 * 42, "three loops, 24 frames × 5.25 px");
    let s = w.unit(d).unwrap();
    assert_eq!(s.order, Order::Move);
    assert_eq!(s.order_position.map(|p| (p.x, p.y)), Some((1900, 256)));
    assert_eq!(UnitType::ProtossDragoon.data().top_speed(), 5.25);
}

#[test]
fn zergling_and_hydralisk_walk_their_loops_and_restart_them_from_rest() {
    // Their Walking loops (iscript.bin, as decoded for OpenBW's `opc_move`): Zergling
    // 2 8 9 5 6 7 2 (39 px in 7 frames, 5.57 px/frame), Hydralisk 2 2 2 6 6 6 2 (26 in
    // 7, 3.71). A unit that stops and sets off again starts its loop over.
    for (t, steps) in [
        (UnitType::ZergZergling, [2, 8, 9, 5, 6, 7, 2]),
        (UnitType::ZergHydralisk, [2, 2, 2, 6, 6, 6, 2]),
    ] {
        let mut w = World::open(2048, 512, 3);
        let z = w.spawn(0, t, 100, 256).unwrap();
        for round in 0..2 {
            let x0 = w.unit(z).unwrap().x;
            w.apply(
                0,
                &Command::Move {
                    unit: z,
                    x: 1900,
                    y: 256,
                },
            );
            let mut waited = 0;
            while w.unit(z).unwrap().x == x0 {
                step(&mut w, 1);
                waited += 1;
                assert!(waited <= 3, "{t}: sets off within its start delay");
            }
            let mut x = x0;
            for (f, &s) in steps.iter().cycle().take(10).enumerate() {
                if f > 0 {
                    step(&mut w, 1);
                }
                x += s;
                assert_eq!(w.unit(z).unwrap().x, x, "{t}, walk {round}, frame {f}");
            }
            w.apply(0, &Command::Stop { unit: z });
            step(&mut w, 3);
        }
    }
}

#[test]
fn a_player_order_makes_a_dragoon_at_rest_wait_zero_to_two_frames_before_it_sets_off() {
    // OpenBW `movement_UM_StartPath`: a unit moved by its animation script (flingy
    // movement type 2) that sets off from rest after a player's order first waits
    // `lcg_rand(51, 0, 2)` frames (`UM_UIOrderDelay`); a flingy unit (the Vulture) never
    // waits. Each of 0, 1 and 2 frames comes up over the seeds, and nothing longer.
    let mut waits = [0u32; 3];
    for seed in 0..60 {
        let mut w = World::open(2048, 512, seed);
        let d = w.spawn(0, UnitType::ProtossDragoon, 100, 256).unwrap();
        let v = w.spawn(0, UnitType::TerranVulture, 100, 400).unwrap();
        for unit in [d, v] {
            let y = w.unit(unit).unwrap().y;
            w.apply(0, &Command::Move { unit, x: 1900, y });
        }
        let mut waited = 0;
        loop {
            step(&mut w, 1);
            assert!(
                w.unit(v).unwrap().vx > 0.0,
                "seed {seed}: the Vulture sets off at once"
            );
            if w.unit(d).unwrap().vx > 0.0 {
                break;
            }
            waited += 1;
            assert!(waited <= 2, "seed {seed}: the Dragoon waited over 2 frames");
        }
        waits[waited] += 1;
    }
    assert!(
        waits.iter().all(|&k| k > 0),
        "waits of 0, 1, 2 frames: {waits:?}"
    );
}

#[test]
fn a_walking_dragoon_given_a_new_order_walks_on_without_waiting() {
    // BW takes the start delay only in `UM_StartPath`, which a unit enters from rest: a
    // new move target while it walks (`UM_NewMoveTarget`) costs no frame.
    for seed in 0..20 {
        let mut w = World::open(2048, 512, seed);
        let d = w.spawn(0, UnitType::ProtossDragoon, 100, 256).unwrap();
        let go = |w: &mut World, x| w.apply(0, &Command::Move { unit: d, x, y: 256 });
        go(&mut w, 1900);
        step(&mut w, 10);
        assert!(w.unit(d).unwrap().vx > 0.0, "seed {seed}: walking");
        go(&mut w, 1800);
        for f in 0..5 {
            step(&mut w, 1);
            assert!(
                w.unit(d).unwrap().vx > 0.0,
                "seed {seed}: frame {f} after the order"
            );
        }
    }
}

#[test]
fn dragoon_turns_before_walking_back() {
    // A Dragoon faces east (player 0 starts facing east); sent west it turns in place at
    // 40/256 circle per frame (its full turn rate: OpenBW halves the turn rate only for
    // units that are not moved by their animation script) before walking.
    let mut w = World::open(1024, 512, 1);
    let d = w.spawn(0, UnitType::ProtossDragoon, 500, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 100,
            y: 256,
        },
    );
    step(&mut w, 1);
    let s = w.unit(d).unwrap();
    let per_frame = 40.0 * std::f64::consts::TAU / 256.0;
    assert!(
        (s.angle - per_frame).abs() < 1e-9
            || (s.angle - (std::f64::consts::TAU - per_frame)).abs() < 1e-9,
        "{}",
        s.angle
    );
    assert_eq!(s.x, 500, "no step while facing away");
    step(&mut w, 1);
    assert_eq!(
        w.unit(d).unwrap().x,
        500,
        "still turning after 2 frames (80/256 turned, 128 needed; it walks within 32)"
    );
    step(&mut w, 3);
    let s = w.unit(d).unwrap();
    assert!(
        s.x < 500 && s.vx < 0.0,
        "walking west after the turn: {s:?}"
    );
}

#[test]
fn vulture_accelerates_and_slides_to_a_halt() {
    let mut w = World::open(4096, 512, 1);
    let v = w.spawn(0, UnitType::TerranVulture, 100, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: v,
            x: 4000,
            y: 256,
        },
    );
    let mut frames_to_top = None;
    for f in 1..=40 {
        step(&mut w, 1);
        if frames_to_top.is_none() && w.unit(v).unwrap().vx >= 6.39 {
            frames_to_top = Some(f);
        }
    }
    // Acceleration 100/256 px per frame²: 1638 / 100 ≈ 16.4 frames to 6.40 px/frame.
    let f = frames_to_top.expect("reaches top speed");
    assert!((16..=18).contains(&f), "{f} frames to top speed");
    let x0 = w.unit(v).unwrap().x;
    w.apply(0, &Command::Stop { unit: v });
    step(&mut w, 30);
    let s = w.unit(v).unwrap();
    assert_eq!(s.vx, 0.0, "halted");
    let slide = s.x - x0;
    // OpenBW `stop_flingy`: the move target goes one halt distance (14569/256 ≈ 57 px)
    // ahead and the Vulture slides there (`update_current_speed_towards_waypoint`).
    assert!((55..=58).contains(&slide), "slid {slide} px");
    // A Dragoon (acceleration 1) stops at once.
    let d = w.spawn(0, UnitType::ProtossDragoon, 100, 400).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 4000,
            y: 400,
        },
    );
    step(&mut w, 10);
    let x0 = w.unit(d).unwrap().x;
    w.apply(0, &Command::Stop { unit: d });
    step(&mut w, 5);
    assert_eq!(w.unit(d).unwrap().x, x0);
}

#[test]
fn ground_units_never_overlap_while_pushing_into_one_point() {
    let mut w = World::open(640, 640, 3);
    let mut ids = Vec::new();
    for i in 0..12 {
        let (x, y) = (60 + (i % 4) * 170, 60 + (i / 4) * 250);
        let t = if i % 3 == 0 {
            UnitType::ProtossDragoon
        } else {
            UnitType::ZergZergling
        };
        ids.push(w.spawn(0, t, x, y).unwrap());
    }
    for &id in &ids {
        let p = w.unit(id).unwrap().player;
        w.apply(
            p,
            &Command::Move {
                unit: id,
                x: 320,
                y: 320,
            },
        );
    }
    for _ in 0..300 {
        step(&mut w, 1);
        let states: Vec<_> = ids.iter().map(|&i| w.unit(i).unwrap()).collect();
        for (a, sa) in states.iter().enumerate() {
            for sb in &states[a + 1..] {
                assert!(
                    !sa.bbox().intersects(&sb.bbox()),
                    "frame {}: {sa:?} and {sb:?} overlap",
                    w.frame()
                );
            }
        }
    }
    // They crowd around the point rather than stand where they started.
    let near = ids
        .iter()
        .filter(|&&i| {
            let s = w.unit(i).unwrap();
            (s.x - 320).abs() + (s.y - 320).abs() < 160
        })
        .count();
    assert!(near >= 10, "{near} of 12 near the goal");
}

const WALL_MAP: &str = r#"{
    "name": "wall", "width": 640, "height": 480,
    "walls": [{"left": 304, "top": 0, "right": 335, "bottom": 199},
              {"left": 304, "top": 264, "right": 335, "bottom": 479}],
    "players": [{"units": []}, {"units": []}],
    "opponent": "builtin", "scoring": "kills", "end": {"frame_limit": 10}
}"#;

#[test]
fn units_route_through_a_corridor_gap_around_a_wall() {
    let s = Scenario::from_json(WALL_MAP, "wall").unwrap();
    let ep = qsrmicro::sim::Episode::new(&s, 1);
    let mut w = ep.world().clone();
    let d = w.spawn(0, UnitType::ProtossDragoon, 100, 80).unwrap();
    let z = w.spawn(0, UnitType::ZergZergling, 100, 400).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 540,
            y: 80,
        },
    );
    w.apply(
        0,
        &Command::Move {
            unit: z,
            x: 540,
            y: 400,
        },
    );
    let mut crossed = [false; 2];
    for _ in 0..400 {
        step(&mut w, 1);
        for (k, id) in [d, z].into_iter().enumerate() {
            let s = w.unit(id).unwrap();
            assert!(
                s.bbox().right < 304
                    || s.bbox().left > 335
                    || (s.bbox().top >= 200 && s.bbox().bottom < 264),
                "inside the wall: {s:?}"
            );
            if (304..=335).contains(&s.x) {
                crossed[k] = true;
            }
        }
    }
    assert_eq!(crossed, [true, true]);
    for (id, y) in [(d, 80), (z, 400)] {
        let s = w.unit(id).unwrap();
        assert!((s.x - 540).abs() <= 8 && (s.y - y).abs() <= 8, "{s:?}");
        assert_eq!(s.order, Order::Idle, "arrived");
    }
    assert!(w.stats().path_searches >= 2);
}

/// A Hydralisk (player 1) and a Dragoon (player 0) whose boxes are `gap` px apart.
fn duel(gap: i32) -> (World, u32, u32) {
    let mut w = World::open(1024, 512, 5);
    let d = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    // Dragoon right edge 316, Hydralisk left extent 10: gap = hx − 10 − 317.
    let h = w.spawn(1, UnitType::ZergHydralisk, 327 + gap, 256).unwrap();
    let (a, b) = (w.unit(d).unwrap().bbox(), w.unit(h).unwrap().bbox());
    assert_eq!(box_distance(&a, &b), gap);
    (w, d, h)
}

#[test]
fn idle_units_fire_within_weapon_range_between_boxes() {
    let (mut w, d, h) = duel(128);
    step(&mut w, 20);
    assert!(
        w.unit(d).unwrap().shields < 80,
        "Hydralisk (range 128) hits at 128 px"
    );
    assert!(
        w.unit(h).unwrap().hp < 80,
        "Dragoon (range 128) hits at 128 px"
    );
    let (mut w, d, h) = duel(129);
    step(&mut w, 60);
    assert_eq!(w.unit(d).unwrap().shields, 80, "out of range at 129 px");
    assert_eq!(w.unit(h).unwrap().hp, 80);
    assert_eq!(w.unit(d).unwrap().order, Order::Idle);
}

#[test]
fn hydralisk_needs_twenty_hits_and_cooldown_jitters_within_bounds() {
    // The Dragoon is told every frame to move to where it stands (a Move order ignores
    // enemies), so it never shoots back; the Hydralisk attacks it.
    let mut w = World::open(1024, 512, 11);
    let d = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    let h = w.spawn(1, UnitType::ZergHydralisk, 400, 256).unwrap();
    w.apply(1, &Command::Attack { unit: h, target: d });
    let mut last = (w.unit(d).unwrap().hp, w.unit(d).unwrap().shields);
    let mut hits = Vec::new();
    for _ in 0..2000 {
        w.step([
            &[Command::Move {
                unit: d,
                x: 300,
                y: 256,
            }],
            &[],
        ]);
        let s = w.unit(d).unwrap();
        let now = (s.hp, s.shields);
        if now.0 + now.1 < last.0 + last.1 {
            hits.push((w.frame(), last.0 - now.0, last.1 - now.1));
        }
        last = now;
        if s.hp == 0 {
            break;
        }
    }
    assert_eq!(w.unit(d).unwrap().hp, 0, "the Dragoon dies");
    // 80 shields / 10 = 8 hits, then 9 per hit on 100 hp = 12 hits; shield regeneration
    // (7/256 per frame) between the hits may add one.
    assert!(
        (20..=21).contains(&hits.len()),
        "{} hits: {hits:?}",
        hits.len()
    );
    // Shields and hit points are reported rounded up, so a hit on regenerated shields
    // can read 9 or 11.
    assert!(
        hits[..8]
            .iter()
            .all(|&(_, hp, sh)| hp == 0 && (9..=11).contains(&sh)),
        "{hits:?}"
    );
    let on_hp: Vec<_> = hits[8..].iter().filter(|h| h.2 == 0).collect();
    assert!(on_hp.len() >= 8, "{hits:?}");
    assert!(
        on_hp[..on_hp.len() - 1].iter().all(|h| h.1 == 9),
        "9 per hit on hp: {hits:?}"
    );
    // Between shots: cooldown 15 + jitter −1..+2 (the cooldown starts with the attack, as
    // in BW, so the repeat animation does not add to it).
    let gaps: Vec<u32> = hits.windows(2).map(|p| p[1].0 - p[0].0).collect();
    assert!(gaps.iter().all(|g| (14..=17).contains(g)), "{gaps:?}");
    let distinct: std::collections::BTreeSet<_> = gaps.iter().collect();
    assert!(distinct.len() >= 2, "jitter varies: {gaps:?}");
    assert_eq!(w.score(1).kills, 1);
    assert_eq!(w.score(0).losses, 1);
}

#[test]
fn a_new_order_inside_the_attack_animation_cancels_the_shot() {
    // Dragoon first attack: 7 frames of animation before the damage.
    let (mut w, d, h) = duel(100);
    w.apply(0, &Command::Attack { unit: d, target: h });
    let mut frames = 0;
    while !w.unit(d).unwrap().attacking {
        step(&mut w, 1);
        frames += 1;
        assert!(frames < 30);
    }
    for _ in 0..5 {
        step(&mut w, 1);
    }
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 100,
            y: 256,
        },
    );
    step(&mut w, 10);
    assert_eq!(w.unit(h).unwrap().hp, 80, "the shot was cancelled");
    let s = w.unit(d).unwrap();
    assert!(!s.attacking);
    // The cooldown started with the attack 16 frames ago (30 + jitter): still running.
    assert!((12..=16).contains(&s.cooldown), "cooldown {}", s.cooldown);
}

#[test]
fn a_one_frame_attack_fires_even_when_a_new_order_follows_at_once() {
    // The Vulture's grenade leaves in the frame the attack starts (animation 1): an order
    // on the next frame cannot cancel it.
    let mut w = World::open(1024, 512, 1);
    let v = w.spawn(0, UnitType::TerranVulture, 300, 256).unwrap();
    let z = w.spawn(1, UnitType::ZergZergling, 420, 256).unwrap();
    w.apply(0, &Command::Attack { unit: v, target: z });
    let mut frames = 0;
    while !w.unit(v).unwrap().attacking {
        step(&mut w, 1);
        frames += 1;
        assert!(frames < 30);
    }
    w.apply(
        0,
        &Command::Move {
            unit: v,
            x: 100,
            y: 256,
        },
    );
    // The grenade flies about 4 frames to a Zergling 120 px off (Bullet::flight_frames).
    step(&mut w, 8);
    assert_eq!(w.unit(z).unwrap().hp, 15, "35 - 20: the grenade landed");
}

#[test]
fn commands_for_foreign_or_dead_units_are_ignored_and_counted() {
    let (mut w, d, h) = duel(300);
    w.apply(
        1,
        &Command::Move {
            unit: d,
            x: 0,
            y: 0,
        },
    );
    w.apply(
        0,
        &Command::Attack {
            unit: d,
            target: 999,
        },
    );
    w.apply(0, &Command::Stop { unit: 12345 });
    assert_eq!(w.stats().ignored_commands, 3);
    assert_eq!(w.unit(d).unwrap().order, Order::Idle);
    let _ = h;
}

#[test]
fn zerg_regenerates_hit_points_and_protoss_shields() {
    let (mut w, d, h) = duel(100);
    step(&mut w, 40);
    // Separate them and let them heal (from when the shots still in flight have landed).
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 40,
            y: 256,
        },
    );
    w.apply(
        1,
        &Command::Move {
            unit: h,
            x: 1000,
            y: 256,
        },
    );
    step(&mut w, 20);
    let (s0, h0) = (w.unit(d).unwrap(), w.unit(h).unwrap());
    step(&mut w, 256);
    let (s1, h1) = (w.unit(d).unwrap(), w.unit(h).unwrap());
    assert!(
        s1.shields >= (s0.shields + 6).min(80),
        "{} → {}",
        s0.shields,
        s1.shields
    );
    assert_eq!(s1.hp, s0.hp, "Protoss hit points do not regenerate");
    assert!(h1.hp >= (h0.hp + 3).min(80), "{} → {}", h0.hp, h1.hp);
}

#[test]
fn attack_move_engages_what_it_meets_and_move_ignores_it() {
    let mut w = World::open(1536, 512, 2);
    let d = w.spawn(0, UnitType::ProtossDragoon, 100, 256).unwrap();
    let z = w.spawn(1, UnitType::ZergZergling, 700, 256).unwrap();
    w.apply(1, &Command::Stop { unit: z });
    w.apply(
        0,
        &Command::AttackMove {
            unit: d,
            x: 1400,
            y: 256,
        },
    );
    step(&mut w, 200);
    assert_eq!(
        w.unit(z).unwrap().hp,
        0,
        "attack-move kills the Zergling on the way"
    );
    assert_eq!(w.score(0).kills, 1);
    let mut w = World::open(1536, 512, 2);
    let d = w.spawn(0, UnitType::ProtossDragoon, 100, 200).unwrap();
    let z = w.spawn(1, UnitType::ZergZergling, 700, 300).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: d,
            x: 1400,
            y: 200,
        },
    );
    step(&mut w, 120);
    assert_eq!(w.unit(z).unwrap().hp, 35, "a move order ignores enemies");
}

#[test]
fn two_units_walking_head_on_get_past_each_other() {
    let mut w = World::open(1024, 512, 4);
    let a = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    let b = w.spawn(0, UnitType::ProtossDragoon, 700, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: a,
            x: 700,
            y: 256,
        },
    );
    w.apply(
        0,
        &Command::Move {
            unit: b,
            x: 300,
            y: 256,
        },
    );
    step(&mut w, 300);
    let (sa, sb) = (w.unit(a).unwrap(), w.unit(b).unwrap());
    assert!(sa.x >= 650 && sb.x <= 350, "{sa:?} {sb:?}");
    assert!(!sa.bbox().intersects(&sb.bbox()));
}

#[test]
fn archon_splash_hits_neighbours_by_radius() {
    // Psionic Shockwave: 30 damage, splash 3/15/30 px (100/50/25 %).
    let mut w = World::open(1024, 512, 6);
    let a = w.spawn(0, UnitType::ProtossArchon, 300, 256).unwrap();
    let z1 = w.spawn(1, UnitType::ZergZergling, 370, 256).unwrap();
    let z2 = w.spawn(1, UnitType::ZergZergling, 370, 273).unwrap(); // 17 px: outer ring
    let z3 = w.spawn(1, UnitType::ZergZergling, 370, 320).unwrap(); // 64 px: untouched
    w.apply(
        0,
        &Command::Attack {
            unit: a,
            target: z1,
        },
    );
    for _ in 0..4 {
        step(&mut w, 1);
        if w.unit(z1).unwrap().hp < 35 {
            break;
        }
    }
    // Hit points are reported rounded up (as BWAPI does) and Zerg regenerate 4/256 per
    // frame, so 35 − 30 shows as 5 or 6.
    assert!(
        (5..=6).contains(&w.unit(z1).unwrap().hp),
        "30 on the target"
    );
    assert_eq!(w.unit(z2).unwrap().hp, 28, "25 % (7.5) at 17 px");
    assert_eq!(w.unit(z3).unwrap().hp, 35);
}

#[test]
fn vulture_slides_to_its_halt_point_facing_forward_then_turns_and_fires_behind_it() {
    // BW (OpenBW `attack_unit_move_in_range` → `stop_unit` → `stop_flingy`): an Attack on
    // a target in range stops a running Vulture, which slides to a point one halt distance
    // (14569/256 ≈ 57 px) ahead. While it moves, `update_unit_heading` turns its facing
    // only toward that point, straight ahead; only at rest does it turn to the target
    // (40/256 per frame), and `unit_can_fire_weapon` refuses to fire until the target is
    // within the weapon's attack angle. So a Vulture running east fires at a Zergling
    // behind it only after the slide and a turn of 128 − 16 = 112/256 (3 frames).
    let mut w = World::open(4096, 512, 1);
    let v = w.spawn(0, UnitType::TerranVulture, 300, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: v,
            x: 4000,
            y: 256,
        },
    );
    step(&mut w, 30);
    let s = w.unit(v).unwrap();
    assert!(s.vx >= 6.39, "top speed east: {s:?}");
    let z = w.spawn(1, UnitType::ZergZergling, s.x - 120, 256).unwrap();
    let x0 = s.x;
    w.apply(0, &Command::Attack { unit: v, target: z });
    let mut came_to_rest = None;
    let mut fired_at = None;
    for f in 1..=40 {
        step(&mut w, 1);
        let s = w.unit(v).unwrap();
        if came_to_rest.is_none() {
            if s.vx == 0.0 {
                came_to_rest = Some((f, s.x - x0));
            } else {
                // Sliding: still facing east (the way it travels), not the Zergling.
                assert!(s.angle.abs() < 0.01, "faces forward while sliding: {s:?}");
            }
        }
        // It fires when its cooldown starts (the grenade then flies about 10 frames).
        if fired_at.is_none() && s.cooldown > 0 {
            fired_at = Some(f);
        }
    }
    let (rest, slid) = came_to_rest.expect("comes to rest");
    assert!(
        (55..=58).contains(&slid),
        "slid {slid} px, BW's halt distance is 57"
    );
    assert!((12..=16).contains(&rest), "at rest after {rest} frames");
    let f = fired_at.expect("the Vulture fires");
    assert!(
        f >= rest + 3 && f <= rest + 4,
        "fired {f} frames after the order, at rest after {rest}: a 3-frame turn first"
    );
}

#[test]
fn a_vulture_at_rest_sets_off_along_its_old_direction_of_travel() {
    // OpenBW `set_desired_velocity_direction`: the velocity direction keeps its value at
    // rest and turns at half the turn rate (20/256 per frame) from there when the unit
    // sets off; it does not snap to the facing.
    let mut w = World::open(4096, 1024, 1);
    let v = w.spawn(0, UnitType::TerranVulture, 2000, 512).unwrap();
    // A Zergling behind it (west): the Vulture at rest turns its facing west to fire,
    // its direction of travel turns only half as fast.
    let z = w.spawn(1, UnitType::ZergZergling, 1880, 512).unwrap();
    w.apply(0, &Command::Attack { unit: v, target: z });
    step(&mut w, 3);
    let s = w.unit(v).unwrap();
    assert!(
        s.angle.abs() > 2.0,
        "faces west after 3 frames at 40/256: {s:?}"
    );
    // Meanwhile its facing turned 3 × 40 = 120/256 through north (to 136/256, 0 = east,
    // clockwise) and its direction of travel only 3 × 20 = 60/256 (to 196/256, just
    // past north). Now it runs north (192/256): its first step heads along the old
    // direction of travel turned by 4/256, straight north, and not from the facing,
    // which would give 156/256 (west-north-west).
    w.apply(
        0,
        &Command::Move {
            unit: v,
            x: 2000,
            y: 0,
        },
    );
    w.apply(1, &Command::Stop { unit: z });
    step(&mut w, 1);
    let s = w.unit(v).unwrap();
    assert!(s.vy < 0.0 && s.vx.abs() < 0.01, "sets off north: {s:?}");
}

#[test]
fn zergling_turns_at_its_full_turn_rate() {
    // Movement by animation (flingy.dat type 2): no halving, 27/256 circle per frame.
    let mut w = World::open(1024, 512, 1);
    let z = w.spawn(0, UnitType::ZergZergling, 500, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: z,
            x: 500,
            y: 500,
        },
    );
    step(&mut w, 1);
    let a = w.unit(z).unwrap().angle;
    let per_frame = 27.0 * std::f64::consts::TAU / 256.0;
    assert!((a - per_frame).abs() < 1e-9, "{a}");
}

#[test]
fn a_unit_behind_a_slower_walking_unit_waits_in_line_instead_of_veering_round() {
    // OpenBW `movement_UM_FixCollision` / `movement_UM_WaitFree`: a unit blocked by one
    // that walks on ahead of it waits at rest until the way is free, then follows; it
    // slides or repaths only round units at rest or held up themselves, or after 25
    // blocked frames (the counter falls back to 2 each frame it moves).
    let mut w = World::open(1600, 512, 3);
    let slow = w.spawn(0, UnitType::ZergHydralisk, 340, 256).unwrap();
    let fast = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    for unit in [slow, fast] {
        w.apply(
            0,
            &Command::Move {
                unit,
                x: 1500,
                y: 256,
            },
        );
    }
    let mut waited = 0;
    let mut last_x = w.unit(fast).unwrap().x;
    for _ in 0..150 {
        step(&mut w, 1);
        let (s, f) = (w.unit(slow).unwrap(), w.unit(fast).unwrap());
        assert_eq!(f.y, 256, "stays in line behind the Hydralisk: {f:?}");
        assert!(f.x < s.x, "never gets past it: {f:?} {s:?}");
        if f.x == last_x && f.x > 300 {
            waited += 1;
        }
        last_x = f.x;
    }
    let (s, f) = (w.unit(slow).unwrap(), w.unit(fast).unwrap());
    assert!(
        waited >= 10,
        "the Dragoon (5.25 px a frame) waited behind the Hydralisk (3.71): {waited} frames"
    );
    assert!(f.x >= s.x - 48, "and followed it closely: {f:?} {s:?}");
}

#[test]
fn a_unit_whose_goal_a_standing_unit_covers_ends_its_move_on_contact() {
    // OpenBW `movement_UM_FixCollision`, state 2: blocked by a unit at rest on the goal
    // (its box meets the mover's box placed at the goal), the move ends where the mover
    // is, at once (`set_unit_immovable`, then `UM_AtMoveTarget`).
    let mut w = World::open(1024, 512, 5);
    let sitter = w.spawn(0, UnitType::ProtossDragoon, 600, 256).unwrap();
    let walker = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: walker,
            x: 600,
            y: 256,
        },
    );
    let mut prev = w.unit(walker).unwrap();
    for _ in 0..200 {
        step(&mut w, 1);
        let now = w.unit(walker).unwrap();
        if now.x == prev.x && now.x > 300 {
            // The first frame it could not step.
            assert_eq!(
                now.order,
                Order::Idle,
                "the move ended on the first blocked frame: {now:?}"
            );
            let s = w.unit(sitter).unwrap();
            assert!(
                box_distance(&now.bbox(), &s.bbox()) <= 6,
                "at the sitter: {now:?} {s:?}"
            );
            return;
        }
        assert_eq!(now.order, Order::Move, "walking until then: {now:?}");
        prev = now;
    }
    panic!("the walker never gave up its move: {:?}", w.unit(walker));
}

#[test]
fn a_boxed_in_unit_walks_on_once_the_unit_blocking_it_leaves() {
    // A Dragoon ringed by eight others, their boxes touching its own, stays put; when the one in its way walks off, it
    // follows on the next frames (a blocked unit's search is skipped only while the units
    // that blocked it have not moved).
    let mut w = World::open(1024, 512, 1);
    let (cx, cy) = (300, 256);
    let me = w.spawn(0, UnitType::ProtossDragoon, cx, cy).unwrap();
    let mut east = 0;
    for (dx, dy) in [
        (-1, -1),
        (0, -1),
        (1, -1),
        (-1, 0),
        (1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
    ] {
        let id = w.spawn(0, UnitType::ProtossDragoon, cx + 32 * dx, cy + 32 * dy);
        let id = id.expect("ring spot free");
        assert_eq!(
            w.unit(id).map(|s| (s.x, s.y)),
            Some((cx + 32 * dx, cy + 32 * dy))
        );
        if (dx, dy) == (1, 0) {
            east = id;
        }
    }
    let go = |unit, x| Command::Move { unit, x, y: cy };
    w.apply(0, &go(me, 900));
    step(&mut w, 12);
    let s = w.unit(me).unwrap();
    assert_eq!((s.x, s.y), (cx, cy), "boxed in: no step is free");
    assert_eq!(s.order, Order::Move, "still trying");
    w.apply(0, &go(east, 1000));
    step(&mut w, 20);
    let s = w.unit(me).unwrap();
    assert!(
        s.x >= cx + 40,
        "walks on behind the leaving unit: x {}",
        s.x
    );
}

#[test]
fn a_unit_on_hold_position_fires_at_what_comes_in_range_and_never_chases() {
    // OpenBW `order_HoldPosition`: stop, then `try_attack_something` within weapon range;
    // a held unit never walks after a target, not even one that shoots it from out of
    // its own range.
    let mut w = World::open(2048, 512, 1);
    let z = w.spawn(0, UnitType::ProtossZealot, 1000, 256).unwrap();
    w.apply(0, &Command::Hold { unit: z });
    assert_eq!(w.unit(z).unwrap().order, Order::Hold);
    let h = w.spawn(1, UnitType::ZergHydralisk, 1140, 256).unwrap();
    w.apply(1, &Command::Attack { unit: h, target: z });
    step(&mut w, 60);
    let s = w.unit(z).unwrap();
    assert!(s.shields < 60, "the Hydralisk hits it from 128 px: {s:?}");
    assert_eq!((s.x, s.y), (1000, 256), "held in place");
    assert_eq!(s.order, Order::Hold);
    // A Zergling that walks up into the Zealot's 15 px range is cut down.
    let mut w = World::open(2048, 512, 1);
    let z = w.spawn(0, UnitType::ProtossZealot, 1000, 256).unwrap();
    w.apply(0, &Command::Hold { unit: z });
    let l = w.spawn(1, UnitType::ZergZergling, 1200, 256).unwrap();
    w.apply(1, &Command::Attack { unit: l, target: z });
    step(&mut w, 120);
    assert!(w.unit(l).is_some_and(|l| l.hp < 35), "hit the Zergling");
    assert_eq!(w.unit(z).unwrap().x, 1000, "without a step");
}

#[test]
fn a_patrolling_unit_walks_to_its_point_and_back_and_engages_what_it_meets() {
    // OpenBW `order_Patrol`: attack-move to the point (`attack_move_movement`), and at
    // the point patrol back to where the order was given.
    let mut w = World::open(2048, 512, 1);
    let d = w.spawn(0, UnitType::ProtossDragoon, 200, 256).unwrap();
    w.apply(
        0,
        &Command::Patrol {
            unit: d,
            x: 500,
            y: 256,
        },
    );
    step(&mut w, 70);
    let s = w.unit(d).unwrap();
    assert_eq!(s.order, Order::Patrol);
    assert_eq!(
        s.order_position.map(|p| (p.x, p.y)),
        Some((200, 256)),
        "at the patrol point it heads back: {s:?}"
    );
    // Back at the start (300 px at 5 px/frame and a half-turn) it turns round again.
    let mut min_x = i32::MAX;
    for _ in 0..70 {
        step(&mut w, 1);
        min_x = min_x.min(w.unit(d).unwrap().x);
    }
    let s = w.unit(d).unwrap();
    assert_eq!(s.order_position.map(|p| (p.x, p.y)), Some((500, 256)));
    assert!(min_x <= 201, "came back to the start: {min_x}");
    // An enemy on the way is engaged, then the patrol goes on.
    let z = w.spawn(1, UnitType::ZergZergling, 420, 256).unwrap();
    w.apply(1, &Command::Hold { unit: z });
    step(&mut w, 200);
    assert!(
        w.unit(z)
            .is_some_and(|z| !z.visible || z.hp == 0 || z.hp < 35)
            || w.unit(z).is_none()
    );
    assert_eq!(w.score(0).kills, 1, "the Zergling on the way is killed");
    assert_eq!(
        w.unit(d).unwrap().order,
        Order::Patrol,
        "and the patrol goes on"
    );
}

#[test]
fn ground_weapons_never_hit_flyers() {
    // BW (OpenBW `unit_target_weapon`: a flying target needs an air weapon): a Zealot's
    // Psi Blades cannot hit a Mutalisk, so its attack order is dropped and the Mutalisk
    // takes no damage; a Hydralisk's Needle Spines hit air and ground.
    let mut w = World::open(1024, 512, 1);
    let z = w.spawn(0, UnitType::ProtossZealot, 500, 256).unwrap();
    let m = w.spawn(1, UnitType::ZergMutalisk, 520, 256).unwrap();
    w.apply(1, &Command::Hold { unit: m });
    w.apply(0, &Command::Attack { unit: z, target: m });
    step(&mut w, 60);
    assert_eq!(w.unit(m).unwrap().hp, 120, "untouched by the Zealot");
    assert_ne!(
        w.unit(z).unwrap().order,
        Order::AttackUnit,
        "the order is dropped"
    );
    let h = w.spawn(0, UnitType::ZergHydralisk, 500, 330).unwrap();
    w.apply(0, &Command::Attack { unit: h, target: m });
    step(&mut w, 60);
    assert!(w.unit(m).unwrap().hp < 120, "the Hydralisk hits it");
}

#[test]
fn the_firebats_splash_hurts_enemies_near_its_target_and_spares_friends() {
    // Flame Thrower: explosion type Enemy_Splash (BWAPI WeaponType; OpenBW
    // `bullet_deal_splash_damage` skips the attacker's own units for it), radii 15/20/25.
    let mut w = World::open(1024, 512, 1);
    let f = w.spawn(0, UnitType::TerranFirebat, 500, 256).unwrap();
    let target = w.spawn(1, UnitType::ZergZergling, 530, 256).unwrap();
    let enemy = w.spawn(1, UnitType::ZergZergling, 540, 268).unwrap();
    let friend = w.spawn(0, UnitType::TerranMarine, 532, 240).unwrap();
    // The Zerglings are told to stay where they are (a Move order ignores enemies), so
    // that only the flames can hurt the Marine.
    for (u, x, y) in [(target, 530, 256), (enemy, 540, 268)] {
        w.apply(1, &Command::Move { unit: u, x, y });
    }
    w.apply(0, &Command::Hold { unit: friend });
    w.apply(0, &Command::Attack { unit: f, target });
    let mut hurt_enemy = false;
    for _ in 0..30 {
        // Told again every frame: a finished move would leave them idle, and idle
        // Zerglings acquire (and claw) the Marine 96 px around.
        let stay = [(target, 530, 256), (enemy, 540, 268)].map(|(unit, x, y)| Command::Move {
            unit,
            x,
            y,
        });
        w.step([&[], &stay]);
        if w.unit(target).unwrap().hp < 35 {
            hurt_enemy = w.unit(enemy).unwrap().hp < 35;
            break;
        }
    }
    assert!(w.unit(target).unwrap().hp < 35, "the target is hit");
    assert!(hurt_enemy, "the Zergling beside it takes splash");
    assert_eq!(
        w.unit(friend).unwrap().hp,
        40,
        "the Marine beside it is spared"
    );
}

#[test]
fn a_units_order_runs_every_ninth_frame_so_a_chaser_stops_up_to_eight_frames_late() {
    // OpenBW `execute_main_order`: the main order runs when `order_process_timer` is 0,
    // which then restarts at 8. A Hydralisk walking up to a held Zealot notices it is in
    // range only when its order runs, so it stops anywhere up to 8 frames (8 frames of its 3.71 px/frame walk)
    // inside its 128 px range, not within one frame's walk of it.
    let overshoots: Vec<i32> = (0..9)
        .map(|k| {
            let gap = hydralisk_stopping_gap(700 + 4 * k, false);
            assert!(gap <= 128, "stops in range: {gap}");
            128 - gap
        })
        .collect();
    let (lo, hi) = (
        *overshoots.iter().min().unwrap(),
        *overshoots.iter().max().unwrap(),
    );
    assert!(hi <= 9 * 4, "at most 8 frames late: {overshoots:?}");
    assert!(
        hi > 12,
        "a stop can come several frames late: {overshoots:?}"
    );
    assert!(lo < hi, "how late depends on the phase: {overshoots:?}");
}

#[test]
fn an_attack_order_given_again_runs_at_once_so_the_chaser_stops_on_entering_range() {
    // OpenBW `activate_next_order`: a new order sets `order_process_timer` to 0, so the
    // same attack order given again runs on the next frame. Told again each frame once in
    // range, the Hydralisk of the test above stops within a frame's walk of its range,
    // whatever the phase of its order timer (what the realisation's `nudge` relies on).
    for start in (0..9).map(|k| 700 + 4 * k) {
        let gap = hydralisk_stopping_gap(start, true);
        assert!(
            (128 - 12..=128).contains(&gap),
            "start {start}: stops within a frame or two of entering range: gap {gap}"
        );
    }
}

/// A Hydralisk spawned at x = `start` attacks a held Zealot at x = 300 (y 256 both) and
/// walks up to it; the box gap where it stops to fire, pixels. With `reissue` its attack
/// order is given again on every frame it starts within its 128 px range.
fn hydralisk_stopping_gap(start: i32, reissue: bool) -> i32 {
    let mut w = World::open(2048, 512, 1);
    let z = w.spawn(0, UnitType::ProtossZealot, 300, 256).unwrap();
    w.apply(0, &Command::Hold { unit: z });
    let h = w.spawn(1, UnitType::ZergHydralisk, start, 256).unwrap();
    let attack = [Command::Attack { unit: h, target: z }];
    w.apply(1, &attack[0]);
    for _ in 0..200 {
        let gap = box_distance(&w.unit(z).unwrap().bbox(), &w.unit(h).unwrap().bbox());
        let again: &[Command] = if reissue && gap <= 128 { &attack } else { &[] };
        w.step([&[], again]);
        let s = w.unit(h).unwrap();
        if s.vx == 0.0 && s.vy == 0.0 && s.x < start {
            return box_distance(&w.unit(z).unwrap().bbox(), &s.bbox());
        }
    }
    panic!("the Hydralisk from x = {start} never stops to fire");
}

#[test]
fn a_chasing_unit_re_aims_at_its_target_at_most_every_fifteen_frames() {
    // OpenBW `try_follow_unit` / `set_unit_move_target`: a chase's move target follows the
    // target only when `move_target_timer` (15) has run out, so a Zergling runs toward
    // where a Vulture crossing in front of it was, changing course in steps.
    let mut w = World::open(2048, 2048, 1);
    let v = w.spawn(0, UnitType::TerranVulture, 1000, 200).unwrap();
    w.apply(
        0,
        &Command::Move {
            unit: v,
            x: 1000,
            y: 1900,
        },
    );
    let l = w.spawn(1, UnitType::ZergZergling, 1500, 1000).unwrap();
    w.apply(1, &Command::Attack { unit: l, target: v });
    step(&mut w, 10);
    let mut angle = w.unit(l).unwrap().angle;
    let mut changes = Vec::new();
    for f in 10..130 {
        w.step([&[], &[]]);
        let a = w.unit(l).unwrap().angle;
        // A step of one direction (1/256 circle) either way is the heading to the same
        // aim point rounded from a new position, not a new aim.
        let turned = (a - angle)
            .abs()
            .min(std::f64::consts::TAU - (a - angle).abs());
        if turned > 1.5 * std::f64::consts::TAU / 256.0 {
            changes.push(f);
        }
        angle = a;
    }
    // Course changes come in bursts (a re-aim, then a turn of a frame or two) at least
    // 15 frames apart.
    let starts: Vec<u32> = changes
        .iter()
        .enumerate()
        .filter(|&(k, &f)| k == 0 || f > changes[k - 1] + 3)
        .map(|(_, &f)| f)
        .collect();
    assert!(starts.len() >= 3, "it follows the Vulture: {changes:?}");
    assert!(
        starts.windows(2).all(|p| p[1] - p[0] >= 15),
        "re-aims at least 15 frames apart: {changes:?}"
    );
}
