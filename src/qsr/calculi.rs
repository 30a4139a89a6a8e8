//! The calculi declared once: each calculus file implements [`Calculus`] (its switch
//! name, where its features sit, how the search treats it, its features and its values),
//! and [`ALL`] lists them in order (one line per calculus file in `src/qsr/mod.rs`). The
//! perspective's layout, its computation and its empty slots, the switches of a
//! representation ([`Calculi`], as written in model files) and the search's draws and
//! flips of them (`Config::sample` / `Config::perturb`) all walk that list, so a new
//! calculus is one file and one line in the list.
//!
//! Order: the layout takes every slot unit's features (enemy slots, then ally slots; in
//! each, the [`Scope::Slot`] calculi in list order), then the [`Scope::Unit`] calculi, then
//! per named region the [`Scope::Region`] calculi, then the [`Scope::Around`] calculi, each
//! group in list order. Model files list the switches in list order too.

use super::clearance::RayClearances;
use super::config::Config;
use super::frame::Axis;
use super::neighbourhood::Neighbourhood;
use crate::game::{Rect, Region, UnitId, UnitState};
use rand::Rng;
use serde::de::{IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::sync::LazyLock;

/// Every calculus, in order (see the module documentation for what the order decides):
/// the `calculi!` list of `src/qsr/mod.rs`, one line per calculus file. Append a new
/// calculus at the end: the model files, the layouts and the search's random stream of
/// the others stay as they are.
pub static ALL: &[&dyn Calculus] = super::CALCULI;

/// The most calculi [`Calculi`] can hold.
pub const MAX: usize = 64;

/// Which slot units a [`Scope::Slot`] calculus relates the unit to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sides {
    Both,
    Enemies,
    Allies,
}

impl Sides {
    /// Whether slots of enemies (`enemy`) or of allies have its features.
    pub fn has(self, enemy: bool) -> bool {
        match self {
            Sides::Both => true,
            Sides::Enemies => enemy,
            Sides::Allies => !enemy,
        }
    }
}

/// Where a calculus's features sit in the perspective.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// A relation of the unit to each slot unit ([`Calculus::pair`]); an empty slot holds
    /// one more value, `empty`.
    Slot(Sides),
    /// The unit's own state (health, weapon, shields), once ([`Calculus::own`]).
    Unit,
    /// A relation of the unit to each named map region ([`Calculus::region`]).
    Region,
    /// The unit's situation: the fight around it, its motion, the ground around it, once
    /// ([`Calculus::own`]); after the regions.
    Around,
}

/// How the representation search treats a calculus's switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Search {
    /// Drawn by `Config::sample` (on with this probability) and flipped by
    /// `Config::perturb`, with the other `Drawn` calculi in list order, before the slot
    /// counts and the frame. Always written in model files.
    Drawn(f64),
    /// Drawn (on with probability ½) and flipped after the frame, in list order, each
    /// followed by its parameters ([`Calculus::sample_params`],
    /// [`Calculus::perturb_params`]): a calculus added to the domain this way leaves the
    /// draws before it as they were. Written in model files only when on.
    Last,
    /// Never switched by the search; on only through a search's start calculi
    /// (`train --start-calculi NAME`). Written in model files only when on.
    Outside,
}

/// Where a calculus states its features: a name, the number of relation values and, for
/// a layout, their neighbourhood and value names.
pub trait Features {
    /// A feature `name` with `values` relation values; `describe` gives their
    /// neighbourhood and names (`values` long), called only to build a [`super::Layout`].
    fn feature(
        &mut self,
        name: fmt::Arguments<'_>,
        values: usize,
        describe: &dyn Fn() -> (Neighbourhood, Vec<String>),
    );
}

/// A slot unit as the unit sees it.
pub struct Pair<'a> {
    /// The reference frame of the star relations.
    pub axis: &'a Axis,
    pub me: &'a UnitState,
    pub other: &'a UnitState,
    /// Whether `other` is an enemy.
    pub enemy: bool,
    /// `other` − `me`, centre to centre, pixels (y down).
    pub dx: i32,
    pub dy: i32,
    /// BW box distance between the two, pixels.
    pub dist: i32,
}

/// The unit and what it sees, for the calculi that are not per slot.
pub struct Own<'a> {
    /// The reference frame of the star relations.
    pub axis: &'a Axis,
    pub me: &'a UnitState,
    pub my_box: Rect,
    /// The candidate enemies and the enemy slots' indices into them, nearest first.
    pub enemies: &'a [UnitState],
    pub enemy_slots: &'a [(i32, UnitId, u32)],
    /// The candidate allies (`me` may be among them).
    pub allies: &'a [UnitState],
    /// Visible enemies in all.
    pub enemy_count: usize,
    /// The whole team's (shields, maximum) when the allies are only the nearest few.
    pub team_shields: Option<(i64, i64)>,
    /// The unit's clearance profile, when computed.
    pub open: Option<&'a RayClearances>,
}

