//! Qualitative Spatial Relations: one calculus per file, conceptual neighbourhoods, and
//! the QSR state of a unit ([`Perspective`]).
//!
//! The calculi work on plain positions, boxes and velocities and know nothing of the
//! emulator; only [`perspective`], [`action`] and [`action_label`] read the shared `game::` types.
//!
//! * [`star`] — direction sectors; [`ring`] — distance rings and QSRlib's `argd`;
//! * [`qtc`] — the Qualitative Trajectory Calculus; [`rcc`] — RCC8 / RCC5 on boxes;
//! * [`health`] — qualitative health; [`health_cmp`] — an ally weaker / similar / healthier; [`reach`] — inside / near / out of a weapon's range;
//! * [`timing`] — weapon cooldown as ready / soon / cooling; [`landmark`] — direction and
//!   distance of fixed map points (the region centres); [`shields`] — own and team shields;
//! * [`threat_class`] — an enemy outranged by us or not, as fast as us or not;
//! * [`aim`] — whom an enemy is after: me, nobody yet, another of my units;
//! * [`clearance`] — near / mid / far open ground along each sector (where the walls are);
//! * [`danger`] — whether a step along each sector comes within an enemy's reach;
//! * [`weapon`] — the own weapon ready or cooling; [`count`] — how many enemies are in
//!   sight; [`motion`] — the direction of the unit's own motion;
//! * [`calculi`] — the list of the calculi ([`calculi::ALL`], the `calculi!` lines below)
//!   and what each declares, which the layout, the perspective and the search walk;
//! * [`cardir`], [`mos`] — QSRlib's cardinal directions
//!   and moving-or-stationary;
//! * [`neighbourhood`] — neighbourhood graphs, shortest-path tables, tuple distance;
//! * [`frame`] — reference frames (map, nearest enemy, own heading) of the star relations;
//! * [`config`] — the granularity of a representation and its search domain;
//! * [`perspective`] — the QSR (and metric) state of one unit in one frame;
//! * [`action`] — the QSRs of a move target point or an attack target unit;
//! * [`action_label`] — the action vocabulary: an own unit's action as QSRs ([`ActionQsr`]
//!   under an [`ActionSpec`]), what the learner predicts and the deployment realises;
//! * [`qsrlib`] — the QSRlib-compatible mode (CSV traces in, JSON lines out).

pub mod action;
pub mod action_label;
pub mod calculi;
pub mod cardir;
pub mod config;
pub mod frame;
pub mod mos;
pub mod neighbourhood;
pub mod perspective;
pub mod qsrlib;

/// Declares each calculus file and lists its calculi, in order, as [`calculi::ALL`].
macro_rules! calculi {
    ($($file:ident: $($calculus:ident),+;)*) => {
        $(pub mod $file;)*
        const CALCULI: &[&dyn calculi::Calculus] = &[$($(&$file::$calculus,)+)*];
    };
}

// The calculi: one line per file (its module: its calculi), in list order.
calculi! {
    star: Star;
    ring: Ring;
    qtc: Qtc;
    health: Health, OwnHealth;
    weapon: Weapon;
    rcc: Regions;
    count: Count;
    motion: Motion;
    reach: Reach;
    timing: Timing;
    landmark: Landmarks;
    shields: Shields;
    health_cmp: HealthCmp;
    threat_class: Threat;
    aim: Aim;
    clearance: Clearance;
    danger: Danger;
}

pub use action_label::{ActionKind, ActionQsr, ActionSpec, RawAction};
pub use calculi::{Calculi, Calculus};
pub use clearance::ClearanceConfig;
pub use config::{Config, ConfigError, QtcConfig};
pub use frame::{Axis, Frame, FrameRefs};
pub use health::HealthBins;
pub use health_cmp::HealthCmpConfig;
pub use landmark::LandmarkConfig;
pub use neighbourhood::{CnQuery, Neighbourhood, TupleMetric};
pub use perspective::{Layout, Perspective, PerspectiveBuf, PerspectiveError};
pub use qtc::QtcVariant;
pub use rcc::{BoxF, Rcc5, Rcc8};
pub use reach::ReachConfig;
pub use ring::{Argd, RingConfig};
pub use shields::ShieldBins;
pub use star::StarConfig;
pub use timing::TimingConfig;
