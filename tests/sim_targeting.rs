//! How the emulator's units pick, keep and answer targets, and when their bullets land,
//! against the rules of OpenBW's engine (audit M26, M27, M29, M33, M34): acquisition
//! within the seek range with a chase, re-targeting off a target out of range, allies that
//! answer an attacker, and shots that fly.

use qsrmicro::game::{Command, UnitId, UnitType, box_distance};
use qsrmicro::sim::World;
use qsrmicro::sim::combat::Bullet;

fn step(w: &mut World, n: u32) {
    for _ in 0..n {
        w.step([&[], &[]]);
    }
}

fn gap(w: &World, a: UnitId, b: UnitId) -> i32 {
    box_distance(&w.unit(a).unwrap().bbox(), &w.unit(b).unwrap().bbox())
}

/// An idle Zergling at (300, 256) and a Medic (no weapon) `g` px of box gap east of it.
fn zergling_and_medic(g: i32) -> (World, UnitId, UnitId) {
    let mut w = World::open(1024, 512, 3);
    let z = w.spawn(1, UnitType::ZergZergling, 300, 256).unwrap();
    let m = w.spawn(0, UnitType::TerranMedic, 316 + g, 256).unwrap();
    assert_eq!(gap(&w, z, m), g);
    (w, z, m)
}

#[test]
fn an_idle_zergling_acquires_within_its_seek_range_and_chases() {
    // units.dat seek range 3 tiles: 96 px, far beyond the claws' 15 px.
    let (mut w, z, m) = zergling_and_medic(90);
    step(&mut w, 80);
    assert!(
        w.unit(m).unwrap().hp < 60,
        "the Zergling ran 90 px to its target and attacked"
    );
    let (mut w, z2, m2) = zergling_and_medic(100);
    step(&mut w, 120);
    assert_eq!(
        w.unit(m2).unwrap().hp,
        60,
        "100 px is beyond the seek range"
    );
    assert_eq!(w.unit(z2).unwrap().x, 300, "and the Zergling stays put");
    let _ = (z, m);
}

#[test]
fn an_acquired_target_out_of_weapon_range_gives_way_to_a_nearer_enemy() {
    // A Hydralisk acquires Medic A (60 px); A walks off east; Medic B stands within the
    // Hydralisk's 128 px. Once A is out of range, BW's `attack_unit_reacquire_target`
    // takes B instead of chasing A (the emulator used to chase A up to 288 px).
    let mut w = World::open(1536, 512, 4);
    let h = w.spawn(1, UnitType::ZergHydralisk, 300, 256).unwrap();
    let a = w.spawn(0, UnitType::TerranMedic, 379, 256).unwrap();
    let b = w.spawn(0, UnitType::TerranMedic, 400, 360).unwrap();
    assert_eq!(gap(&w, h, a), 60);
    assert!(gap(&w, h, b) <= 128, "B is within range: {}", gap(&w, h, b));
    step(&mut w, 30);
    assert!(w.unit(a).unwrap().hp < 60, "A, the nearer, is shot first");
    assert_eq!(w.unit(b).unwrap().hp, 60);
    let mut frames = 0;
    while w.unit(b).unwrap().hp == 60 && frames < 200 {
        w.step([
            &[Command::Move {
                unit: a,
                x: 1500,
                y: 256,
            }],
            &[],
        ]);
        frames += 1;
    }
    // A leaves the 128 px range after about 17 frames; then the next run of the order (9
    // frames) re-targets, and the spines land at once.
    assert!(frames <= 60, "B hit {frames} frames after A walked off");
}

