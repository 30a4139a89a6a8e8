//! Scenario (map) files: terrain, regions, initial units, the opponent, the script
//! (spawn waves, triggers), scoring and end conditions. The format is documented in
//! `maps/README.md`; a malformed file gets an error naming the file and the field.

use super::pathing::Terrain;
use crate::game::{MapInfo, PlayerId, Rect, Region, Splash, UnitType, WALK_TILE, WalkGrid};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// How an episode is scored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scoring {
    /// Enemy units killed by player 0.
    Kills,
    /// 1 when player 0 wins, 0 otherwise.
    WinLoss,
}

/// A map file that cannot be used, naming the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {field}: {message}")]
    Invalid {
        file: String,
        /// The field path, e.g. `waves[1].every` (`.` for the whole file).
        field: String,
        message: String,
    },
}

/// One group of units to place: `count` units of `type` at a point or in a region.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    #[serde(rename = "type")]
    pub unit_type: UnitType,
    #[serde(default = "one")]
    pub count: u32,
    /// Centre, pixels (with `y`); or give `region`.
    #[serde(default)]
    pub x: Option<i32>,
    #[serde(default)]
    pub y: Option<i32>,
    /// A named region: units are placed at seeded random points in it.
    #[serde(default)]
    pub region: Option<String>,
}

fn one() -> u32 {
    1
}

/// The side of one player.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayerSpec {
    /// Units at frame 0.
    #[serde(default)]
    pub units: Vec<Placement>,
    /// `"units"` (fog of war: sight ranges of own units) or `"full"` (sees every unit;
    /// BW micro maps give the computer side map-wide vision through triggers).
    #[serde(default)]
    pub vision: Vision,
}

/// What a player sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Vision {
    #[default]
    Units,
    Full,
}

/// Timed, escalating spawn waves: wave k (k = 0, 1, …) appears at frame `start + k·every`
/// with `min(count + k·growth, max_count)` units of each placement's type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wave {
    pub player: PlayerId,
    /// Unit type of every unit of the wave.
    pub unit_type: UnitType,
    /// Frame of the first wave.
    #[serde(default)]
    pub start: u32,
    /// Frames between waves (≥ 1).
    pub every: u32,
    /// Units in the first wave.
    pub count: u32,
    /// Units added per wave.
    #[serde(default)]
    pub growth: u32,
    /// Cap on the units of one wave.
    #[serde(default = "max_count")]
    pub max_count: u32,
    /// Number of waves (absent: endless).
    #[serde(default)]
    pub waves: Option<u32>,
    /// Spawn regions, used in turn (wave k uses `regions[k % len]`).
    pub regions: Vec<String>,
}

fn max_count() -> u32 {
    u32::MAX
}

/// When a trigger fires.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Condition {
    /// A unit of `player` has its centre in `region`.
    Entered { player: PlayerId, region: String },
    /// No living unit of `player` is in `region`.
    Cleared { player: PlayerId, region: String },
    /// Frame `frame` is reached.
    Frame { frame: u32 },
}

/// A one-shot script event: when `when` holds (and the trigger named `after`, if any,
/// has fired on an earlier frame), spawn `spawn`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trigger {
    pub name: String,
    pub when: Condition,
    #[serde(default)]
    pub after: Option<String>,
    /// Units to spawn.
    #[serde(default)]
    pub spawn: Vec<Spawn>,
}

/// Units a trigger adds for a player (a [`Placement`] with its player).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spawn {
    pub player: PlayerId,
    #[serde(rename = "type")]
    pub unit_type: UnitType,
    #[serde(default = "one")]
    pub count: u32,
    #[serde(default)]
    pub x: Option<i32>,
    #[serde(default)]
    pub y: Option<i32>,
    #[serde(default)]
    pub region: Option<String>,
}

impl Spawn {
    /// The placement part.
    pub fn placement(&self) -> Placement {
        Placement {
            unit_type: self.unit_type,
            count: self.count,
            x: self.x,
            y: self.y,
            region: self.region.clone(),
        }
    }
}

/// A region a player wins by reaching.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reach {
    pub player: PlayerId,
    pub region: String,
}

/// When an episode ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndConditions {
    /// Players whose elimination ends the episode (the other player wins). A player
    /// counts as eliminated when it has no living unit and nothing left to spawn for it.
    #[serde(default)]
    pub eliminated: Vec<PlayerId>,
    /// A unit of `player` in `region` ends the episode with `player` winning.
    #[serde(default)]
    pub reached: Vec<Reach>,
    /// Guard: the episode ends without winner at this frame.
    pub frame_limit: u32,
}

