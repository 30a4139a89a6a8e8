//! The reach, timing, landmark, shields and health-comparison calculi: their relations in concrete scenes
//! (a Vulture kiting Zerglings, Dragoons regenerating shields), their place in the
//! perspective's layout, the monotonicity a user relies on (farther never reaches more,
//! more cooldown is never readier, more shields never a lower bin), and that model files
//! written before them load with them off.

use proptest::prelude::*;
use qsrmicro::game::{MapInfo, Observation, Rect, Region, UnitState, UnitType, box_distance};
use qsrmicro::qsr::perspective::weapon_range;
use qsrmicro::qsr::{
    Calculi, Config, LandmarkConfig, Perspective, PerspectiveBuf, ReachConfig, ShieldBins,
    StarConfig, TimingConfig, reach, timing,
};
use std::sync::Arc;

fn map() -> Arc<MapInfo> {
    let mut m = MapInfo::open("test", 1024, 1024);
    m.regions.push(Region {
        name: "centre".into(),
        rect: Rect::new(480, 480, 543, 543),
    });
    Arc::new(m)
}

fn obs(own: Vec<UnitState>, enemies: Vec<UnitState>) -> Observation {
    Observation {
        frame: 0,
        player: 0,
        map: map(),
        own,
        enemies,
        score: Default::default(),
    }
}

fn value(cfg: &Config, o: &Observation, p: &PerspectiveBuf, name: &str) -> String {
    let l = cfg.layout(&o.map.regions);
    let i = l
        .names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no feature {name} in {:?}", l.names));
    l.value_names[i][p.qsr[i] as usize].clone()
}

fn with_new() -> Config {
    Config {
        star: StarConfig::Sectors(8),
        k_enemies: 2,
        k_allies: 1,
        calculi: Calculi::default()
            .with("reach")
            .with("timing")
            .with("landmarks")
            .with("shields")
            .with("health_cmp"),
        ..Config::default()
    }
}

#[test]
fn vulture_against_zerglings_reach_and_timing() {
    let cfg = with_new();
    let mut me = UnitState::new(1, UnitType::TerranVulture, 0, 500, 300);
    me.cooldown = 5;
    // Zergling A: ~90 px between boxes east — in the Vulture's 160 px, not in its 15 px.
    let a = UnitState::new(10, UnitType::ZergZergling, 1, 500 + 8 + 100 + 8, 300);
    let gap = box_distance(&me.bbox(), &a.bbox());
    assert!((64..=160).contains(&gap), "{gap}");
    // Zergling B: far west.
    let b = UnitState::new(11, UnitType::ZergZergling, 1, 100, 300);
    let o = obs(vec![me.clone()], vec![a, b]);
    let p = Perspective::compute(&cfg, &o, 1).unwrap();
    assert_eq!(value(&cfg, &o, &p, "enemy0.my_reach"), "in");
    assert_eq!(value(&cfg, &o, &p, "enemy0.its_reach"), "out");
    assert_eq!(value(&cfg, &o, &p, "enemy1.my_reach"), "out");
    assert_eq!(value(&cfg, &o, &p, "own.timing"), "soon");
    // The centre region lies south-east-ish (dy = +211 px, dx = +11 px): south, ring 1.
    assert_eq!(
        value(&cfg, &o, &p, "region.centre.star"),
        cfg.star.relation_name(cfg.star.relation(11, 211))
    );
    assert_eq!(value(&cfg, &o, &p, "region.centre.ring"), "ring1");
    // A Vulture has no shields; no ally slot unit: empty, no reach features for allies.
    assert_eq!(value(&cfg, &o, &p, "own.shields"), "none");
    assert_eq!(value(&cfg, &o, &p, "team.shields"), "none");
    let names = cfg.feature_names(&o.map.regions);
    assert!(
        !names
            .iter()
            .any(|n| n.starts_with("ally0.") && n.contains("reach"))
    );
    // A Zergling ~40 px from the Vulture's box: outside its 15 px, inside the 48 px margin.
    let close = UnitState::new(12, UnitType::ZergZergling, 1, 500 + 15 + 40 + 8, 300);
    let gap = box_distance(&me.bbox(), &close.bbox());
    assert!((16..=63).contains(&gap), "{gap}");
    let o = obs(vec![me], vec![close]);
    let p = Perspective::compute(&cfg, &o, 1).unwrap();
    assert_eq!(value(&cfg, &o, &p, "enemy0.its_reach"), "near");
    assert_eq!(value(&cfg, &o, &p, "enemy1.its_reach"), "empty");
    // Touching: in its reach.
    let touching = UnitState::new(13, UnitType::ZergZergling, 1, 500 + 15 + 8 + 1, 300);
    let o = obs(vec![o.own[0].clone()], vec![touching]);
    let p = Perspective::compute(&cfg, &o, 1).unwrap();
    assert_eq!(value(&cfg, &o, &p, "enemy0.its_reach"), "in");
}

