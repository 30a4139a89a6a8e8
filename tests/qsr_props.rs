//! Property tests: every calculus returns a relation of its set for any input, and every
//! conceptual-neighbourhood distance (per relation and over tuples) is a metric.

use proptest::prelude::*;
use qsrmicro::game::Rect;
use qsrmicro::qsr::{
    BoxF, Config, HealthBins, Neighbourhood, Rcc5, Rcc8, RingConfig, StarConfig, TupleMetric, qtc,
};
use rand::SeedableRng;

fn star_cfg() -> impl Strategy<Value = StarConfig> {
    prop_oneof![
        (2u8..=64).prop_map(StarConfig::Sectors),
        proptest::collection::btree_set(0u32..36000, 2..=64).prop_map(|s| {
            StarConfig::Angles(s.into_iter().map(|a| a as f64 / 100.0).collect())
        }),
    ]
}

fn boxf() -> impl Strategy<Value = BoxF> {
    (-50.0f64..50.0, -50.0f64..50.0, 0.0f64..30.0, 0.0f64..30.0)
        .prop_map(|(x, y, w, h)| BoxF::new(x, y, x + w, y + h))
}

/// Checks the metric axioms on every pair and triple of relations.
fn assert_metric(n: &Neighbourhood) {
    let k = n.len();
    for a in 0..k {
        assert_eq!(n.distance(a, a), 0);
        for b in 0..k {
            let d = n.distance(a, b);
            assert_eq!(d, n.distance(b, a), "symmetric");
            if a != b {
                assert!(d > 0, "positive off the diagonal");
            }
            for c in 0..k {
                assert!(d <= n.distance(a, c) + n.distance(c, b), "triangle");
            }
        }
    }
}

proptest! {
    #[test]
    fn star_relation_is_in_its_set(cfg in star_cfg(), dx in any::<i32>(), dy in any::<i32>()) {
        let r = cfg.relation(dx, dy);
        prop_assert!((r as usize) < cfg.cardinality());
        prop_assert_eq!(r == cfg.same(), dx == 0 && dy == 0);
        let rf = cfg.relation_f64(dx as f64, dy as f64);
        prop_assert!((rf as usize) < cfg.cardinality());
    }

    #[test]
    fn star_integer_and_real_agree_and_scale(m in 2u8..=64, dx in -4000i32..4000, dy in -4000i32..4000, k in 1i32..8) {
        let cfg = StarConfig::Sectors(m);
        prop_assert_eq!(cfg.relation(dx, dy), cfg.relation_f64(dx as f64, dy as f64));
        // Direction only: scaling the offset does not change the sector.
        prop_assert_eq!(cfg.relation(dx, dy), cfg.relation(dx * k, dy * k));
    }

    #[test]
    fn ring_relation_is_in_its_set(w in 1u32..500, n in 1u8..=64, d in any::<i32>()) {
        let r = RingConfig { width: w, count: n };
        prop_assert!((r.of_distance(d) as usize) < r.cardinality());
    }

    #[test]
    fn rcc_relations_are_in_their_sets_and_converse(a in boxf(), b in boxf(), q in 0.0f64..3.0) {
        let r8 = Rcc8::between(&a, &b, q);
        prop_assert!(Rcc8::ALL.contains(&r8));
        prop_assert!(Rcc5::ALL.contains(&Rcc5::between(&a, &b, q)));
        // The converse relation from the other side.
        let conv = match Rcc8::between(&b, &a, q) {
            Rcc8::Tpp => Rcc8::Tppi, Rcc8::Tppi => Rcc8::Tpp,
            Rcc8::Ntpp => Rcc8::Ntppi, Rcc8::Ntppi => Rcc8::Ntpp, x => x,
        };
        prop_assert_eq!(r8, conv);
    }

    #[test]
    fn rcc5_on_pixel_rects(l in -100i32..100, t in -100i32..100, w in 0i32..50, h in 0i32..50,
                           l2 in -100i32..100, t2 in -100i32..100, w2 in 0i32..50, h2 in 0i32..50) {
        let a = Rect::new(l, t, l + w, t + h);
        let b = Rect::new(l2, t2, l2 + w2, t2 + h2);
        let r = Rcc5::between_rects(&a, &b);
        prop_assert_eq!(r == Rcc5::Dr, !a.intersects(&b));
    }

    #[test]
    fn health_relation_is_in_its_set(th in proptest::collection::btree_set(1u8..=100, 0..=15),
                                     hp in -100i32..1000, max in -5i32..1000) {
        let h = HealthBins { thresholds: th.into_iter().collect() };
        h.validate().unwrap();
        prop_assert!((h.of(hp, max) as usize) < h.cardinality());
    }

    #[test]
    fn qtc_components_are_signs(p in proptest::array::uniform8(-100.0f64..100.0), q in 0.0f64..5.0) {
        let s = qtc::qtc_c([p[0], p[1]], [p[2], p[3]], [p[4], p[5]], [p[6], p[7]], q);
        prop_assert!(s.iter().all(|c| (-1..=1).contains(c)));
    }

    #[test]
    fn tuple_distance_is_a_metric(seed in any::<u64>(), raw in proptest::collection::vec(any::<u8>(), 3 * 64)) {
        let cfg = Config::sample(&mut rand_pcg::Pcg64Mcg::seed_from_u64(seed));
        let layout = cfg.layout(&[]);
        let m = layout.metric();
        let n = layout.len();
        prop_assume!(n <= 64);
        let pick = |o: usize| -> Vec<u8> {
            (0..n).map(|i| raw[o + i] % layout.cards[i]).collect()
        };
        let (a, b, c) = (pick(0), pick(64), pick(128));
        prop_assert_eq!(m.distance(&a, &a), 0);
        prop_assert_eq!(m.distance(&a, &b), m.distance(&b, &a));
        prop_assert_eq!(m.distance(&a, &b) == 0, a == b);
        prop_assert!(m.distance(&a, &c) <= m.distance(&a, &b) + m.distance(&b, &c));
        // The precomputed query agrees with the direct distance.
        prop_assert_eq!(m.query(&a).distance(&b), m.distance(&a, &b));
    }
}

