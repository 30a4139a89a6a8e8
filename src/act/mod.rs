//! From a predicted QSR action back to a command: candidate points sampled around the
//! unit, filtered by walkability, ranked by conceptual-neighbourhood distance to the
//! predicted QSRs, and one picked by a selection function.

pub mod cn;
mod move_point;
pub mod realise;
mod sampler;
mod select;
mod target;

pub use move_point::{MovePick, MoveSampler, SamplerStats, line_walkable};
pub use realise::{RealiseOptions, RealiseStats, Realiser};
pub use sampler::{fits, sample_walkable_points};
pub use select::Selection;
pub use target::{TargetMatcher, TargetPick, describe_target};