#[test]
fn dragoon_team_shields() {
    let cfg = with_new();
    let mut me = UnitState::new(1, UnitType::ProtossDragoon, 0, 200, 200);
    let mut friend = UnitState::new(2, UnitType::ProtossDragoon, 0, 260, 200);
    me.hp = 40; // hit points do not come back; shields do
    me.shields = 80;
    friend.shields = 20;
    let o = obs(vec![me.clone(), friend.clone()], vec![]);
    let p = Perspective::compute(&cfg, &o, 1).unwrap();
    assert_eq!(value(&cfg, &o, &p, "own.shields"), "full");
    // (80 + 20) / 160 = 62 %: charging.
    assert_eq!(value(&cfg, &o, &p, "team.shields"), "charging");
    friend.shields = 76;
    let o = obs(vec![me, friend], vec![]);
    let p = Perspective::compute(&cfg, &o, 1).unwrap();
    assert_eq!(value(&cfg, &o, &p, "team.shields"), "full");
    assert_eq!(value(&cfg, &o, &p, "own.timing"), "ready");
    // Me 120 / 180 = 66 %, the friend 176 / 180 = 97 %: it is healthier.
    assert_eq!(value(&cfg, &o, &p, "ally0.health_cmp"), "healthier");
    assert!(
        !cfg.feature_names(&o.map.regions)
            .iter()
            .any(|n| n == "enemy0.health_cmp")
    );
}

#[test]
fn model_files_without_the_new_calculi_load_with_them_off() {
    let old = r#"{"star":{"sectors":8},"calculi":{"star":true,"ring":true,"qtc":true,
        "health":true,"own_health":true,"weapon":true,"regions":true,"count":false,"motion":true}}"#;
    let c: Config = serde_json::from_str(old).unwrap();
    assert!(
        !c.calculi.is_on("reach")
            && !c.calculi.is_on("timing")
            && !c.calculi.is_on("landmarks")
            && !c.calculi.is_on("shields")
    );
    assert!(!c.calculi.is_on("health_cmp"));
    let mut same = Config::default();
    same.calculi.set("motion", true);
    assert_eq!(c.feature_names(&[]), same.feature_names(&[]));
}

