//! The [`GameSource`] and [`CommandSink`] of a live rsbwapi `Game` (a running StarCraft
//! with BWAPI 4.4, or OpenBW, in client mode).

use crate::commands::{CommandSink, Rejected};
use crate::source::{GameSource, RawPlayer, RawRegion, RawUnit};
use qsrmicro::game::Command;
use rsbwapi::{Game, Position, Unit, WalkPosition};

/// A live game, read through rsbwapi's accessors.
pub struct LiveGame<'a>(pub &'a Game);

fn pos(p: Option<Position>) -> Option<(i32, i32)> {
    p.map(|p| (p.x, p.y))
}

/// A unit through rsbwapi, with BWAPI's ids.
pub fn raw_unit(u: &Unit) -> RawUnit {
    let v = u.get_velocity();
    let p = u.get_position();
    RawUnit {
        id: u.get_id() as u32,
        bwapi_type: u.get_type() as i32,
        player: u.get_player().get_id() as i32,
        x: p.x,
        y: p.y,
        vx: v.x,
        vy: v.y,
        angle: u.get_angle(),
        hp: u.get_hit_points(),
        shields: u.get_shields(),
        ground_cooldown: u.get_ground_weapon_cooldown(),
        // rsbwapi names BWAPI's isAttackFrame `is_attack_game`.
        attack_frame: u.is_attack_game(),
        order: u.get_order() as i32,
        order_target: u.get_order_target().map(|t| t.get_id() as u32),
        order_target_position: pos(u.get_order_target_position()),
        target: u.get_target().map(|t| t.get_id() as u32),
        target_position: pos(u.get_target_position()),
        completed: u.is_completed(),
    }
}

impl GameSource for LiveGame<'_> {
    fn map_name(&self) -> String {
        self.0.map_name()
    }

    fn map_file_name(&self) -> String {
        self.0.map_file_name()
    }

    fn map_size_tiles(&self) -> (u32, u32) {
        (
            self.0.map_width().max(0) as u32,
            self.0.map_height().max(0) as u32,
        )
    }

    fn is_walkable(&self, wx: u32, wy: u32) -> bool {
        self.0.is_walkable(WalkPosition {
            x: wx as i32,
            y: wy as i32,
        })
    }

    fn regions(&self) -> Vec<RawRegion> {
        (0..5000u16)
            .map_while(|id| self.0.get_region(id))
            .map(|r| RawRegion {
                id: r.get_id(),
                left: r.get_bounds_left(),
                top: r.get_bounds_top(),
                right: r.get_bounds_right(),
                bottom: r.get_bounds_bottom(),
                accessible: r.is_accessible(),
            })
            .collect()
    }

    fn start_locations(&self) -> Vec<(i32, i32)> {
        self.0
            .get_start_locations()
            .into_iter()
            .map(|t| (t.x, t.y))
            .collect()
    }

    fn units(&self) -> Vec<RawUnit> {
        self.0.get_all_units().iter().map(raw_unit).collect()
    }

    fn players(&self) -> Vec<RawPlayer> {
        self.0
            .get_players()
            .into_iter()
            .map(|p| RawPlayer {
                id: p.get_id() as i32,
                name: p.get_name(),
                race: p.get_race() as i32,
                neutral: p.is_neutral(),
                participating: !p.is_observer(),
                left: p.left_game(),
            })
            .collect()
    }

    fn self_player(&self) -> Option<i32> {
        if self.0.is_replay() {
            None
        } else {
            self.0.self_().map(|p| p.get_id() as i32)
        }
    }

    fn frame(&self) -> i32 {
        self.0.get_frame_count()
    }

    fn is_replay(&self) -> bool {
        self.0.is_replay()
    }

    fn random_seed(&self) -> u32 {
        self.0.get_random_seed()
    }
}

/// Issues checked commands through rsbwapi (sent to BWAPI at the end of the frame).
pub struct LiveSink<'a>(pub &'a Game);

impl CommandSink for LiveSink<'_> {
    fn issue(&mut self, cmd: &Command) -> Result<(), Rejected> {
        let unit = cmd.unit();
        // `commands::check` has verified that the ids are units of this frame, so they are
        // valid BWAPI indices (rsbwapi's `get_unit` indexes its table without a check).
        let u = self
            .0
            .get_unit(unit as usize)
            .ok_or(Rejected::NoSuchUnit(unit))?;
        let result = match *cmd {
            Command::Move { x, y, .. } => u.move_(Position { x, y }),
            Command::AttackMove { x, y, .. } => u.attack(Position { x, y }),
            Command::Stop { .. } => u.stop(),
            Command::Hold { .. } => u.hold_position(),
            Command::Patrol { x, y, .. } => u.patrol(Position { x, y }),
            Command::Attack { target, .. } => {
                let t = self
                    .0
                    .get_unit(target as usize)
                    .ok_or(Rejected::NoSuchTarget { unit, target })?;
                u.attack(&t)
            }
        };
        match result {
            Ok(true) => Ok(()),
            Ok(false) => Err(Rejected::Refused {
                unit,
                reason: "BWAPI did not accept the command".into(),
            }),
            Err(e) => Err(Rejected::Refused {
                unit,
                reason: format!("{e:?}"),
            }),
        }
    }
}