#[test]
fn allies_near_a_unit_that_is_hit_answer_its_attacker() {
    // Three idle Zerglings; a Dragoon shoots the first from 120 px (beyond their 96 px
    // seek range). The victim and the one 74 px from it (within 96 px) come for the
    // Dragoon; the one 224 px away does not hear the call.
    let mut w = World::open(1024, 600, 5);
    let d = w.spawn(0, UnitType::ProtossDragoon, 455, 256).unwrap();
    let z1 = w.spawn(1, UnitType::ZergZergling, 600, 256).unwrap();
    let z2 = w.spawn(1, UnitType::ZergZergling, 600, 330).unwrap();
    let z3 = w.spawn(1, UnitType::ZergZergling, 600, 480).unwrap();
    assert_eq!(gap(&w, d, z1), 120);
    assert!(gap(&w, d, z2) > 96 && gap(&w, d, z3) > 96);
    w.apply(
        0,
        &Command::Attack {
            unit: d,
            target: z1,
        },
    );
    let mut hit = None;
    for f in 0..200 {
        w.step([&[], &[]]);
        if hit.is_none() && w.unit(z1).unwrap().hp < 35 {
            hit = Some(f);
            break;
        }
    }
    assert!(hit.is_some(), "the Dragoon hits the first Zergling");
    step(&mut w, 30);
    assert!(w.unit(z1).unwrap().x < 560, "the victim answers");
    assert!(w.unit(z2).unwrap().x < 560, "its neighbour helps");
    assert_eq!(w.unit(z3).unwrap().x, 600, "a Zergling 224 px away stays");
}

/// Frames from the start until a Dragoon at (300, 256) first damages a Medic `g` px east.
fn dragoon_hit_frame(g: i32) -> (u32, i32) {
    let mut w = World::open(1024, 512, 6);
    let d = w.spawn(0, UnitType::ProtossDragoon, 300, 256).unwrap();
    let m = w.spawn(1, UnitType::TerranMedic, 325 + g, 256).unwrap();
    assert_eq!(gap(&w, d, m), g);
    let centres = w.unit(m).unwrap().x - w.unit(d).unwrap().x;
    w.apply(0, &Command::Attack { unit: d, target: m });
    for f in 1..300 {
        w.step([&[], &[]]);
        if w.unit(m).unwrap().hp < 60 {
            return (f, centres);
        }
    }
    panic!("no hit at {g} px");
}

#[test]
fn a_dragoon_shot_lands_after_its_flight_time() {
    // The Phase Disruptor flies: from the same attack animation, a shot at 124 px lands
    // later than one at 4 px by the difference of their flight times (3 vs 9 frames).
    let (near, dn) = dragoon_hit_frame(4);
    let (far, df) = dragoon_hit_frame(124);
    let bullet = Bullet::of("Phase_Disruptor");
    let flight = |d: i32| bullet.flight_frames(d) as i64;
    assert!(flight(df) - flight(dn) >= 5);
    assert_eq!(
        far as i64 - near as i64,
        flight(df) - flight(dn),
        "hit at {near} (centres {dn} px) and {far} (centres {df} px)"
    );
}

#[test]
fn a_grenade_lands_frames_after_the_vulture_fires() {
    // The Fragmentation Grenade flies (about 10 frames to a target 150 px off): the
    // damage comes that long after the Vulture's cooldown starts, not in the same frame.
    let mut w = World::open(1024, 512, 7);
    let v = w.spawn(0, UnitType::TerranVulture, 300, 256).unwrap();
    let z = w.spawn(1, UnitType::ZergZergling, 480, 256).unwrap();
    w.apply(0, &Command::Attack { unit: v, target: z });
    let mut fired = None;
    let mut hit = None;
    for f in 1..400 {
        w.step([&[], &[]]);
        let cd = w.unit(v).unwrap().cooldown;
        if fired.is_none() && cd > 0 {
            fired = Some(f);
        }
        if w.unit(z).unwrap().hp < 35 {
            hit = Some(f);
            break;
        }
    }
    let (fired, hit) = (fired.expect("the Vulture fires"), hit.expect("a hit"));
    assert!(
        hit >= fired + 4,
        "the grenade flew: fired at {fired}, landed at {hit}"
    );
}
