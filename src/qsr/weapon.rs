//! Weapon readiness: whether the unit's weapon is ready to fire (cooldown 0) or cooling
//! down. [`super::timing`] splits the cooling in two.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::neighbourhood::Neighbourhood;

/// The unit's weapon: 0 ready, 1 cooling (`own.weapon`).
pub struct Weapon;

impl Calculus for Weapon {
    fn name(&self) -> &'static str {
        "weapon"
    }
    fn scope(&self) -> Scope {
        Scope::Unit
    }
    fn on_by_default(&self) -> bool {
        true
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("own.weapon"), 2, &|| {
            let names = vec!["ready".to_string(), "cooling".to_string()];
            (Neighbourhood::path(2), names)
        });
    }
    fn own(&self, _cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        qsr.push(if u.me.weapon_ready() { 0 } else { 1 });
    }
}
