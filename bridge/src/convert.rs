//! BWAPI's state → qsrmicro's vocabulary: the map (size, 8 px walkability, regions), units
//! (`UnitState`, known types only) and the protocol's `start` / `frame` messages.

use crate::source::{GameSource, RawUnit};
use qsrmicro::game::{
    FRAMES_PER_SECOND, MapInfo, Order, PlayerId, Position, Race, Rect, Region, Score, UnitState,
    UnitType, WalkGrid,
};
use qsrmicro::protocol::{FrameUpdate, PROTOCOL_VERSION, PlayerInfo, Start};
use std::collections::BTreeMap;

/// BWAPI `Order` ids the relay distinguishes (BWAPI 4.4 `Orders::Enum`).
pub mod orders {
    pub const STOP: i32 = 1;
    pub const GUARD: i32 = 2;
    pub const PLAYER_GUARD: i32 = 3;
    pub const MOVE: i32 = 6;
    pub const ATTACK1: i32 = 8;
    pub const ATTACK2: i32 = 9;
    pub const ATTACK_UNIT: i32 = 10;
    pub const ATTACK_FIXED_RANGE: i32 = 11;
    pub const ATTACK_MOVE: i32 = 14;
    pub const HOLD_POSITION: i32 = 107;
    pub const PATROL: i32 = 152;
}

/// qsrmicro's order for a BWAPI order id.
///
/// Simplification: BW has ~190 orders; everything but moving, attacking a unit,
/// attack-moving, holding position and patrolling (gathering, building, casting,
/// guarding …) is `Idle` here.
pub fn order_of(bwapi_order: i32) -> Order {
    match bwapi_order {
        orders::MOVE => Order::Move,
        orders::ATTACK1 | orders::ATTACK2 | orders::ATTACK_UNIT | orders::ATTACK_FIXED_RANGE => {
            Order::AttackUnit
        }
        orders::ATTACK_MOVE => Order::AttackMove,
        orders::HOLD_POSITION => Order::Hold,
        orders::PATROL => Order::Patrol,
        _ => Order::Idle,
    }
}

/// qsrmicro's race for a BWAPI race id (0 Zerg, 1 Terran, 2 Protoss).
pub fn race_of(bwapi_race: i32) -> Option<Race> {
    match bwapi_race {
        0 => Some(Race::Zerg),
        1 => Some(Race::Terran),
        2 => Some(Race::Protoss),
        _ => None,
    }
}

/// BWAPI's name of a unit type id (`Zerg_Hatchery`), or `#<id>` for an id BWAPI lacks.
pub fn bwapi_type_name(id: i32) -> String {
    use num_traits::FromPrimitive;
    match bwapi_wrapper::prelude::UnitType::from_i32(id) {
        Some(t) => format!("{t:?}"),
        None => format!("#{id}"),
    }
}

/// A readable map name: the in-game name without StarCraft's colour codes (control
/// characters); the file name without extension when the name is not valid UTF-8 (maps
/// often use a Korean code page).
pub fn display_map_name(src: &impl GameSource) -> String {
    let name: String = src.map_name().chars().filter(|c| !c.is_control()).collect();
    let name = name.trim().to_string();
    if !name.is_empty() && !name.contains('\u{FFFD}') {
        return name;
    }
    let file = src.map_file_name();
    let stem = std::path::Path::new(&file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if stem.is_empty() { name } else { stem }
}

/// The map as qsrmicro sees it: size in pixels, BWAPI's walk tiles (8 px), and as named
/// regions the start locations (`start_<i>`, the 4 × 3 build-tile depot spot) and BWAPI's
/// accessible regions (`bwapi_region_<id>`, their bounding boxes).
pub fn map_info(src: &impl GameSource) -> MapInfo {
    let (tw, th) = src.map_size_tiles();
    let (pw, ph) = src.map_size_px();
    let mut map = MapInfo::open(&display_map_name(src), pw, ph);
    let mut walk = WalkGrid::open(tw * 4, th * 4);
    for wy in 0..th * 4 {
        for wx in 0..tw * 4 {
            walk.set(wx as i32, wy as i32, src.is_walkable(wx, wy));
        }
    }
    map.walk = walk;
    for (i, (x, y)) in src.start_locations().into_iter().enumerate() {
        map.regions.push(Region {
            name: format!("start_{i}"),
            rect: Rect::new(x * 32, y * 32, x * 32 + 4 * 32 - 1, y * 32 + 3 * 32 - 1),
        });
    }
    // BWAPI's region bounds end one pixel past the region (rightMost = 4096 on a
    // 4096 px map); qsrmicro's rects include both edges.
    for r in src.regions() {
        let right = (r.right - 1).min(pw as i32 - 1);
        let bottom = (r.bottom - 1).min(ph as i32 - 1);
        if r.accessible && right >= r.left && bottom >= r.top {
            map.regions.push(Region {
                name: format!("bwapi_region_{}", r.id),
                rect: Rect::new(r.left.max(0), r.top.max(0), right, bottom),
            });
        }
    }
    map
}

/// Units converted to `UnitState`, and what was left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConvertedUnits {
    pub units: Vec<UnitState>,
    /// Units of types qsrmicro does not model, by BWAPI type name: count.
    pub skipped: BTreeMap<String, usize>,
    /// Units of neutral or out-of-range players (minerals, critters …), not counted above.
    pub neutral: usize,
}

