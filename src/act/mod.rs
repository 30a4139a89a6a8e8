//! From a predicted QSR action back to a command: candidate points sampled around the
//! unit, filtered by walkability, ranked by conceptual-neighbourhood distance to the
//! predicted QSRs, and one picked by a selection function.

mod sampler;
mod select;

pub use sampler::{fits, sample_walkable_points};
pub use select::Selection;
