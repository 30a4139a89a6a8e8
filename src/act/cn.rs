//! Conceptual-neighbourhood distances over action QSRs (the model's [`ActionSpec`]):
//! a tuple `[sector, ring, detail]`, where sectors form a cycle (plus "same point"),
//! rings a path, and the detail is the RCC5 region of a move target (DR – PO – PP, a
//! path) or the qualitative health bin of an attack target (a path).

use crate::qsr::{ActionQsr, ActionSpec};
use crate::qsr::{Neighbourhood, TupleMetric};

/// The action QSR as a CN tuple: `[sector, ring, detail]`.
pub fn action_tuple(a: &ActionQsr) -> [u8; 3] {
    [a.sector, a.ring, a.detail]
}

fn sectors(spec: &ActionSpec) -> Neighbourhood {
    // Sector `spec.sectors` is "same point": at the cycle's diameter from every sector.
    Neighbourhood::cycle(spec.sectors as usize).with_empty()
}

/// CN distance over move targets: sector, ring (centre distance), walkable region.
pub fn move_metric(spec: &ActionSpec) -> TupleMetric {
    let region = if spec.region {
        Neighbourhood::path(3) // DR – PO – PP, the RCC5 neighbourhood restricted to them
    } else {
        Neighbourhood::path(1)
    };
    TupleMetric::new(&[
        sectors(spec),
        Neighbourhood::path(spec.move_rings.max(1) as usize),
        region,
    ])
}

/// CN distance over attack targets: sector, ring (box distance), health bin.
pub fn attack_metric(spec: &ActionSpec) -> TupleMetric {
    TupleMetric::new(&[
        sectors(spec),
        Neighbourhood::path(spec.attack_rings.max(1) as usize),
        Neighbourhood::path(spec.health_bins.max(1) as usize),
    ])
}