impl ConvertedUnits {
    pub fn skipped_total(&self) -> usize {
        self.skipped.values().sum()
    }
}

/// Converts one unit, or names its BWAPI type if qsrmicro does not know it.
pub fn unit_state(u: &RawUnit) -> Result<UnitState, String> {
    let t = u16::try_from(u.bwapi_type)
        .ok()
        .and_then(UnitType::from_bwapi_id)
        .ok_or_else(|| bwapi_type_name(u.bwapi_type))?;
    let order = order_of(u.order);
    Ok(UnitState {
        id: u.id,
        unit_type: t,
        player: u.player.clamp(0, 255) as PlayerId,
        x: u.x,
        y: u.y,
        vx: finite(u.vx),
        vy: finite(u.vy),
        angle: finite(u.angle),
        hp: u.hp,
        shields: u.shields,
        cooldown: u.ground_cooldown,
        attacking: u.attack_frame,
        order,
        order_target: if order == Order::AttackUnit {
            u.order_target.or(u.target)
        } else {
            None
        },
        order_position: match order {
            Order::Move | Order::AttackMove | Order::Patrol => u
                .order_target_position
                .or(u.target_position)
                .map(|(x, y)| Position::new(x, y)),
            _ => None,
        },
        visible: true,
    })
}

/// JSON has no NaN or infinity: a non-finite BWAPI double becomes 0.
fn finite(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

/// Converts every unit of playing (non-neutral) players; unknown types are skipped and
/// counted, never an error.
pub fn convert_units(src: &impl GameSource) -> ConvertedUnits {
    let playing: Vec<i32> = src
        .players()
        .iter()
        .filter(|p| !p.neutral)
        .map(|p| p.id)
        .collect();
    let mut out = ConvertedUnits::default();
    for u in src.units() {
        if !playing.contains(&u.player) || !(0..=255).contains(&u.player) {
            out.neutral += 1;
            continue;
        }
        match unit_state(&u) {
            Ok(s) => out.units.push(s),
            Err(name) => *out.skipped.entry(name).or_default() += 1,
        }
    }
    out
}

/// The `start` message for the bot that plays `self_player`.
pub fn start_message(
    src: &impl GameSource,
    units: &ConvertedUnits,
    self_player: PlayerId,
) -> Start {
    Start {
        protocol: PROTOCOL_VERSION,
        map: map_info(src),
        players: src
            .players()
            .into_iter()
            .filter(|p| !p.neutral && p.participating && (0..=255).contains(&p.id))
            .map(|p| PlayerInfo {
                id: p.id as PlayerId,
                name: p.name,
                race: race_of(p.race),
            })
            .collect(),
        self_player,
        unit_types: Start::unit_types_of(units.units.iter().map(|u| u.unit_type)),
        // Simplification: BWAPI does not tell the game speed; "Fastest" is assumed.
        frame_rate: FRAMES_PER_SECOND,
        lockstep: false,
        deadline_ms: None,
        seed: None,
    }
}

/// The `frame` message: the converted units and the running score.
pub fn frame_message(src: &impl GameSource, units: &ConvertedUnits, score: Score) -> FrameUpdate {
    FrameUpdate {
        frame: src.frame().max(0) as u32,
        units: units.units.clone(),
        score,
    }
}