impl<'a> Own<'a> {
    /// The enemy slot units, nearest first.
    pub fn slot_enemies(&self) -> impl Iterator<Item = &'a UnitState> + Clone + '_ {
        self.enemy_slots
            .iter()
            .map(|&(_, _, i)| &self.enemies[i as usize])
    }
}

/// A qualitative calculus of the perspective. The file of each calculus implements it;
/// [`ALL`] lists them.
pub trait Calculus: Sync {
    /// Its switch: the name in model files, `train --start-calculi` and `explain`.
    fn name(&self) -> &'static str;
    /// Where its features sit.
    fn scope(&self) -> Scope;
    /// Whether it is on in the default representation.
    fn on_by_default(&self) -> bool {
        false
    }
    /// How the search treats its switch.
    fn search(&self) -> Search {
        Search::Outside
    }
    /// Its features under `cfg`, in the order its values are pushed. A [`Scope::Slot`]
    /// feature's name is the part after the slot (`star` in `enemy0.star`), a
    /// [`Scope::Region`] one's after the region (`rcc5` in `region.p0_goal.rcc5`); the
    /// others name themselves in full (`own.health`).
    fn features(&self, cfg: &Config, out: &mut dyn Features);
    /// Its values for one slot unit ([`Scope::Slot`]).
    fn pair(&self, _cfg: &Config, _p: &Pair, _qsr: &mut Vec<u8>) {}
    /// Its values for the unit ([`Scope::Unit`], [`Scope::Around`]).
    fn own(&self, _cfg: &Config, _u: &Own, _qsr: &mut Vec<u8>) {}
    /// Its values for one named region ([`Scope::Region`]).
    fn region(&self, _cfg: &Config, _u: &Own, _r: &Region, _qsr: &mut Vec<u8>) {}
    /// Metric features it adds (after the regions' metric features), by name.
    fn metric_names(&self, _names: &mut Vec<String>) {}
    /// Their values.
    fn metric(&self, _u: &Own, _out: &mut Vec<f32>) {}
    /// Draws its parameters from the search domain ([`Search::Last`]).
    fn sample_params(&self, _cfg: &mut Config, _rng: &mut dyn Rng) {}
    /// Moves its parameters one search step of `sigma` ([`Search::Last`]).
    fn perturb_params(&self, _cfg: &mut Config, _rng: &mut dyn Rng, _sigma: f64) {}
}

/// The calculi of each scope, as [`Calculi`] bits.
struct Masks {
    enemy_slot: u64,
    ally_slot: u64,
    unit: u64,
    region: u64,
    around: u64,
}

static MASKS: LazyLock<Masks> = LazyLock::new(|| {
    let mut m = Masks {
        enemy_slot: 0,
        ally_slot: 0,
        unit: 0,
        region: 0,
        around: 0,
    };
    for (i, c) in ALL.iter().enumerate() {
        let bit = 1u64 << i;
        match c.scope() {
            Scope::Slot(s) => {
                if s.has(true) {
                    m.enemy_slot |= bit;
                }
                if s.has(false) {
                    m.ally_slot |= bit;
                }
            }
            Scope::Unit => m.unit |= bit,
            Scope::Region => m.region |= bit,
            Scope::Around => m.around |= bit,
        }
    }
    m
});

/// Which calculi a representation includes: one switch per calculus of [`ALL`]. Model
/// files hold it as `{"star": true, …}` in list order; a [`Search::Drawn`] calculus is
/// always written, the others only when on, and a switch a file does not name takes its
/// default ([`Calculus::on_by_default`]).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Calculi(u64);

impl Default for Calculi {
    fn default() -> Self {
        let mut c = Calculi::none();
        for (i, k) in ALL.iter().enumerate() {
            c.set_at(i, k.on_by_default());
        }
        c
    }
}

impl Calculi {
    /// Every calculus off.
    pub const fn none() -> Self {
        Calculi(0)
    }

    /// The position in [`ALL`] of the calculus named `name`.
    pub fn index(name: &str) -> Option<usize> {
        ALL.iter().position(|c| c.name() == name)
    }

