//! The built-in behaviour of Brood War: attack-move every unit toward the enemy; the
//! engine's target acquisition does the fighting.

use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation, Order, PlayerId, UnitState, approx_distance};

/// Attack-moves idle units toward the nearest visible enemy, or, when none is visible,
/// toward the map's goal region for this player (`p0_goal` / `p1_goal`) or else the
/// map centre. Units already engaging keep their order (re-issuing would cancel shots).
#[derive(Clone, Debug, Default)]
pub struct Builtin {
    player: PlayerId,
    /// Where to go when no enemy is visible (pixels), found at the start of the episode.
    goal: Option<(i32, i32)>,
}

/// An attack-moving unit without a target whose goal is farther than this from the
/// nearest visible enemy is redirected toward it, pixels.
const REDIRECT: i32 = 128;

impl Builtin {
    pub fn new() -> Self {
        Builtin::default()
    }

    fn fallback_goal(obs: &Observation, player: PlayerId) -> (i32, i32) {
        let name = format!("p{player}_goal");
        match obs.map.region(&name) {
            Some(r) => r.rect.centre(),
            None => (obs.map.width as i32 / 2, obs.map.height as i32 / 2),
        }
    }

    fn nearest<'a>(u: &UnitState, enemies: &'a [UnitState]) -> Option<&'a UnitState> {
        enemies
            .iter()
            .min_by_key(|e| (approx_distance(e.x - u.x, e.y - u.y), e.id))
    }
}

impl Agent for Builtin {
    fn name(&self) -> String {
        "builtin".into()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.player = info.player;
        self.goal = None;
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let player = obs.player;
        let fallback = *self
            .goal
            .get_or_insert_with(|| Builtin::fallback_goal(obs, player));
        for (rank, u) in obs.own.iter().enumerate() {
            // Only idle units and attack-moving units without a target may need an order;
            // the latter are checked for a redirect every 8 frames, staggered by the unit's
            // rank among its side's (by id, the sides of a mirrored map were checked on
            // different frames and the first to turn at the enemy won most fights).
            let candidate = match u.order {
                Order::Idle => u.order_target.is_none(),
                Order::AttackMove => {
                    u.order_target.is_none() && (obs.frame as usize + rank) % 8 == 0
                }
                _ => false,
            };
            // The unit type is looked up only for candidates (most units are not).
            let d = u.unit_type.data();
            if !candidate || u.attacking || d.weapon.is_none() || d.building {
                continue;
            }
            let goal = match Builtin::nearest(u, &obs.enemies) {
                Some(e) => (e.x, e.y),
                None => fallback,
            };
            let reissue = match u.order {
                Order::Idle => u.order_target.is_none(),
                Order::AttackMove => {
                    u.order_target.is_none()
                        && u.order_position
                            .is_none_or(|p| approx_distance(p.x - goal.0, p.y - goal.1) > REDIRECT)
                }
                _ => false,
            };
            if reissue && !u.attacking {
                out.push(Command::AttackMove {
                    unit: u.id,
                    x: goal.0,
                    y: goal.1,
                });
            }
        }
    }
}
