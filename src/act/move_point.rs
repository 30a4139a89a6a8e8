//! Move: from a predicted "point in sector s, ring r (, region ρ)" to a map point.
//!
//! N candidate points are drawn around the unit (seeded, walkable only: a unit's box at
//! the point must lie wholly on walkable ground, RCC5 `pp` with the walkable area), each
//! described with the model's own [`ActionSpec`], and ranked by conceptual-neighbourhood
//! distance to the prediction. The candidates at distance k = 0 are kept; when there are
//! none, k is relaxed one step at a time up to `max_relax`. A [`Selection`] picks one.
//!
//! Simplification: "reachable" is checked as "the unit fits there" and, with `path` on,
//! "the straight line from the unit's centre to the point crosses only walkable tiles" —
//! not a full path search; a point reachable only around a wall is dropped then.

use super::cn::{action_tuple, move_metric};
use super::{Selection, sample_walkable_points};
use crate::game::{MapInfo, Position, UnitState};
use crate::qsr::action_label::move_action;
use crate::qsr::{ActionKind, ActionQsr, ActionSpec, RawAction};
use crate::qsr::{FrameRefs, TupleMetric};

/// The point chosen for a predicted move, and how far from the prediction it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MovePick {
    pub point: Position,
    /// CN distance of the point's QSRs to the predicted ones (0 = exact).
    pub distance: u32,
}

/// How often the sampler found an exact match, had to relax, or found nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SamplerStats {
    pub exact: u64,
    pub relaxed: u64,
    pub none: u64,
}

/// Reusable Monte-Carlo move sampler for one model's action granularity.
#[derive(Clone, Debug)]
pub struct MoveSampler {
    spec: ActionSpec,
    metric: TupleMetric,
    /// Candidate points drawn per decision.
    pub candidates: usize,
    /// Largest CN distance accepted when no candidate matches exactly.
    pub max_relax: u32,
    pub selection: Selection,
    /// Keep only candidates reachable in a straight walkable line from the unit.
    pub path: bool,
    pub stats: SamplerStats,
    points: Vec<Position>,
    best: Vec<Position>,
}

impl MoveSampler {
    /// A sampler for actions of granularity `spec`: 64 candidates, relaxation up to the
    /// metric's largest distance, `closest` selection.
    pub fn new(spec: &ActionSpec) -> Self {
        MoveSampler {
            spec: spec.clone(),
            metric: move_metric(spec),
            candidates: 64,
            max_relax: u32::MAX,
            selection: Selection::Closest,
            path: false,
            stats: SamplerStats::default(),
            points: Vec::with_capacity(64),
            best: Vec::with_capacity(64),
        }
    }

    /// The action granularity the sampler describes points with.
    pub fn spec(&self) -> &ActionSpec {
        &self.spec
    }

    /// The walkable candidates of the last [`MoveSampler::pick`] and, among them, those
    /// nearest the prediction (what the selection picked from), for explanations.
    pub fn last_candidates(&self) -> (&[Position], &[Position]) {
        (&self.points, &self.best)
    }

    /// The move QSRs of point `p` for unit `me` with frame references `refs` (the same
    /// description as the labels).
    pub fn describe(
        &self,
        map: &MapInfo,
        me: &UnitState,
        refs: &FrameRefs,
        kind: ActionKind,
        p: Position,
    ) -> ActionQsr {
        self.spec.qsr(&RawAction {
            refs: *refs,
            ..move_action(map, me, kind, p)
        })
    }

    /// Radius (pixels) of the disc sampled for a predicted ring: the ring's outer edge,
    /// or one ring width beyond the start of the last, open-ended ring.
    pub fn radius(&self, ring: u8) -> i32 {
        let w = self.spec.move_ring_width as i32;
        let last = self.spec.move_rings.saturating_sub(1);
        if ring >= last {
            w * (last as i32 + 2)
        } else {
            w * (ring as i32 + 1)
        }
    }

    /// A point realising the predicted move `want` for unit `me` (its frame references
    /// `refs`, computed once for the decision: `FrameRefs::of`), or `None` when no
    /// walkable candidate lies within `max_relax` of it. Allocation-free once warm.
    pub fn pick<R: rand::Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        map: &MapInfo,
        me: &UnitState,
        refs: &FrameRefs,
        want: &ActionQsr,
    ) -> Option<MovePick> {
        let centre = me.position();
        sample_walkable_points(
            rng,
            map,
            me.unit_type,
            centre,
            self.radius(want.ring),
            self.candidates,
            &mut self.points,
        );
        if self.path && !me.unit_type.data().flyer {
            self.points.retain(|&p| line_walkable(map, centre, p));
        }
        let target = action_tuple(want);
        let query = self.metric.query(&target);
        let mut k_min = u32::MAX;
        self.best.clear();
        for &p in &self.points {
            let d = query.distance(&action_tuple(&self.describe(map, me, refs, want.kind, p)));
            if d < k_min {
                k_min = d;
                self.best.clear();
            }
            if d == k_min {
                self.best.push(p);
            }
        }
        // Relaxing k step by step until some candidate qualifies is taking the smallest
        // distance present, if it is within the allowed relaxation.
        if self.best.is_empty() || k_min > self.max_relax {
            self.stats.none += 1;
            return None;
        }
        if k_min == 0 {
            self.stats.exact += 1;
        } else {
            self.stats.relaxed += 1;
        }
        self.selection
            .pick(centre, &self.best)
            .map(|point| MovePick {
                point,
                distance: k_min,
            })
    }
}

/// Whether every walk tile under the segment from `a` to `b` (centres, sampled every 4 px)
/// is walkable (`WalkGrid::segment_walkable`).
pub fn line_walkable(map: &MapInfo, a: Position, b: Position) -> bool {
    map.walk.segment_walkable((a.x, a.y), (b.x, b.y))
}
