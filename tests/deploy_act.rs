//! From predicted action QSRs back to commands: the Monte-Carlo move sampler and the
//! attack target matcher.

use qsrmicro::act::{MoveSampler, Selection, TargetMatcher, describe_target};
use qsrmicro::game::{MapInfo, Turn, UnitState, UnitType};
use qsrmicro::learn::lbo::{ActionKind, ActionQsr, ActionSpec};
use qsrmicro::qsr::FrameRefs;

/// The map frame's references (no enemy in these tests' move decisions).
const MAP: FrameRefs = FrameRefs {
    enemy: None,
    facing: 0.0,
    goal: None,
    turn: Turn::Straight,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn unit(id: u32, t: UnitType, x: i32, y: i32) -> UnitState {
    UnitState::new(id, t, 0, x, y)
}

fn mv(sector: u8, ring: u8) -> ActionQsr {
    ActionQsr {
        kind: ActionKind::Move,
        sector,
        ring,
        detail: 0,
    }
}

#[test]
fn move_sampler_returns_a_point_with_the_predicted_qsrs() {
    let map = MapInfo::open("open", 1024, 1024);
    let me = unit(1, UnitType::TerranVulture, 512, 512);
    let spec = ActionSpec::default(); // 8 sectors, move rings 96 px × 2
    let mut s = MoveSampler::new(&spec);
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    for sector in 0..8 {
        for ring in 0..2 {
            let want = mv(sector, ring);
            let p = s
                .pick(&mut rng, &map, &me, &MAP, &want)
                .expect("open ground");
            assert_eq!(p.distance, 0, "{want:?}");
            assert_eq!(s.describe(&map, &me, &MAP, ActionKind::Move, p.point), want);
        }
    }
    // `closest` picks the nearest matching point, `furthest` one further out.
    let want = mv(2, 1);
    let near = s
        .pick(&mut Pcg64Mcg::seed_from_u64(9), &map, &me, &MAP, &want)
        .unwrap();
    s.selection = Selection::Furthest;
    let far = s
        .pick(&mut Pcg64Mcg::seed_from_u64(9), &map, &me, &MAP, &want)
        .unwrap();
    let d2 = |p: qsrmicro::game::Position| (p.x - me.x).pow(2) + (p.y - me.y).pow(2);
    assert!(d2(near.point) < d2(far.point));
    // Same seed, same point.
    s.selection = Selection::Closest;
    let again = s
        .pick(&mut Pcg64Mcg::seed_from_u64(9), &map, &me, &MAP, &want)
        .unwrap();
    assert_eq!(again, near);
}

#[test]
fn move_sampler_relaxes_k_when_the_predicted_cell_is_blocked() {
    // Everything east of x = 540 px is unwalkable: sector 0 (east), ring 1 cannot be met.
    let mut map = MapInfo::open("wall", 1024, 1024);
    for ty in 0..128 {
        for tx in (540 / 8)..128 {
            map.walk.set(tx, ty, false);
        }
    }
    let me = unit(1, UnitType::TerranVulture, 512, 512);
    let mut s = MoveSampler::new(&ActionSpec::default());
    // Enough candidates to cover the thin walkable slivers one step from the prediction.
    s.candidates = 2000;
    let mut rng = Pcg64Mcg::seed_from_u64(4);
    let want = mv(0, 1);
    let p = s
        .pick(&mut rng, &map, &me, &MAP, &want)
        .expect("some walkable point");
    assert!(p.distance > 0, "{p:?}");
    assert!(qsrmicro::act::fits(&map, me.unit_type, p.point));
    assert!(p.point.x < 540);
    // The nearest relaxation: one step away (a neighbouring sector or the inner ring).
    assert_eq!(p.distance, 1, "{p:?}");
    assert_eq!(s.stats.relaxed, 1);
    // With no relaxation allowed there is no point.
    s.max_relax = 0;
    assert!(s.pick(&mut rng, &map, &me, &MAP, &want).is_none());
}

#[test]
fn target_matcher_picks_the_described_enemy() {
    let me = unit(1, UnitType::ProtossDragoon, 500, 500);
    let healthy_east = unit(10, UnitType::ZergHydralisk, 560, 500);
    let mut wounded_east = unit(11, UnitType::ZergHydralisk, 560, 520);
    wounded_east.hp = 15;
    let far_west = unit(12, UnitType::ZergHydralisk, 300, 500);
    let mut hidden = unit(13, UnitType::ZergHydralisk, 300, 490);
    hidden.visible = false;
    let enemies = vec![
        healthy_east.clone(),
        wounded_east.clone(),
        far_west.clone(),
        hidden,
    ];
    let spec = ActionSpec {
        health_bins: 3,
        ..ActionSpec::default()
    };
    let m = TargetMatcher::new(&spec);
    // The enemy far to the west, described exactly.
    let want = describe_target(&spec, &me, &MAP, &far_west);
    assert_eq!(want.sector, 4);
    let t = m.pick(&me, &enemies, &MAP, &want).unwrap();
    assert_eq!((t.target, t.distance), (12, 0));
    // "The wounded one to the east".
    let want = describe_target(&spec, &me, &MAP, &wounded_east);
    assert_eq!(m.pick(&me, &enemies, &MAP, &want).unwrap().target, 11);
    // Without health in the description the two eastern ones tie: the lower health wins.
    let spec = ActionSpec::default();
    let m = TargetMatcher::new(&spec);
    let want = describe_target(&spec, &me, &MAP, &healthy_east);
    assert_eq!(m.pick(&me, &enemies, &MAP, &want).unwrap().target, 11);
    // A description matching nobody exactly goes to the nearest in CN distance: south-west
    // of the unit (sector 3) is one sector from the far-west enemy (sector 4).
    let want = ActionQsr {
        kind: ActionKind::Attack,
        sector: 3,
        ring: 1,
        detail: 0,
    };
    let t = m.pick(&me, &enemies, &MAP, &want).unwrap();
    assert_eq!((t.target, t.distance), (12, 1));
    assert!(m.pick(&me, &[], &MAP, &want).is_none());
}

/// The open-ended last ring holds enemies in and out of weapon range alike: among enemies
/// as near to the description, one the unit can fire at now wins over a more wounded one
/// it would have to walk to; the description itself still comes first.
#[test]
fn target_matcher_prefers_an_enemy_in_weapon_range_among_ties() {
    let me = unit(1, UnitType::ProtossDragoon, 500, 500);
    // Both east of the Dragoon (sector 0) and beyond 64 px (ring 1).
    let in_range = unit(10, UnitType::ZergHydralisk, 610, 500);
    let mut far_wounded = unit(11, UnitType::ZergHydralisk, 820, 500);
    far_wounded.hp = 10;
    let range = UnitType::ProtossDragoon.data().weapon.unwrap().max_range;
    let gap = |e: &UnitState| qsrmicro::game::box_distance(&me.bbox(), &e.bbox());
    assert!(gap(&in_range) > 64 && gap(&in_range) <= range);
    assert!(gap(&far_wounded) > range);
    let spec = ActionSpec::default();
    let m = TargetMatcher::new(&spec);
    let want = describe_target(&spec, &me, &MAP, &far_wounded);
    assert_eq!(want, describe_target(&spec, &me, &MAP, &in_range));
    let enemies = vec![far_wounded.clone(), in_range.clone()];
    assert_eq!(m.pick(&me, &enemies, &MAP, &want).unwrap().target, 10);
    // With health in the description, "the wounded one" is only the far one: it wins.
    let spec = ActionSpec {
        health_bins: 3,
        ..ActionSpec::default()
    };
    let m = TargetMatcher::new(&spec);
    let want = describe_target(&spec, &me, &MAP, &far_wounded);
    let t = m.pick(&me, &enemies, &MAP, &want).unwrap();
    assert_eq!((t.target, t.distance), (11, 0));
}

/// A bad realisation option in an agent spec is an error naming the spec, the option and
/// its value; an unknown key is reported as such.
#[test]
fn a_bad_realisation_option_names_the_spec_and_the_option() {
    let e = qsrmicro::agents::by_name("oracle?guard=on&hold=x")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("oracle?guard=on&hold=x") && e.contains("hold = `x`"),
        "{e}"
    );
    let e = qsrmicro::agents::by_name("oracle?bogus=1")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unknown option `bogus=1`"), "{e}");
}
