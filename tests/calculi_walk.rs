//! Walks every calculus of `qsr::calculi::ALL` (docs/guide/extending.md, "A new
//! calculus"), so a new calculus is walked without changing this test: alone, each adds
//! features with names, as many value names as values and a neighbourhood over them, and
//! the computed perspective has one value per feature, each in range; an empty slot
//! holds each slot feature's last value, `empty`; switching a calculus off removes
//! exactly its columns from the layout and the perspective; its switch round-trips
//! through model files, `--start-calculi` knows it, and model files that do not name it
//! read and write as before. (The reference frames' rotations and reflections are walked
//! with every calculus on in `tests/qsr_frame.rs`.)

use qsrmicro::game::{MapInfo, Observation, Rect, Region, UnitState, UnitType};
use qsrmicro::learn::lbo::search::with_calculi;
use qsrmicro::qsr::calculi::{ALL, Scope, Search};
use qsrmicro::qsr::{Calculi, Config, Layout, Perspective};
use std::sync::Arc;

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

/// Four enemy slots and two ally slots: the scene fills two and one of them.
fn config(calculi: Calculi) -> Config {
    Config {
        calculi,
        k_enemies: 4,
        k_allies: 2,
        ..Config::default()
    }
}

fn every() -> Calculi {
    Calculi::only(&Calculi::names().collect::<Vec<_>>())
}

/// The layout and perspective of unit 1, checked for consistency.
fn check(cfg: &Config, o: &Observation, what: &str) -> (Layout, Vec<u8>) {
    cfg.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
    let l = cfg.layout(&o.map.regions);
    let p = Perspective::compute(cfg, o, 1).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(p.qsr.len(), l.names.len(), "{what}: one value per feature");
    assert_eq!(p.metric.len(), l.metric_names.len(), "{what}: metric");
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
    (l, p.qsr)
}

#[test]
fn every_calculus_adds_features_with_names_values_and_a_neighbourhood() {
    let o = scene();
    let (bare, _) = check(&config(Calculi::none()), &o, "no calculus");
    for c in ALL {
        let n = c.name();
        let (l, _) = check(&config(Calculi::only(&[n])), &o, n);
        assert!(l.len() > bare.len(), "`{n}` adds no feature");
    }
    let (l, _) = check(&config(every()), &o, "every calculus");
    let mut names = l.names.clone();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), l.len(), "feature names are unique");
}

#[test]
fn an_empty_slot_holds_each_slot_features_last_value() {
    let o = scene();
    for c in ALL.iter().filter(|c| matches!(c.scope(), Scope::Slot(_))) {
        let n = c.name();
        let (l, qsr) = check(&config(Calculi::only(&[n])), &o, n);
        for (i, name) in l.names.iter().enumerate() {
            let last = l.cards[i] - 1;
            let empty = ["enemy2.", "enemy3.", "ally1."]
                .iter()
                .any(|s| name.starts_with(s));
            if empty {
                assert_eq!(qsr[i], last, "{n}: {name}");
                assert_eq!(l.value_names[i][last as usize], "empty", "{n}: {name}");
            } else {
                assert!(qsr[i] < last, "{n}: {name} of a slot unit is empty");
            }
        }
    }
}

#[test]
fn switching_a_calculus_off_removes_exactly_its_columns() {
    let o = scene();
    let (all, all_qsr) = check(&config(every()), &o, "every calculus");
    for (i, c) in ALL.iter().enumerate() {
        let n = c.name();
        let (alone, _) = check(&config(Calculi::only(&[n])), &o, n);
        let mut without = every();
        without.set_at(i, false);
        let (l, qsr) = check(&config(without), &o, &format!("all but {n}"));
        let keep: Vec<usize> = (0..all.len())
            .filter(|&j| !alone.names.contains(&all.names[j]))
            .collect();
        assert_eq!(all.len() - keep.len(), alone.len(), "{n}: its columns");
        let names: Vec<&String> = keep.iter().map(|&j| &all.names[j]).collect();
        assert_eq!(l.names.iter().collect::<Vec<_>>(), names, "{n}: names");
        let values: Vec<u8> = keep.iter().map(|&j| all_qsr[j]).collect();
        assert_eq!(qsr, values, "{n}: values");
    }
}

