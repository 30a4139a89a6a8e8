//! Own motion: the star sector (in the frame) of the unit's velocity, "same" when it moves
//! no faster than the QTC threshold — where it is heading, not relative to a unit.

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;

/// The direction of the unit's own motion (`own.motion`).
pub struct Motion;

impl Calculus for Motion {
    fn name(&self) -> &'static str {
        "motion"
    }
    fn scope(&self) -> Scope {
        Scope::Around
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("own.motion"), cfg.star.cardinality(), &|| {
            (cfg.star.neighbourhood(), super::star::star_names(&cfg.star))
        });
    }
    fn own(&self, cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        let me = u.me;
        let moving = me.vx.hypot(me.vy) > cfg.qtc.threshold.max(1e-9);
        qsr.push(if moving {
            u.axis.star_f64(&cfg.star, me.vx, me.vy)
        } else {
            cfg.star.same()
        });
    }
}