#[test]
fn every_neighbourhood_is_a_metric() {
    for m in 2..=64u8 {
        assert_metric(&StarConfig::Sectors(m).neighbourhood());
        assert_metric(&StarConfig::Sectors(m).neighbourhood().with_empty());
    }
    for n in 1..=20u8 {
        assert_metric(
            &RingConfig { width: 8, count: n }
                .neighbourhood()
                .with_empty(),
        );
    }
    assert_metric(&Rcc5::neighbourhood());
    assert_metric(&Rcc8::neighbourhood());
    assert_metric(&HealthBins::default().neighbourhood());
    assert_metric(&qtc::state_neighbourhood(2));
    assert_metric(&qtc::state_neighbourhood(4));
    assert_metric(&qtc::component_neighbourhood().with_empty());
    let t = TupleMetric::new(&[Rcc5::neighbourhood(), Neighbourhood::path(4)]);
    assert_eq!(t.distance(&[0, 0], &[4, 3]), 3 + 3);
}

mod perspective_props {
    use super::*;
    use qsrmicro::game::{MapInfo, Observation, Region, UnitState, UnitType};
    use qsrmicro::qsr::Perspective;
    use std::sync::Arc;

    fn unit(id: u32, player: u8, v: (i32, i32, f64, f64, i32, bool)) -> UnitState {
        let t = if player == 0 {
            UnitType::ProtossDragoon
        } else {
            UnitType::ZergZergling
        };
        UnitState {
            id,
            unit_type: t,
            player,
            x: v.0,
            y: v.1,
            vx: v.2,
            vy: v.3,
            angle: 0.0,
            hp: v.4,
            shields: 0,
            cooldown: v.4 % 20,
            attacking: false,
            order: Default::default(),
            order_target: None,
            order_position: None,
            visible: v.5,
        }
    }

    fn spec() -> impl Strategy<Value = (i32, i32, f64, f64, i32, bool)> {
        (
            0i32..2000,
            0i32..2000,
            -8.0f64..8.0,
            -8.0f64..8.0,
            -5i32..200,
            any::<bool>(),
        )
    }

    proptest! {
        #[test]
        fn perspective_values_are_in_their_sets(
            seed in any::<u64>(),
            me in spec(),
            own in proptest::collection::vec(spec(), 0..8),
            enemies in proptest::collection::vec(spec(), 0..20),
        ) {
            let cfg = Config::sample(&mut rand_pcg::Pcg64Mcg::seed_from_u64(seed));
            let mut map = MapInfo::open("p", 2048, 2048);
            map.regions.push(Region { name: "a".into(), rect: Rect::new(0, 0, 999, 999) });
            map.regions.push(Region { name: "b".into(), rect: Rect::new(500, 500, 1500, 1500) });
            let mut me = unit(1, 0, me);
            me.hp = me.hp.max(1);
            let mut own_units = vec![me];
            own_units.extend(own.into_iter().enumerate().map(|(i, s)| unit(10 + i as u32, 0, s)));
            let obs = Observation {
                frame: 0,
                player: 0,
                map: Arc::new(map),
                own: own_units,
                enemies: enemies.into_iter().enumerate().map(|(i, s)| unit(100 + i as u32, 1, s)).collect(),
                score: Default::default(),
            };
            let layout = cfg.layout(&obs.map.regions);
            let p = Perspective::compute(&cfg, &obs, 1).unwrap();
            prop_assert_eq!(p.qsr.len(), layout.len());
            prop_assert_eq!(p.metric.len(), layout.metric_names.len());
            for (i, &v) in p.qsr.iter().enumerate() {
                prop_assert!(v < layout.cards[i], "{} = {}", &layout.names[i], v);
            }
            prop_assert!(p.metric.iter().all(|x| x.is_finite()));
        }
    }
}
