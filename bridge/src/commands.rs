//! The bot's commands, checked against the current frame and applied to the game.

use qsrmicro::game::{Command, PlayerId, UnitState};

/// Why a command was not applied (sent back to the bot as an `error`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    #[error("command for unit {0}: no such unit is visible this frame")]
    NoSuchUnit(u32),
    #[error("command for unit {unit}: it belongs to player {owner}, the bot plays {player}")]
    NotOwn {
        unit: u32,
        owner: PlayerId,
        player: PlayerId,
    },
    #[error("attack by unit {unit}: target {target} is not visible this frame")]
    NoSuchTarget { unit: u32, target: u32 },
    #[error("command for unit {unit}: point ({x}, {y}) is off the {w}×{h} px map")]
    OffMap {
        unit: u32,
        x: i32,
        y: i32,
        w: u32,
        h: u32,
    },
    #[error("command for unit {unit}: BWAPI refused it: {reason}")]
    Refused { unit: u32, reason: String },
}

/// Checks a command against this frame's units (the bot's player owns the unit, the
/// target is visible, the point is on the map).
pub fn check(
    cmd: &Command,
    units: &[UnitState],
    player: PlayerId,
    map_px: (u32, u32),
) -> Result<(), Rejected> {
    let unit = cmd.unit();
    let u = units
        .iter()
        .find(|u| u.id == unit)
        .ok_or(Rejected::NoSuchUnit(unit))?;
    if u.player != player {
        return Err(Rejected::NotOwn {
            unit,
            owner: u.player,
            player,
        });
    }
    if let Command::Attack { target, .. } = *cmd
        && !units.iter().any(|t| t.id == target)
    {
        return Err(Rejected::NoSuchTarget { unit, target });
    }
    if let Some(p) = cmd.point() {
        let (w, h) = map_px;
        if p.x < 0 || p.y < 0 || p.x as u32 >= w || p.y as u32 >= h {
            return Err(Rejected::OffMap {
                unit,
                x: p.x,
                y: p.y,
                w,
                h,
            });
        }
    }
    Ok(())
}

/// Where checked commands go: the live game, or a recorder in tests.
pub trait CommandSink {
    fn issue(&mut self, cmd: &Command) -> Result<(), Rejected>;
}

/// Checks and issues every command; returns the rejections (the rest were issued).
pub fn apply(
    sink: &mut impl CommandSink,
    cmds: &[Command],
    units: &[UnitState],
    player: PlayerId,
    map_px: (u32, u32),
) -> Vec<Rejected> {
    let mut rejected = Vec::new();
    for c in cmds {
        if let Err(e) = check(c, units, player, map_px).and_then(|()| sink.issue(c)) {
            rejected.push(e);
        }
    }
    rejected
}