    /// Every calculus's name, in list order.
    pub fn names() -> impl Iterator<Item = &'static str> {
        ALL.iter().map(|c| c.name())
    }

    /// Whether the calculus at position `i` of [`ALL`] is on.
    #[inline]
    pub fn on_at(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }

    /// Switches the calculus at position `i` of [`ALL`].
    pub fn set_at(&mut self, i: usize, on: bool) {
        if on {
            self.0 |= 1 << i;
        } else {
            self.0 &= !(1 << i);
        }
    }

    /// Whether the calculus named `name` is on. Panics on a name not in [`ALL`] (a
    /// programming error; names from users go through [`Calculi::switch_on`]).
    pub fn is_on(self, name: &str) -> bool {
        self.on_at(Self::index_or_panic(name))
    }

    /// Switches the calculus named `name`; panics like [`Calculi::is_on`].
    pub fn set(&mut self, name: &str, on: bool) {
        self.set_at(Self::index_or_panic(name), on);
    }

    /// These calculi with the one named `name` on too; panics like [`Calculi::is_on`].
    pub fn with(mut self, name: &str) -> Calculi {
        self.set(name, true);
        self
    }

    /// Only the calculi named in `names` on; panics like [`Calculi::is_on`].
    pub fn only(names: &[&str]) -> Calculi {
        names.iter().fold(Calculi::none(), |c, n| c.with(n))
    }

    /// These calculi with the ones named in `names` on too, by name; an unknown name is an error that
    /// lists the known ones.
    pub fn switch_on(mut self, names: &[String]) -> Result<Calculi, String> {
        for n in names {
            match Self::index(n) {
                Some(i) => self.set_at(i, true),
                None => {
                    let mut known: Vec<&str> = Self::names().collect();
                    known.sort_unstable();
                    return Err(format!(
                        "unknown calculus `{n}` (known: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        Ok(self)
    }

    /// The calculi that are on, in list order.
    pub fn iter(self) -> impl Iterator<Item = &'static dyn Calculus> {
        Self::each(self.0)
    }

    /// The calculi that are on with features in enemy (`enemy`) or ally slots.
    #[inline]
    pub fn slot(self, enemy: bool) -> impl Iterator<Item = &'static dyn Calculus> {
        let m = &*MASKS;
        Self::each(self.0 & if enemy { m.enemy_slot } else { m.ally_slot })
    }

    /// The calculi that are on of scope [`Scope::Unit`], [`Scope::Region`] or
    /// [`Scope::Around`] (any other scope gives none).
    #[inline]
    pub fn of_scope(self, scope: Scope) -> impl Iterator<Item = &'static dyn Calculus> {
        let m = &*MASKS;
        let mask = match scope {
            Scope::Unit => m.unit,
            Scope::Region => m.region,
            Scope::Around => m.around,
            Scope::Slot(_) => 0,
        };
        Self::each(self.0 & mask)
    }

    #[inline]
    fn each(mut bits: u64) -> impl Iterator<Item = &'static dyn Calculus> {
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            Some(ALL[i])
        })
    }

    fn index_or_panic(name: &str) -> usize {
        Self::index(name)
            .unwrap_or_else(|| panic!("no calculus named `{name}` in qsr::calculi::ALL"))
    }
}

impl fmt::Debug for Calculi {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = f.debug_struct("Calculi");
        for (i, c) in ALL.iter().enumerate() {
            s.field(c.name(), &self.on_at(i));
        }
        s.finish()
    }
}

impl Serialize for Calculi {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let written = |i: usize| self.on_at(i) || matches!(ALL[i].search(), Search::Drawn(_));
        let n = (0..ALL.len()).filter(|&i| written(i)).count();
        let mut m = s.serialize_map(Some(n))?;
        for (i, c) in ALL.iter().enumerate() {
            if written(i) {
                m.serialize_entry(c.name(), &self.on_at(i))?;
            }
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Calculi {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Calculi;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a map of calculus names to booleans")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Calculi, A::Error> {
                let mut c = Calculi::default();
                let mut seen = 0u64;
                while let Some(key) = map.next_key::<String>()? {
                    match Calculi::index(&key) {
                        Some(i) => {
                            if seen >> i & 1 == 1 {
                                return Err(serde::de::Error::custom(format!(
                                    "duplicate field `{key}`"
                                )));
                            }
                            seen |= 1 << i;
                            c.set_at(i, map.next_value::<bool>()?);
                        }
                        // A name this build does not know is ignored, as other fields are.
                        None => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                Ok(c)
            }
        }
        d.deserialize_map(V)
    }
}

/// A [`Features`] that pushes each feature's empty-slot value (its number of relation
/// values) onto a perspective.
pub(super) struct EmptyValues<'a>(pub &'a mut Vec<u8>);

impl Features for EmptyValues<'_> {
    #[inline]
    fn feature(
        &mut self,
        _name: fmt::Arguments<'_>,
        values: usize,
        _describe: &dyn Fn() -> (Neighbourhood, Vec<String>),
    ) {
        self.0.push(values as u8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_fits_the_switches_and_names_each_calculus_once() {
        assert!(ALL.len() <= MAX);
        let mut names: Vec<&str> = Calculi::names().collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ALL.len());
    }
}