#[test]
fn ground_weapons_do_not_reach_flyers() {
    use qsrmicro::game::Command;
    use qsrmicro::sim::World;
    let muta = UnitType::ZergMutalisk;
    assert!(muta.data().flyer && !UnitType::ProtossDragoon.data().flyer);
    // Ground-only weapons (BW: Zergling claws, Vulture grenades) have no range against a
    // flyer; air-capable ones (Dragoon, Hydralisk) keep theirs.
    for ground_only in [UnitType::ZergZergling, UnitType::TerranVulture] {
        assert!(
            !ground_only.data().weapon.unwrap().hits_air,
            "{ground_only:?}"
        );
        assert_eq!(weapon_range(ground_only, muta), None, "{ground_only:?}");
        // ... but against a ground target they do.
        assert_eq!(
            weapon_range(ground_only, UnitType::ProtossDragoon).map(|r| r.1),
            Some(ground_only.data().weapon.unwrap().max_range)
        );
    }
    for air in [UnitType::ProtossDragoon, UnitType::ZergHydralisk] {
        assert!(air.data().weapon.unwrap().hits_air, "{air:?}");
        assert_eq!(weapon_range(air, muta), Some((0, 128)), "{air:?}");
    }
    // The emulator agrees: a Zergling ordered onto a Mutalisk over it never hurts it, a
    // Hydralisk does. The Mutalisk is held in place (a Move to where it is, every frame).
    for (attacker, hurts) in [
        (UnitType::ZergZergling, false),
        (UnitType::ZergHydralisk, true),
    ] {
        let mut w = World::open(640, 480, 1);
        let a = w.spawn(0, attacker, 300, 240).unwrap();
        let m = w.spawn(1, muta, 310, 240).unwrap();
        w.apply(0, &Command::Attack { unit: a, target: m });
        let full = w.unit(m).unwrap();
        for _ in 0..60 {
            let hold = [Command::Move {
                unit: m,
                x: 310,
                y: 240,
            }];
            w.step([&[], &hold]);
        }
        let now = w.unit(m).unwrap();
        assert_eq!(
            now.hp < full.hp,
            hurts,
            "{attacker:?} vs Mutalisk: {} -> {} hp",
            full.hp,
            now.hp
        );
    }
}

proptest! {
    #[test]
    fn farther_never_reaches_more(gap in -10i32..2000, step in 0i32..500,
                                  max in 0i32..400, margin in 0u32..200, m2 in 0u32..200) {
        let r = ReachConfig { margin };
        prop_assert!(r.of(gap, Some((0, max))) <= r.of(gap + step, Some((0, max))));
        prop_assert!((r.of(gap, Some((0, max))) as usize) < reach::VALUES);
        // A wider margin never makes a target farther.
        let wide = ReachConfig { margin: margin.max(m2) };
        prop_assert!(wide.of(gap, Some((0, max))) <= r.of(gap, Some((0, max))));
        prop_assert_eq!(r.of(gap, None), reach::OUT);
    }

    #[test]
    fn more_cooldown_is_never_readier(cd in -5i32..200, step in 0i32..100, soon in 0u32..40) {
        let t = TimingConfig { soon };
        prop_assert!(t.of(cd) <= t.of(cd + step));
        prop_assert!((t.of(cd) as usize) < timing::VALUES);
    }

    #[test]
    fn more_shields_never_a_lower_bin(s in 0i64..400, step in 0i64..100, max in 1i64..400,
                                      th in proptest::collection::btree_set(1u8..=100, 0..=8)) {
        let b = ShieldBins { thresholds: th.into_iter().collect() };
        b.validate().unwrap();
        prop_assert!(b.of(s, max) <= b.of(s + step, max));
        prop_assert!((b.of(s, max) as usize) < b.cardinality());
        prop_assert!(b.of(s, max) != b.none());
        prop_assert_eq!(b.of(s, 0), b.none());
        prop_assert_eq!(b.neighbourhood().len(), b.cardinality());
    }

    #[test]
    fn landmark_ring_grows_with_distance(cx in 0i32..2000, cy in 0i32..2000,
                                         d in 0i32..1500, step in 0i32..500) {
        let l = LandmarkConfig::default();
        let s = StarConfig::Sectors(8);
        let (sec, r) = l.of(&s, &qsrmicro::qsr::Axis::Map, cx, cy, cx + d, cy);
        let (sec2, r2) = l.of(&s, &qsrmicro::qsr::Axis::Map, cx, cy, cx + d + step, cy);
        prop_assert!(r <= r2);
        if d > 0 {
            prop_assert_eq!(sec, sec2);
        }
        prop_assert!((r as usize) < l.ring.cardinality());
    }
}