/// The map file as written (see `maps/README.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Size in pixels (multiples of 8).
    pub width: u32,
    pub height: u32,
    /// Optional walkability rows (`.` walkable, `#` blocked), one per 8 px row.
    #[serde(default)]
    pub walk_rows: Option<Vec<String>>,
    /// Walls in pixels (inclusive edges); every walk tile they touch is blocked.
    #[serde(default)]
    pub walls: Vec<Rect>,
    #[serde(default)]
    pub regions: Vec<Region>,
    /// Players 0 (the agent under test) and 1 (the computer side).
    pub players: [PlayerSpec; 2],
    /// Agent spec of player 1, e.g. `"builtin"`.
    pub opponent: String,
    #[serde(default)]
    pub waves: Vec<Wave>,
    #[serde(default)]
    pub triggers: Vec<Trigger>,
    pub scoring: Scoring,
    pub end: EndConditions,
}

/// A parsed, validated map file, ready to start episodes from.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub(crate) file: Arc<MapFile>,
    pub(crate) map: Arc<MapInfo>,
    pub(crate) terrain: Arc<Terrain>,
    origin: String,
}

impl Scenario {
    /// Reads and validates a map file.
    pub fn load(path: &Path) -> Result<Scenario, MapError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Io {
            file: origin.clone(),
            source,
        })?;
        Scenario::from_json(&text, &origin)
    }

    /// Parses and validates map-file text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<Scenario, MapError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let file: MapFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            MapError::Invalid {
                file: origin.to_string(),
                field: path,
                message: inner.to_string(),
            }
        })?;
        Scenario::from_file(file, origin)
    }

    /// Validates a parsed map file.
    pub fn from_file(file: MapFile, origin: &str) -> Result<Scenario, MapError> {
        let err = |field: &str, message: String| MapError::Invalid {
            file: origin.to_string(),
            field: field.to_string(),
            message,
        };
        let t = WALK_TILE as u32;
        if file.width == 0 || file.height == 0 || file.width % t != 0 || file.height % t != 0 {
            return Err(err(
                "width",
                format!(
                    "map size {}×{} px must be positive multiples of 8",
                    file.width, file.height
                ),
            ));
        }
        if file.width > 8192 || file.height > 8192 {
            return Err(err(
                "width",
                "maps are at most 8192 px a side (256 build tiles)".into(),
            ));
        }
        let (tw, th) = (file.width / t, file.height / t);
        let mut walk = match &file.walk_rows {
            Some(rows) => {
                let g = WalkGrid::from_rows(rows).map_err(|m| err("walk_rows", m))?;
                if g.width != tw || g.height != th {
                    return Err(err(
                        "walk_rows",
                        format!(
                            "rows are {}×{} walk tiles, the map is {tw}×{th}",
                            g.width, g.height
                        ),
                    ));
                }
                g
            }
            None => WalkGrid::open(tw, th),
        };
        let inside = |r: &Rect| {
            r.left >= 0
                && r.top >= 0
                && r.left <= r.right
                && r.top <= r.bottom
                && r.right < file.width as i32
                && r.bottom < file.height as i32
        };
        for (i, w) in file.walls.iter().enumerate() {
            if !inside(w) {
                return Err(err(
                    &format!("walls[{i}]"),
                    format!(
                        "{w:?} is empty or outside the {}×{} px map",
                        file.width, file.height
                    ),
                ));
            }
            for ty in w.top / WALK_TILE..=w.bottom / WALK_TILE {
                for tx in w.left / WALK_TILE..=w.right / WALK_TILE {
                    walk.set(tx, ty, false);
                }
            }
        }
        for (i, r) in file.regions.iter().enumerate() {
            if !inside(&r.rect) {
                return Err(err(
                    &format!("regions[{i}]"),
                    format!("region `{}` is empty or outside the map", r.name),
                ));
            }
            if file.regions[..i].iter().any(|o| o.name == r.name) {
                return Err(err(
                    &format!("regions[{i}].name"),
                    format!("duplicate region `{}`", r.name),
                ));
            }
        }
        let known_regions = || {
            file.regions
                .iter()
                .map(|r| r.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let check_region = |field: &str, name: &str| -> Result<(), MapError> {
            if file.regions.iter().any(|r| r.name == name) {
                Ok(())
            } else {
                Err(err(
                    field,
                    format!("unknown region `{name}` (known: {})", known_regions()),
                ))
            }
        };
        let check_player = |field: &str, p: PlayerId| -> Result<(), MapError> {
            if p < 2 {
                Ok(())
            } else {
                Err(err(field, format!("player {p} is not 0 or 1")))
            }
        };
        // The Lurker's line splash and the Mutalisk's bounces are in the unit table but not
        // in the emulator: a map with either would score them as single-target units.
        let check_type = |field: &str, t: UnitType| -> Result<(), MapError> {
            let what = match t.data().weapon.map(|w| w.splash) {
                Some(Splash::Line { .. }) => "line splash",
                Some(Splash::Bounce { .. }) => "bouncing attack",
                _ => return Ok(()),
            };
            Err(err(
                field,
                format!(
                    "{}: its {what} is not emulated (the emulator would hit the main target \
                     only), so maps cannot use it",
                    t.name()
                ),
            ))
        };
        let check_placement = |field: &str, pl: &Placement| -> Result<(), MapError> {
            check_type(&format!("{field}.type"), pl.unit_type)?;
            match (&pl.region, pl.x, pl.y) {
                (Some(r), None, None) => check_region(&format!("{field}.region"), r),
                (None, Some(x), Some(y)) => {
                    if x < 0 || y < 0 || x >= file.width as i32 || y >= file.height as i32 {
                        Err(err(
                            &format!("{field}.x"),
                            format!("({x}, {y}) is outside the map"),
                        ))
                    } else {
                        Ok(())
                    }
                }
                _ => Err(err(field, "give either `x` and `y` or `region`".into())),
            }
            .and_then(|_| {
                if pl.count == 0 || pl.count > 500 {
                    Err(err(
                        &format!("{field}.count"),
                        format!("count {} is not in 1..=500", pl.count),
                    ))
                } else {
                    Ok(())
                }
            })
        };
        for (p, ps) in file.players.iter().enumerate() {
            for (i, pl) in ps.units.iter().enumerate() {
                check_placement(&format!("players[{p}].units[{i}]"), pl)?;
            }
        }
        if file.opponent.trim().is_empty() {
            return Err(err(
                "opponent",
                "empty agent spec (e.g. \"builtin\")".into(),
            ));
        }
        for (i, w) in file.waves.iter().enumerate() {
            let f = format!("waves[{i}]");
            check_player(&format!("{f}.player"), w.player)?;
            check_type(&format!("{f}.unit_type"), w.unit_type)?;
            if w.every == 0 {
                return Err(err(
                    &format!("{f}.every"),
                    "must be at least 1 frame".into(),
                ));
            }
            if w.count == 0 && w.growth == 0 {
                return Err(err(
                    &format!("{f}.count"),
                    "a wave of 0 units that never grows".into(),
                ));
            }
            if w.regions.is_empty() {
                return Err(err(
                    &format!("{f}.regions"),
                    "needs at least one spawn region".into(),
                ));
            }
            for (j, r) in w.regions.iter().enumerate() {
                check_region(&format!("{f}.regions[{j}]"), r)?;
            }
        }
        for (i, tr) in file.triggers.iter().enumerate() {
            let f = format!("triggers[{i}]");
            if file.triggers[..i].iter().any(|o| o.name == tr.name) {
                return Err(err(
                    &format!("{f}.name"),
                    format!("duplicate trigger `{}`", tr.name),
                ));
            }
            match &tr.when {
                Condition::Entered { player, region } | Condition::Cleared { player, region } => {
                    check_player(&format!("{f}.when.player"), *player)?;
                    check_region(&format!("{f}.when.region"), region)?;
                }
                Condition::Frame { .. } => {}
            }
            if let Some(a) = &tr.after
                && !file
                    .triggers
                    .iter()
                    .any(|o| &o.name == a && o.name != tr.name)
            {
                return Err(err(&format!("{f}.after"), format!("unknown trigger `{a}`")));
            }
            for (j, s) in tr.spawn.iter().enumerate() {
                check_player(&format!("{f}.spawn[{j}].player"), s.player)?;
                check_placement(&format!("{f}.spawn[{j}]"), &s.placement())?;
            }
        }
        for (i, p) in file.end.eliminated.iter().enumerate() {
            check_player(&format!("end.eliminated[{i}]"), *p)?;
        }
        for (i, r) in file.end.reached.iter().enumerate() {
            check_player(&format!("end.reached[{i}].player"), r.player)?;
            check_region(&format!("end.reached[{i}].region"), &r.region)?;
        }
        if file.end.frame_limit == 0 {
            return Err(err("end.frame_limit", "must be at least 1 frame".into()));
        }
        let map = MapInfo::new(
            &file.name,
            file.width,
            file.height,
            walk,
            file.regions.clone(),
        );
        let terrain = Arc::new(Terrain::new(&map));
        Ok(Scenario {
            file: Arc::new(file),
            map: Arc::new(map),
            terrain,
            origin: origin.to_string(),
        })
    }

    pub fn name(&self) -> &str {
        &self.file.name
    }
    /// Where the scenario was loaded from (a path, or what `from_json` was told).
    pub fn origin(&self) -> &str {
        &self.origin
    }
    pub fn map(&self) -> &Arc<MapInfo> {
        &self.map
    }
    /// Every unit type the scenario puts on the map, at frame 0, in waves or by triggers
    /// (each once, in order of first mention).
    pub fn unit_types(&self) -> Vec<UnitType> {
        let f = &self.file;
        let all = f
            .players
            .iter()
            .flat_map(|p| p.units.iter().map(|u| u.unit_type));
        let waves = f.waves.iter().map(|w| w.unit_type);
        let spawns = f
            .triggers
            .iter()
            .flat_map(|t| t.spawn.iter().map(|s| s.unit_type));
        let mut out: Vec<UnitType> = Vec::new();
        for t in all.chain(waves).chain(spawns) {
            if !out.contains(&t) {
                out.push(t);
            }
        }
        out
    }
    /// Agent spec of player 1.
    pub fn opponent(&self) -> &str {
        &self.file.opponent
    }
    pub fn scoring(&self) -> Scoring {
        self.file.scoring
    }
    /// The file as parsed.
    pub fn file(&self) -> &MapFile {
        &self.file
    }
    /// Units at frame 0 of player `p`.
    pub fn initial_units(&self, p: PlayerId) -> u32 {
        self.file.players[p as usize & 1]
            .units
            .iter()
            .map(|u| u.count)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = r#"{
        "name": "mini", "width": 256, "height": 256,
        "regions": [{"name": "a", "left": 0, "top": 0, "right": 63, "bottom": 63}],
        "players": [{"units": [{"type": "Protoss_Dragoon", "x": 40, "y": 40}]},
                    {"units": [{"type": "Zerg_Hydralisk", "region": "a", "count": 2}]}],
        "opponent": "builtin",
        "scoring": "win_loss",
        "end": {"eliminated": [0, 1], "frame_limit": 1000}
    }"#;

    #[test]
    fn parses_a_small_map() {
        let s = Scenario::from_json(MINI, "mini.json").unwrap();
        assert_eq!(s.name(), "mini");
        assert_eq!(s.opponent(), "builtin");
        assert_eq!(s.scoring(), Scoring::WinLoss);
        assert_eq!(s.initial_units(1), 2);
        assert_eq!(s.map().walk.width, 32);
    }

    fn error_of(text: &str) -> String {
        Scenario::from_json(text, "bad.json")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn lurkers_and_mutalisks_are_refused_naming_the_field_and_what_is_missing() {
        let e = error_of(&MINI.replace("\"Zerg_Hydralisk\"", "\"Zerg_Lurker\""));
        assert!(e.starts_with("bad.json: players[1].units[0].type"), "{e}");
        assert!(
            e.contains("Zerg_Lurker") && e.contains("line splash is not emulated"),
            "{e}"
        );
        let waves = MINI.replace(
            "\"scoring\"",
            r#""waves": [{"player": 1, "unit_type": "Zerg_Mutalisk", "every": 9, "count": 1, "regions": ["a"]}], "scoring""#,
        );
        let e = error_of(&waves);
        assert!(e.contains("waves[0].unit_type"), "{e}");
        assert!(e.contains("bouncing attack is not emulated"), "{e}");
        // Single-target and radial-splash units load.
        for t in [
            "Zerg_Zergling",
            "Terran_Firebat",
            "Terran_Siege_Tank_Tank_Mode",
        ] {
            let text = MINI.replace("\"Zerg_Hydralisk\"", &format!("\"{t}\""));
            assert!(Scenario::from_json(&text, "ok.json").is_ok(), "{t}");
        }
    }

    #[test]
    fn errors_name_the_file_and_field() {
        let e = error_of(&MINI.replace("\"Zerg_Hydralisk\"", "\"Zerg_Queen\""));
        assert!(e.starts_with("bad.json: players[1].units[0].type"), "{e}");
        assert!(e.contains("Zerg_Queen"), "{e}");
        let e = error_of(&MINI.replace("\"region\": \"a\"", "\"region\": \"b\""));
        assert!(
            e.contains("players[1].units[0].region") && e.contains("unknown region `b`"),
            "{e}"
        );
        let e = error_of(&MINI.replace("\"opponent\"", "\"colour\": 1, \"opponent\""));
        assert!(e.contains("colour"), "{e}");
        let e = error_of(&MINI.replace("\"frame_limit\": 1000", "\"frame_limit\": \"x\""));
        assert!(e.contains("end.frame_limit"), "{e}");
        let e = error_of(&MINI.replace("\"width\": 256", "\"width\": 250"));
        assert!(e.contains("bad.json: width"), "{e}");
        let e = error_of(&MINI.replace("\"x\": 40, \"y\": 40", "\"x\": 40"));
        assert!(e.contains("players[0].units[0]"), "{e}");
        let waves = MINI.replace(
            "\"scoring\"",
            r#""waves": [{"player": 1, "unit_type": "Zerg_Zergling", "every": 0, "count": 1, "regions": ["a"]}], "scoring""#,
        );
        let e = error_of(&waves);
        assert!(e.contains("waves[0].every"), "{e}");
    }
}
