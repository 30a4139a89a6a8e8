//! `--save-map`: a real map's walkability, regions and starting units as a qsrmicro map.
//!
//! The emulator's map format is being defined alongside (`maps/*.json`); until it lands
//! this file is a [`MapInfo`] (name, pixel size, `walk` rows of `.`/`#` at 8 px,
//! `regions`) plus a `units` list, and it will follow the emulator's format once that is
//! fixed. Only units of types qsrmicro models are written; the rest are counted in
//! `skipped_units`.

use crate::convert::{ConvertedUnits, convert_units, display_map_name, map_info};
use crate::source::GameSource;
use qsrmicro::game::{MapInfo, PlayerId, UnitType};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Format tag of this interim map file.
pub const MAP_FORMAT: &str = "qsrmicro-bwapi-map/0";

/// One starting unit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MapUnit {
    #[serde(rename = "type")]
    pub unit_type: UnitType,
    pub player: PlayerId,
    /// Centre, pixels.
    pub x: i32,
    pub y: i32,
}

/// A real map saved for the emulator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedMap {
    pub format: String,
    #[serde(flatten)]
    pub map: MapInfo,
    pub units: Vec<MapUnit>,
    /// Where it came from: BWAPI's map file name and frame.
    pub source_file: String,
    pub source_frame: i32,
    /// Units of types qsrmicro does not model, by BWAPI name: count.
    #[serde(default)]
    pub skipped_units: BTreeMap<String, usize>,
}

/// Builds the saved map from a BWAPI state.
pub fn saved_map(src: &impl GameSource) -> SavedMap {
    let ConvertedUnits { units, skipped, .. } = convert_units(src);
    let mut map = map_info(src);
    map.name = display_map_name(src);
    SavedMap {
        format: MAP_FORMAT.to_string(),
        map,
        units: units
            .iter()
            .map(|u| MapUnit {
                unit_type: u.unit_type,
                player: u.player,
                x: u.x,
                y: u.y,
            })
            .collect(),
        source_file: src.map_file_name(),
        source_frame: src.frame(),
        skipped_units: skipped,
    }
}

/// Writes the saved map as pretty JSON; the error names the file.
pub fn write_map(src: &impl GameSource, path: &Path) -> anyhow::Result<SavedMap> {
    use anyhow::Context;
    let m = saved_map(src);
    let json = serde_json::to_string_pretty(&m)?;
    std::fs::write(path, json).with_context(|| format!("writing map {}", path.display()))?;
    Ok(m)
}

/// Reads a saved map back; the error names the file and the field.
pub fn read_map(path: &Path) -> anyhow::Result<SavedMap> {
    use anyhow::Context;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading map {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("map {}", path.display()))
}
