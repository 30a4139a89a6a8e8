//! Attack: from a predicted target description (sector, ring, qualitative health) to one
//! visible enemy — the one whose description is nearest by conceptual-neighbourhood
//! distance, as a player clicks "that wounded one over there". Ties go to an enemy within
//! the unit's weapon range, then the lowest health (hit points + shields), then the nearest
//! (box distance), then the lowest id.
//!
//! Why weapon range first: the last attack ring is open-ended (beyond 64 px with the
//! shipped labels), so "the enemy east, ring 1" is both a Hydralisk the Dragoon can hit
//! now (64–128 px) and one 300 px away. The expert fires a ready weapon only at an enemy
//! in range; with lowest health first the matcher sent Dragoons after a wounded enemy out
//! of range, and on The Fall of the Empire it cost the enemy-frame DAgger model 5 kills of
//! 24 (docs/experiments/target-matcher.md).

use super::cn::{action_tuple, attack_metric};
use crate::game::{UnitId, UnitState, box_distance};
use crate::qsr::{ActionKind, ActionQsr, ActionSpec, RawAction};
use crate::qsr::{FrameRefs, TupleMetric};

/// The attack target QSRs of `target` for unit `me` with frame references `refs` (the
/// same description as the labels).
pub fn describe_target(
    spec: &ActionSpec,
    me: &UnitState,
    refs: &FrameRefs,
    target: &UnitState,
) -> ActionQsr {
    spec.qsr(&RawAction {
        kind: ActionKind::Attack,
        dx: target.x - me.x,
        dy: target.y - me.y,
        dist: box_distance(&me.bbox(), &target.bbox()),
        health: target.health_fraction() as f32,
        region: 0,
        refs: *refs,
    })
}

/// How near an enemy is to a description, smaller first: CN distance, out of weapon
/// range, health (hit points + shields), box distance (pixels), id.
type TieKey = (u32, bool, i32, i32, UnitId);

/// Matches predicted attack descriptions against the visible enemies.
#[derive(Clone, Debug)]
pub struct TargetMatcher {
    spec: ActionSpec,
    metric: TupleMetric,
}

/// The enemy chosen for a predicted attack and its CN distance to the prediction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetPick {
    pub target: UnitId,
    pub distance: u32,
}

impl TargetMatcher {
    pub fn new(spec: &ActionSpec) -> Self {
        TargetMatcher {
            spec: spec.clone(),
            metric: attack_metric(spec),
        }
    }

    /// The visible, living enemy nearest to the description `want` (in the frame of
    /// `refs`, computed once for the decision: `FrameRefs::of`), or `None` when no enemy
    /// is visible. No allocation.
    pub fn pick(
        &self,
        me: &UnitState,
        enemies: &[UnitState],
        refs: &FrameRefs,
        want: &ActionQsr,
    ) -> Option<TargetPick> {
        let query = self.metric.query(&action_tuple(want));
        let my_box = me.bbox();
        let range = me.unit_type.data().weapon.map_or(0, |w| w.max_range);
        let mut best: Option<(TieKey, UnitId)> = None;
        for e in enemies.iter().filter(|e| e.visible && e.hp > 0) {
            let d = query.distance(&action_tuple(&describe_target(&self.spec, me, refs, e)));
            let gap = box_distance(&my_box, &e.bbox());
            let key = (d, gap > range, e.health(), gap, e.id);
            if best.is_none_or(|(k, _)| key < k) {
                best = Some((key, e.id));
            }
        }
        best.map(|((distance, ..), target)| TargetPick { target, distance })
    }
}
