//! Enemy count: how many enemies the unit sees — 0, 1, 2, 3, or 4 and more — how crowded
//! the fight is (`own.enemies`, and the same count as a metric feature).

use super::calculi::{Calculus, Features, Own, Scope, Search};
use super::config::Config;
use super::neighbourhood::Neighbourhood;

/// Number of values: 0, 1, 2, 3, 4 or more.
pub const VALUES: usize = 5;
/// Names of the values.
pub const NAMES: [&str; VALUES] = ["0", "1", "2", "3", "4+"];

/// The number of visible enemies.
pub struct Count;

impl Calculus for Count {
    fn name(&self) -> &'static str {
        "count"
    }
    fn scope(&self) -> Scope {
        Scope::Around
    }
    fn search(&self) -> Search {
        Search::Drawn(0.5)
    }
    fn features(&self, _cfg: &Config, out: &mut dyn Features) {
        out.feature(format_args!("own.enemies"), VALUES, &|| {
            (
                Neighbourhood::path(VALUES),
                NAMES.map(String::from).to_vec(),
            )
        });
    }
    fn own(&self, _cfg: &Config, u: &Own, qsr: &mut Vec<u8>) {
        qsr.push(u.enemy_count.min(VALUES - 1) as u8);
    }
    fn metric_names(&self, names: &mut Vec<String>) {
        names.push("own.enemies".to_string());
    }
    fn metric(&self, u: &Own, out: &mut Vec<f32>) {
        out.push(u.enemy_count as f32);
    }
}
