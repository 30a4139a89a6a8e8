//! Walks every calculus switch of `qsr::Calculi` (docs/guide/extending.md, "A new
//! calculus"): the switch names are the ones `train --start-calculi` knows, so a new
//! calculus is walked without changing this test. On its own, each switch adds features
//! to the perspective's layout; every feature has a name, as many value names as values
//! and a neighbourhood over them; the computed perspective has one value per feature, each
//! in range; and all switches together compute as well.

use qsrmicro::game::{MapInfo, Observation, Rect, Region, UnitState, UnitType};
use qsrmicro::learn::lbo::search::with_calculi;
use qsrmicro::qsr::{Calculi, Config, Perspective};
use std::sync::Arc;

/// Every switch name, from the error that lists the known ones.
fn switches() -> Vec<String> {
    let e = with_calculi(&Calculi::default(), &["?".to_string()]).unwrap_err();
    let e = e.to_string();
    let list = e.split("known: ").nth(1).expect(&e).trim_end_matches(')');
    list.split(", ").map(str::to_string).collect()
}

/// A `Calculi` with every switch off.
fn none() -> Calculi {
    let mut v = serde_json::to_value(Calculi::default()).unwrap();
    for b in v.as_object_mut().unwrap().values_mut() {
        if b.is_boolean() {
            *b = false.into();
        }
    }
    serde_json::from_value(v).unwrap()
}

/// A Dragoon with a friend, two enemies (one moving, one firing at it) and a region.
fn scene() -> Observation {
    let mut m = MapInfo::open("walk", 1024, 1024);
    m.regions.push(Region {
        name: "p0_goal".into(),
        rect: Rect::new(800, 800, 900, 900),
    });
    let mut me = UnitState::new(1, UnitType::ProtossDragoon, 0, 400, 400);
    (me.vx, me.vy, me.shields, me.cooldown) = (2.0, 1.0, 40, 6);
    let friend = UnitState::new(2, UnitType::ProtossDragoon, 0, 360, 420);
    let mut a = UnitState::new(10, UnitType::ZergZergling, 1, 470, 400);
    (a.vx, a.order_target) = (-3.0, Some(1));
    let b = UnitState::new(11, UnitType::ZergHydralisk, 1, 420, 560);
    Observation {
        frame: 30,
        player: 0,
        map: Arc::new(m),
        own: vec![me, friend],
        enemies: vec![a, b],
        score: Default::default(),
    }
}

fn check(cfg: &Config, o: &Observation, what: &str) -> usize {
    cfg.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
    let l = cfg.layout(&o.map.regions);
    let p = Perspective::compute(cfg, o, 1).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(p.qsr.len(), l.names.len(), "{what}: one value per feature");
    for (i, name) in l.names.iter().enumerate() {
        let card = l.cards[i] as usize;
        assert!(!name.is_empty() && card >= 1, "{what}: {name}");
        assert_eq!(
            l.value_names[i].len(),
            card,
            "{what}: value names of {name}"
        );
        assert_eq!(
            l.neighbourhoods[i].len(),
            card,
            "{what}: neighbourhood of {name}"
        );
        assert!(
            (p.qsr[i] as usize) < card,
            "{what}: {name} = {} of {card}",
            p.qsr[i]
        );
    }
    l.names.len()
}

#[test]
fn every_calculus_adds_features_with_names_values_and_a_neighbourhood() {
    let names = switches();
    for known in [
        "star", "ring", "qtc", "regions", "motion", "reach", "shields", "threat", "danger",
    ] {
        assert!(names.iter().any(|n| n == known), "{known} not in {names:?}");
    }
    let o = scene();
    let base = Config {
        calculi: none(),
        k_enemies: 2,
        k_allies: 1,
        ..Config::default()
    };
    let bare = check(&base, &o, "no calculus");
    for n in &names {
        let calculi = with_calculi(&none(), std::slice::from_ref(n)).unwrap();
        let cfg = Config {
            calculi,
            ..base.clone()
        };
        assert!(check(&cfg, &o, n) > bare, "`{n}` adds no feature");
    }
    let calculi = with_calculi(&none(), &names).unwrap();
    check(&Config { calculi, ..base }, &o, "every calculus");
}
