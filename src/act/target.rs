//! Attack: from a predicted target description (sector, ring, qualitative health) to one
//! visible enemy — the one whose description is nearest by conceptual-neighbourhood
//! distance, as a player clicks "that wounded one over there". Ties go to the lowest
//! health (hit points + shields), then the nearest (box distance), then the lowest id.

use super::cn::{action_tuple, attack_metric};
use crate::game::{UnitId, UnitState, box_distance};
use crate::learn::lbo::{ActionKind, ActionQsr, ActionSpec, RawAction};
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
        let mut best: Option<((u32, i32, i32, UnitId), UnitId)> = None;
        for e in enemies.iter().filter(|e| e.visible && e.hp > 0) {
            let d = query.distance(&action_tuple(&describe_target(&self.spec, me, refs, e)));
            let key = (d, e.health(), box_distance(&my_box, &e.bbox()), e.id);
            if best.is_none_or(|(k, _)| key < k) {
                best = Some((key, e.id));
            }
        }
        best.map(|((distance, ..), target)| TargetPick { target, distance })
    }
}
