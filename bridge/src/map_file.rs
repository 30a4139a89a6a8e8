//! `--save-map`: a real map as an emulator map file (`maps/*.json`, `qsrmicro::sim::MapFile`),
//! so the learned bot can play where a replay's trace was recorded.
//!
//! The file has BWAPI's walkability (`walk_rows`, 8 px), the start locations
//! (`start_<i>`) and BWAPI's accessible regions (`bwapi_region_<id>`) as regions, and the
//! units of modelled types as the players' starting units: player 0 is the chosen BWAPI
//! player (the relay's own in a game, the recorded one in a replay), player 1 every other
//! playing player. `p1_goal` is player 0's start location, `p0_goal` player 1's, so the
//! `builtin` opponent attack-moves on player 0's base. Both sides have fog of war; the
//! score is kills; the episode ends when a side is eliminated or at the frame limit.
//! What was left out (types qsrmicro does not model, or that the emulator refuses:
//! line splash, bouncing attacks) is listed in `description`.

use crate::convert::{ConvertedUnits, convert_units, display_map_name, map_info};
use crate::source::GameSource;
use anyhow::Context;
use qsrmicro::game::{Rect, Region, Splash, UnitState};
use qsrmicro::sim::{EndConditions, MapFile, Placement, PlayerSpec, Scenario, Scoring, Vision};
use std::collections::BTreeMap;
use std::path::Path;

/// Frame limit of a saved map unless told otherwise: 10 minutes at "Fastest" (frames).
pub const DEFAULT_FRAME_LIMIT: u32 = 14_400;

/// A real map saved for the emulator, and what was left out of it.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedMap {
    pub file: MapFile,
    /// BWAPI player that became player 0.
    pub player: i32,
    /// Units left out, by BWAPI type name: count.
    pub skipped: BTreeMap<String, usize>,
}

/// The BWAPI player a saved map makes player 0 when none is chosen: the client's own in
/// a game, else the first playing player that has units of modelled types.
pub fn default_player(src: &impl GameSource) -> Option<i32> {
    if let Some(me) = src.self_player() {
        return Some(me);
    }
    let conv = convert_units(src);
    src.players()
        .iter()
        .filter(|p| !p.neutral && p.participating)
        .map(|p| p.id)
        .find(|&id| conv.units.iter().any(|u| i32::from(u.player) == id))
}

fn splash_refused(u: &UnitState) -> bool {
    matches!(
        u.unit_type.data().weapon.map(|w| w.splash),
        Some(Splash::Line { .. } | Splash::Bounce { .. })
    )
}

/// Builds the map file from a BWAPI state, with BWAPI player `player` as player 0.
pub fn saved_map(src: &impl GameSource, player: i32, frame_limit: u32) -> SavedMap {
    let ConvertedUnits {
        units, mut skipped, ..
    } = convert_units(src);
    let mut info = map_info(src);
    info.name = display_map_name(src);
    let mut players = [side(), side()];
    let mut centre = [(0i64, 0i64, 0i64); 2];
    for u in &units {
        if splash_refused(u) {
            *skipped.entry(u.unit_type.name().to_string()).or_default() += 1;
            continue;
        }
        let side = usize::from(i32::from(u.player) != player);
        players[side].units.push(Placement {
            unit_type: u.unit_type,
            count: 1,
            x: Some(u.x),
            y: Some(u.y),
            region: None,
        });
        let c = &mut centre[side];
        *c = (c.0 + i64::from(u.x), c.1 + i64::from(u.y), c.2 + 1);
    }
    // Goals: the start location nearest each side's units.
    let starts: Vec<Rect> = info
        .regions
        .iter()
        .filter(|r| r.name.starts_with("start_"))
        .map(|r| r.rect)
        .collect();
    let nearest = |(x, y, n): (i64, i64, i64)| -> Option<Rect> {
        if n == 0 {
            return None;
        }
        let (cx, cy) = (x / n, y / n);
        starts.iter().copied().min_by_key(|r| {
            let (rx, ry) = r.centre();
            (i64::from(rx) - cx).pow(2) + (i64::from(ry) - cy).pow(2)
        })
    };
    let home = nearest(centre[0]);
    let away = nearest(centre[1]).or_else(|| {
        let h = home?;
        starts.iter().copied().max_by_key(|r| {
            let ((rx, ry), (hx, hy)) = (r.centre(), h.centre());
            (i64::from(rx - hx)).pow(2) + (i64::from(ry - hy)).pow(2)
        })
    });
    if let (Some(home), Some(away)) = (home, away) {
        info.regions.push(Region {
            name: "p0_goal".into(),
            rect: away,
        });
        info.regions.push(Region {
            name: "p1_goal".into(),
            rect: home,
        });
    }
    let left_out = if skipped.is_empty() {
        "nothing".to_string()
    } else {
        skipped
            .iter()
            .map(|(k, v)| format!("{v} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let file = MapFile {
        name: info.name.clone(),
        description: format!(
            "Saved from BWAPI: map file `{}`, frame {}; player 0 is BWAPI player {player}, \
             player 1 the other players; left out: {left_out}.",
            src.map_file_name(),
            src.frame()
        ),
        width: info.width,
        height: info.height,
        walk_rows: Some(info.walk.to_rows()),
        walls: Vec::new(),
        regions: info.regions,
        players,
        opponent: "builtin".into(),
        waves: Vec::new(),
        triggers: Vec::new(),
        scoring: Scoring::Kills,
        end: EndConditions {
            eliminated: vec![0, 1],
            reached: Vec::new(),
            frame_limit,
        },
    };
    SavedMap {
        file,
        player,
        skipped,
    }
}

/// Writes the saved map as pretty JSON, after checking that the emulator loads it; the
/// error names the file.
pub fn write_map(
    src: &impl GameSource,
    player: i32,
    frame_limit: u32,
    path: &Path,
) -> anyhow::Result<SavedMap> {
    let m = saved_map(src, player, frame_limit);
    let origin = path.display().to_string();
    Scenario::from_file(m.file.clone(), &origin)
        .with_context(|| format!("the map saved from `{}`", src.map_file_name()))?;
    let json = serde_json::to_string_pretty(&m.file)?;
    std::fs::write(path, json).with_context(|| format!("writing map {origin}"))?;
    Ok(m)
}

/// Reads a saved map back as the emulator does; the error names the file and the field.
pub fn read_map(path: &Path) -> anyhow::Result<Scenario> {
    Ok(Scenario::load(path)?)
}

/// A player side with fog of war and no units yet.
fn side() -> PlayerSpec {
    PlayerSpec {
        units: Vec::new(),
        vision: Vision::Units,
    }
}
