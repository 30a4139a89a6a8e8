//! Which enemy the expert shoots: in range, lowest health first (counting the damage our
//! shots already on their way will do, so the group focuses one target without
//! overkill), then nearest; out of range, the nearest.

use crate::game::{Observation, UnitId, UnitState, box_distance};

/// Damage our unit `u` does to `target` with one attack, hit points (shields whole, hit
/// points after armour and size; bw_units.md).
pub fn damage_per_attack(u: &UnitState, target: &UnitState) -> i32 {
    let Some(w) = u.unit_type.data().weapon else {
        return 0;
    };
    let td = target.unit_type.data();
    let on_hp =
        ((w.damage - td.armor).max(0) * w.damage_type.size_multiplier_256(td.size) / 256).max(1);
    let per_hit = if target.shields > 0 { w.damage } else { on_hp };
    per_hit * u.unit_type.data().hits.max(1)
}

/// Damage already committed to each enemy: our units that are attacking it with a ready
/// weapon (their shot is about to land). Pairs of (enemy, damage), unsorted.
pub fn pending_damage(obs: &Observation, out: &mut Vec<(UnitId, i32)>) {
    out.clear();
    for u in &obs.own {
        let Some(t) = u.order_target else { continue };
        if !(u.attacking || u.cooldown == 0) {
            continue;
        }
        let Some(e) = obs.enemy(t) else { continue };
        let dmg = damage_per_attack(u, e);
        match out.iter_mut().find(|p| p.0 == t) {
            Some(p) => p.1 += dmg,
            None => out.push((t, dmg)),
        }
    }
}

/// How good a target is (smaller is better): whether committed shots already kill it,
/// the health it has left after them, the gap to it (pixels).
pub type Priority = (bool, i32, i32);

/// Every enemy in `u`'s weapon range with its priority and position, best first:
/// `(priority, (id, x, y))`.
pub fn in_range_by_priority(
    u: &UnitState,
    enemies: &[UnitState],
    pending: &[(UnitId, i32)],
    out: &mut Vec<(Priority, (UnitId, i32, i32))>,
) {
    let Some(w) = u.unit_type.data().weapon else {
        return;
    };
    let ub = u.bbox();
    for e in enemies.iter().filter(|e| e.visible && can_target(u, e)) {
        let gap = box_distance(&ub, &e.bbox());
        if gap <= w.min_range || gap > w.max_range {
            continue;
        }
        let mine = if u.order_target == Some(e.id) && (u.attacking || u.cooldown == 0) {
            damage_per_attack(u, e)
        } else {
            0
        };
        let committed = pending.iter().find(|p| p.0 == e.id).map_or(0, |p| p.1) - mine;
        let left = e.health() - committed;
        out.push(((left <= 0, left, gap), (e.id, e.x, e.y)));
    }
    out.sort_by_key(|&(p, (id, _, _))| (p, id));
}

/// The enemy the expert would fire at now: the best in range by [`in_range_by_priority`]
/// (counting the shots already on their way), or the nearest when none is in range.
/// `pending` and `in_range` are scratch space.
pub fn preferred_target(
    u: &UnitState,
    obs: &Observation,
    pending: &mut Vec<(UnitId, i32)>,
    in_range: &mut Vec<(Priority, (UnitId, i32, i32))>,
) -> Option<UnitId> {
    pending_damage(obs, pending);
    in_range.clear();
    in_range_by_priority(u, &obs.enemies, pending, in_range);
    in_range
        .first()
        .map(|p| p.1.0)
        .or_else(|| nearest(u, &obs.enemies).map(|e| e.id))
}

/// The nearest enemy our unit `u` can attack, by box distance.
pub fn nearest<'a>(u: &UnitState, enemies: &'a [UnitState]) -> Option<&'a UnitState> {
    let ub = u.bbox();
    enemies
        .iter()
        .filter(|e| e.visible && can_target(u, e))
        .min_by_key(|e| (box_distance(&ub, &e.bbox()), e.id))
}

/// Whether `u`'s weapon can hit `e` (ground weapons do not hit flyers unless they can).
fn can_target(u: &UnitState, e: &UnitState) -> bool {
    u.unit_type
        .data()
        .weapon_against(e.unit_type.data())
        .is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::expert::test_util::unit;
    use crate::game::UnitType;

    fn best_in_range(
        u: &UnitState,
        enemies: &[UnitState],
        pending: &[(UnitId, i32)],
    ) -> Option<UnitId> {
        let mut v = Vec::new();
        in_range_by_priority(u, enemies, pending, &mut v);
        v.first().map(|e| e.1.0)
    }

    #[test]
    fn lowest_health_in_range_first_then_nearest() {
        let u = unit(1, UnitType::ProtossDragoon, 0, 100, 100);
        let mut weak_far = unit(10, UnitType::ZergHydralisk, 1, 220, 100);
        weak_far.hp = 30;
        let near = unit(11, UnitType::ZergHydralisk, 1, 160, 100);
        let mut weakest_out_of_range = unit(12, UnitType::ZergHydralisk, 1, 400, 100);
        weakest_out_of_range.hp = 5;
        let enemies = vec![near.clone(), weak_far.clone(), weakest_out_of_range];
        assert_eq!(best_in_range(&u, &enemies, &[]).unwrap(), 10);
        // Equal health: the nearest.
        let enemies = vec![unit(10, UnitType::ZergHydralisk, 1, 220, 100), near];
        assert_eq!(best_in_range(&u, &enemies, &[]).unwrap(), 11);
        assert_eq!(nearest(&u, &enemies).unwrap().id, 11);
        assert!(best_in_range(&u, &enemies[..0], &[]).is_none());
    }

    #[test]
    fn no_overkill_on_a_target_already_dying() {
        let u = unit(1, UnitType::ProtossDragoon, 0, 100, 100);
        let mut dying = unit(10, UnitType::ZergHydralisk, 1, 160, 100);
        dying.hp = 10;
        let other = unit(11, UnitType::ZergHydralisk, 1, 170, 100);
        let enemies = vec![dying, other];
        // A friend's shot (15 on a Hydralisk) is about to kill it: shoot the other one.
        assert_eq!(best_in_range(&u, &enemies, &[(10, 15)]).unwrap(), 11);
        assert_eq!(best_in_range(&u, &enemies, &[]).unwrap(), 10);
    }

    #[test]
    fn dragoon_damage_on_hydralisk_and_zealot() {
        let u = unit(1, UnitType::ProtossDragoon, 0, 100, 100);
        // Explosive 20 on Medium: 75 % = 15.
        assert_eq!(
            damage_per_attack(&u, &unit(2, UnitType::ZergHydralisk, 1, 0, 0)),
            15
        );
        // Zealot with shields: 20 on shields.
        assert_eq!(
            damage_per_attack(&u, &unit(3, UnitType::ProtossZealot, 1, 0, 0)),
            20
        );
    }
}
