//! The reward a learner is paid each frame, read from its observations only: kills and
//! losses from the score, damage dealt and taken from the health (hit points + shields) of
//! the units seen in consecutive frames, a little for every frame alive, progress toward
//! the map's `p0_goal` region, and a bonus for a win at the end.

use crate::game::{Observation, PlayerId, UnitId};
use serde::{Deserialize, Serialize};

/// Reward weights.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reward {
    /// Per enemy killed.
    pub kill: f32,
    /// Per own unit lost (usually ≤ 0).
    pub loss: f32,
    /// Per own unit alive, per frame.
    pub alive: f32,
    /// Per hit point (or shield point) of damage dealt to a visible enemy.
    pub dealt: f32,
    /// Per hit point (or shield point) of damage taken (usually ≤ 0).
    pub taken: f32,
    /// Once, when the episode ends in a win.
    pub win: f32,
    /// Per pixel an own unit comes closer to the `p0_goal` region's centre.
    pub progress: f32,
}

impl Reward {
    /// Kiting (the thesis's): 1 per kill and 0.002 per frame alive (about 0.2 per 100
    /// frames, the time of a kite).
    pub const KILLS: Reward = Reward {
        kill: 1.0,
        loss: 0.0,
        alive: 0.002,
        dealt: 0.0,
        taken: 0.0,
        win: 0.0,
        progress: 0.0,
    };
    /// A fight to win (2 Dragoons vs 3 Hydralisks): damage dealt minus damage taken, 1/100
    /// per hit point, and 2 for a win.
    pub const FIGHT: Reward = Reward {
        kill: 0.0,
        loss: 0.0,
        alive: 0.0,
        dealt: 0.01,
        taken: -0.01,
        win: 2.0,
        progress: 0.0,
    };
    /// The corridors (The Fall of the Empire): 1 per kill, −1 per loss, and 1/100 per pixel
    /// of progress toward the goal.
    pub const CORRIDORS: Reward = Reward {
        kill: 1.0,
        loss: -1.0,
        alive: 0.0,
        dealt: 0.0,
        taken: 0.0,
        win: 0.0,
        progress: 0.01,
    };
}

/// What the reward needs from the previous frame.
#[derive(Clone, Debug, Default)]
pub struct RewardMemo {
    kills: u32,
    losses: u32,
    /// (unit, hit points + shields), own and enemy, last frame.
    own: Vec<(UnitId, i32, f64)>,
    enemies: Vec<(UnitId, i32)>,
    started: bool,
}

impl RewardMemo {
    pub fn clear(&mut self) {
        *self = RewardMemo::default();
    }

    /// The reward of the frame from the last observation to `obs`, and the memo moved on.
    pub fn step(&mut self, w: &Reward, obs: &Observation, me: PlayerId) -> f32 {
        let goal = if w.progress != 0.0 {
            let name = ["p0_goal", "p1_goal"][me.min(1) as usize];
            obs.map.region(name).map(|g| g.rect.centre())
        } else {
            None
        };
        let dist = |x: i32, y: i32| {
            goal.map_or(0.0, |(gx, gy): (i32, i32)| {
                (((gx - x) as f64).powi(2) + ((gy - y) as f64).powi(2)).sqrt()
            })
        };
        let mut r = 0.0f32;
        if self.started {
            r += w.kill * obs.score.kills.saturating_sub(self.kills) as f32;
            r += w.loss * obs.score.losses.saturating_sub(self.losses) as f32;
            if w.dealt != 0.0 {
                for e in &obs.enemies {
                    if let Some(&(_, before)) = self.enemies.iter().find(|p| p.0 == e.id) {
                        r += w.dealt * (before - (e.hp + e.shields)).max(0) as f32;
                    }
                }
            }
            for u in &obs.own {
                if let Some(&(_, before, d)) = self.own.iter().find(|p| p.0 == u.id) {
                    r += w.taken * (before - (u.hp + u.shields).max(0)).max(0) as f32;
                    if u.hp > 0 {
                        r += w.progress * (d - dist(u.x, u.y)) as f32;
                    }
                }
            }
        }
        r += w.alive * obs.own.iter().filter(|u| u.hp > 0).count() as f32;
        self.started = true;
        self.kills = obs.score.kills;
        self.losses = obs.score.losses;
        self.own.clear();
        self.own.extend(
            obs.own
                .iter()
                .map(|u| (u.id, u.hp + u.shields, dist(u.x, u.y))),
        );
        self.enemies.clear();
        self.enemies
            .extend(obs.enemies.iter().map(|u| (u.id, u.hp + u.shields)));
        r
    }

    /// The reward of the end of the episode, as its final score gives it: kills and
    /// losses since the last frame seen, and the win bonus.
    pub fn end(&self, w: &Reward, kills: u32, losses: u32, won: bool) -> f32 {
        w.kill * kills.saturating_sub(self.kills) as f32
            + w.loss * losses.saturating_sub(self.losses) as f32
            + if won { w.win } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{Score, UnitState, UnitType};

    fn obs(own: Vec<UnitState>, enemies: Vec<UnitState>, kills: u32) -> Observation {
        Observation {
            own,
            enemies,
            score: Score { kills, losses: 0 },
            ..Observation::default()
        }
    }

    #[test]
    fn the_reward_pays_kills_damage_and_survival_from_consecutive_frames() {
        let me = UnitState::new(1, UnitType::ProtossDragoon, 0, 100, 100);
        let foe = UnitState::new(9, UnitType::ZergHydralisk, 1, 200, 100);
        let w = Reward {
            kill: 1.0,
            loss: 0.0,
            alive: 0.5,
            dealt: 0.01,
            taken: -0.02,
            win: 3.0,
            progress: 0.0,
        };
        let mut m = RewardMemo::default();
        // The first frame pays only for being alive.
        assert_eq!(
            m.step(&w, &obs(vec![me.clone()], vec![foe.clone()], 0), 0),
            0.5
        );
        let mut hurt = foe.clone();
        hurt.hp -= 20;
        let mut hit = me.clone();
        hit.shields -= 10;
        let r = m.step(&w, &obs(vec![hit], vec![hurt], 1), 0);
        assert!((r - (0.5 + 1.0 + 0.2 - 0.2)).abs() < 1e-6, "{r}");
        // The end pays the kills since the last frame and the win.
        assert_eq!(m.end(&w, 3, 0, true), 2.0 + 3.0);
    }
}