#[test]
fn every_switch_round_trips_and_old_model_files_read_and_write_as_before() {
    // The switches of a default representation as model files hold them.
    const DEFAULT: &str = r#"{"star":true,"ring":true,"qtc":true,"health":true,"own_health":true,"weapon":true,"regions":true,"count":false,"motion":false,"reach":false,"timing":false,"landmarks":false,"shields":false,"health_cmp":false}"#;
    assert_eq!(serde_json::to_string(&Calculi::default()).unwrap(), DEFAULT);
    assert_eq!(
        serde_json::from_str::<Calculi>(DEFAULT).unwrap(),
        Calculi::default()
    );
    // A file that names no switch has the defaults; unknown names are ignored.
    let read = |j: &str| serde_json::from_str::<Calculi>(j).unwrap();
    assert_eq!(read("{}"), Calculi::default());
    assert_eq!(read(r#"{"future": [1]}"#), Calculi::default());
    assert!(serde_json::from_str::<Calculi>(r#"{"star": 1}"#).is_err());
    for (i, c) in ALL.iter().enumerate() {
        let n = c.name();
        let d = Calculi::default();
        let mut on = d;
        on.set_at(i, !d.on_at(i));
        assert!(on != d && on.is_on(n) != d.is_on(n), "{n}");
        let mut back = on;
        back.set_at(i, d.on_at(i));
        assert_eq!(back, d, "{n}: switched back");
        let j = serde_json::to_string(&on).unwrap();
        assert_eq!(read(&j), on, "{n}: {j}");
        // Only the calculi drawn with the others are written while off.
        let written_off = matches!(c.search(), Search::Drawn(_));
        let mut off = d;
        off.set_at(i, false);
        let j = serde_json::to_string(&off).unwrap();
        assert_eq!(j.contains(&format!("\"{n}\"")), written_off, "{n}: {j}");
        // `--start-calculi` knows it.
        let s = with_calculi(&Calculi::none(), &[n.to_string()]).unwrap();
        assert_eq!(s, Calculi::only(&[n]), "{n}");
    }
    let e = with_calculi(&Calculi::none(), &["?".into()]).unwrap_err();
    assert!(e.to_string().contains("unknown calculus `?`"), "{e}");
}

/// The guide's recipe names what the code has: the `calculi!` list in `src/qsr/mod.rs`,
/// one line per calculus file, listing every calculus of `ALL`, and the `Calculus`
/// methods it tells a new calculus to write.
#[test]
fn the_guide_s_recipe_names_the_list_and_methods_the_code_has() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
    let guide = read("docs/guide/extending.md");
    assert!(guide.contains("`calculi!` list of `src/qsr/mod.rs`"));
    let m = read("src/qsr/mod.rs");
    let list = m.split("calculi! {\n").nth(1).expect("the calculi! list");
    let list = &list[..list.find('}').unwrap()];
    let mut structs = 0;
    for line in list.lines() {
        let (file, calculi) = line.trim().trim_end_matches(';').split_once(": ").unwrap();
        assert!(root.join(format!("src/qsr/{file}.rs")).exists(), "{line}");
        structs += calculi.split(", ").count();
    }
    assert_eq!(structs, ALL.len());
    let trait_src = read("src/qsr/calculi.rs");
    for f in [
        "name",
        "scope",
        "features",
        "pair",
        "own",
        "region",
        "search",
        "sample_params",
        "perturb_params",
    ] {
        assert!(guide.contains(&format!("`{f}`")), "the guide names `{f}`");
        assert!(
            trait_src.contains(&format!("    fn {f}(&self")),
            "Calculus::{f}"
        );
    }
}
