//! Static data of Brood War unit and weapon types.
//!
//! The figures are BWAPI 4.4.0's `UnitType` / `WeaponType` tables (see
//! `../shared/data/bw_units.md` in the project's design notes). They are compiled into
//! the binary as constant tables so every stage, the emulator included, reads the same
//! numbers. Units: pixels, frames (23.81 per second), hit points; speeds in pixels per
//! frame and, for the fixed-point engine, in 1/256 px per frame.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A race of Brood War.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Race {
    Terran,
    Zerg,
    Protoss,
}

/// Unit size class; it selects the damage multiplier of a weapon's damage type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum UnitSize {
    Small,
    Medium,
    Large,
}

/// Damage type of a weapon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DamageType {
    Normal,
    Concussive,
    Explosive,
}

impl DamageType {
    /// Damage multiplier against a size class, in 1/256 (256 = 100 %).
    pub const fn size_multiplier_256(self, size: UnitSize) -> i32 {
        match (self, size) {
            (DamageType::Normal, _) => 256,
            (DamageType::Concussive, UnitSize::Small) => 256,
            (DamageType::Concussive, UnitSize::Medium) => 128,
            (DamageType::Concussive, UnitSize::Large) => 64,
            (DamageType::Explosive, UnitSize::Small) => 128,
            (DamageType::Explosive, UnitSize::Medium) => 192,
            (DamageType::Explosive, UnitSize::Large) => 256,
        }
    }
}

/// Splash shape of a weapon, if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Splash {
    /// Single target.
    None,
    /// Radial splash around the target with inner/medium/outer radii in pixels
    /// (100 % / 50 % / 25 % damage).
    Radial { inner: i32, medium: i32, outer: i32 },
    /// Splash on enemies only (Firebat), same radii.
    EnemyRadial { inner: i32, medium: i32, outer: i32 },
    /// Damage along a line from attacker to target (Lurker), width in pixels.
    Line { width: i32 },
    /// Bounces to further targets at 1, 1/3, 1/9 damage (Mutalisk).
    Bounce { bounces: u8 },
}

/// One ground weapon of BWAPI's `WeaponType` table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WeaponType {
    /// BWAPI name, e.g. `Phase_Disruptor`.
    pub name: &'static str,
    /// Base damage per hit, in hit points.
    pub damage: i32,
    /// Damage added per upgrade level, in hit points.
    pub damage_bonus: i32,
    /// Cooldown between attacks, in frames (before the engine's −1..+2 jitter).
    pub cooldown: i32,
    /// Minimum range, in pixels between unit boxes.
    pub min_range: i32,
    /// Maximum range, in pixels between unit boxes.
    pub max_range: i32,
    /// Maximum range with the range upgrade (same as `max_range` when there is none).
    pub max_range_upgraded: i32,
    pub damage_type: DamageType,
    pub splash: Splash,
    /// Whether this weapon can also hit air units (a simplification: BW units with a
    /// separate air weapon, like the Goliath, use their ground figures against air).
    pub hits_air: bool,
}

/// Static data of one Brood War unit type.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UnitTypeData {
    /// BWAPI name, e.g. `Protoss_Dragoon`.
    pub name: &'static str,
    /// BWAPI's numeric id.
    pub bwapi_id: u16,
    pub race: Race,
    /// Maximum hit points.
    pub hp: i32,
    /// Maximum shields.
    pub shields: i32,
    pub armor: i32,
    pub size: UnitSize,
    /// Top speed in 1/256 pixel per frame (BW's fixed point: 5.00 px/frame = 1280).
    pub top_speed_256: i32,
    /// Top speed with the speed upgrade, 1/256 px per frame (same as `top_speed_256`
    /// when the unit has none).
    pub top_speed_upgraded_256: i32,
    /// Acceleration in 1/256 px per frame²; 1 means "starts and stops at once".
    pub acceleration: i32,
    /// Pixels walked on each frame of the walking animation's loop, from a standing
    /// start, for units whose animation script moves them (the `move N` steps of
    /// iscript.bin's Walking loop, one per frame); empty for units that move at
    /// `top_speed_256` every frame. When given, `top_speed_256` is its mean.
    pub walk_cycle: &'static [i32],
    /// Halt distance in 1/256 px: how far the unit slides when it stops.
    pub halt_distance: i32,
    /// Turn rate in 1/256 of a full circle per frame (BWAPI's `turnRadius`).
    pub turn_rate: i32,
    /// Unit box extents from the centre, in pixels: left, up, right, down.
    pub dim_left: i32,
    pub dim_up: i32,
    pub dim_right: i32,
    pub dim_down: i32,
    /// Sight range in pixels.
    pub sight: i32,
    /// Target acquisition (seek) range in pixels: units.dat's value × 32 px, as BWAPI 4.4's
    /// `seekRange` gives it (0 for most ranged units, which acquire within weapon range;
    /// see `acquisition_range`).
    pub seek: i32,
    /// Ground weapon, if the unit has one.
    pub weapon: Option<WeaponType>,
    /// How many times one attack applies the weapon (Zealot 2).
    pub hits: i32,
    /// Attack animation before damage on the first attack of a sequence, in frames.
    pub attack_frames_first: i32,
    /// Attack animation before damage on a repeated attack, in frames.
    pub attack_frames_repeat: i32,
    /// Flying unit: ignores the walk grid and ground collision.
    pub flyer: bool,
    /// Building: never moves.
    pub building: bool,
}

impl UnitTypeData {
    /// How far this type looks for a target to acquire, pixels: the larger of its seek
    /// range and its weapon's range (BW acquires within weapon range where units.dat's
    /// seek range is 0 or shorter: Marine, Hydralisk and Dragoon 128, Vulture 160, as
    /// BWAPI 3.7's table gave them; Zergling, Zealot, Firebat 96).
    pub fn acquisition_range(&self) -> i32 {
        self.seek.max(self.weapon.map_or(0, |w| w.max_range))
    }

    /// The weapon this type attacks a unit of type `target` with: `None` without a
    /// weapon, or with a ground-only weapon against a flyer.
    #[inline]
    pub fn weapon_against(&self, target: &UnitTypeData) -> Option<WeaponType> {
        self.weapon.filter(|w| !target.flyer || w.hits_air)
    }
    /// Top speed in pixels per frame.
    pub fn top_speed(&self) -> f64 {
        self.top_speed_256 as f64 / 256.0
    }
    /// The most a unit of this type moves in one frame, 1/256 px: its top speed (with
    /// the upgrade) or the longest step of its walk cycle.
    pub fn max_step_256(&self) -> i32 {
        let mut most = self.top_speed_256.max(self.top_speed_upgraded_256);
        for &s in self.walk_cycle {
            most = most.max(s * 256);
        }
        most
    }
    /// Hit points plus shields at full health.
    pub fn max_health(&self) -> i32 {
        self.hp + self.shields
    }
    /// Width of the unit box in pixels (both edges inclusive, as BW counts).
    pub fn width(&self) -> i32 {
        self.dim_left + self.dim_right + 1
    }
    /// Height of the unit box in pixels.
    pub fn height(&self) -> i32 {
        self.dim_up + self.dim_down + 1
    }
    /// Whether the unit's motion comes from its animation script (flingy.dat movement
    /// type 2, "iscript"): Marines, Zerglings, Hydralisks, Zealots, Dragoons… In our table
    /// these are the units with acceleration 1; those with real acceleration (Vulture,
    /// workers, Mutalisk, Archon) are flingy-controlled (type 0). Simplification: the Dark
    /// Templar is listed with acceleration 27 by BWAPI and moves as a flingy unit here.
    pub fn iscript_movement(&self) -> bool {
        self.acceleration <= 1
    }
    /// Whether the unit fires on the move: a one-frame attack and a flingy-controlled
    /// body (the Vulture, workers), so it fires at what it faces while it keeps running.
    pub fn fires_on_move(&self) -> bool {
        self.attack_frames_first <= 1 && !self.iscript_movement()
    }
    /// How fast the unit's facing turns, 1/256 circle per frame: the full flingy.dat turn
    /// rate (OpenBW `update_unit_heading` clamps the heading change to `flingy_turn_rate`).
    pub fn facing_turn_rate(&self) -> i32 {
        self.turn_rate.max(1)
    }
    /// How fast the unit's direction of travel turns, 1/256 circle per frame: OpenBW's
    /// `unit_turn_rate` halves the turn rate unless the movement type is iscript (2), so a
    /// Vulture's path bends at 20/256 (28°) per frame while a Zergling's turns at its full
    /// 27/256 (38°).
    pub fn travel_turn_rate(&self) -> i32 {
        if self.iscript_movement() {
            self.turn_rate.max(1)
        } else {
            (self.turn_rate / 2).max(1)
        }
    }
}

macro_rules! unit_types {
    ($( $variant:ident = $name:literal => $data:expr ),* $(,)?) => {
        /// A Brood War unit type known to qsrmicro. Serialised with BWAPI's name
        /// (`"Protoss_Dragoon"`); an unknown name is an error that lists the known ones.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum UnitType {
            $( #[serde(rename = $name)] $variant, )*
        }

        impl UnitType {
            /// Every known unit type, in table order.
            pub const ALL: &'static [UnitType] = &[ $( UnitType::$variant, )* ];

            /// The static data of this type.
            pub fn data(self) -> &'static UnitTypeData {
                &UNIT_TABLE[self as usize]
            }
        }

        /// The unit table, indexed by `UnitType as usize`.
        static UNIT_TABLE: &[UnitTypeData] = &[ $( $data, )* ];
    };
}

const fn speed(px_per_frame_100: i32) -> i32 {
    // Table speeds are given to 2 decimals; BW stores them in 1/256 px.
    (px_per_frame_100 * 256 + 50) / 100
}

/// `data` walking by the steps of its animation script's Walking loop, pixels per frame
/// (see `UnitTypeData::walk_cycle`); its top speed becomes the loop's mean, rounded to
/// 1/256 px, which is the rate BW sustains on a straight walk.
const fn walking(data: UnitTypeData, steps: &'static [i32]) -> UnitTypeData {
    let mut sum = 0;
    let mut i = 0;
    while i < steps.len() {
        sum += steps[i];
        i += 1;
    }
    let n = steps.len() as i32;
    UnitTypeData {
        walk_cycle: steps,
        top_speed_256: (sum * 256 + n / 2) / n,
        ..data
    }
}

#[allow(clippy::too_many_arguments)]
const fn weapon(
    name: &'static str,
    damage: i32,
    damage_bonus: i32,
    cooldown: i32,
    max_range: i32,
    max_range_upgraded: i32,
    damage_type: DamageType,
    splash: Splash,
    hits_air: bool,
) -> Option<WeaponType> {
    Some(WeaponType {
        name,
        damage,
        damage_bonus,
        cooldown,
        min_range: 0,
        max_range,
        max_range_upgraded,
        damage_type,
        splash,
        hits_air,
    })
}

use DamageType::{Concussive, Explosive, Normal};
use Race::{Protoss, Terran, Zerg};
use UnitSize::{Large, Medium, Small};

#[allow(clippy::too_many_arguments)]
const fn unit(
    name: &'static str,
    bwapi_id: u16,
    race: Race,
    (hp, shields, armor): (i32, i32, i32),
    size: UnitSize,
    (top, upgraded): (i32, i32),
    (acceleration, halt_distance, turn_rate): (i32, i32, i32),
    (l, u, r, d): (i32, i32, i32, i32),
    (sight, seek_tiles): (i32, i32),
    weapon: Option<WeaponType>,
    hits: i32,
    (first, repeat): (i32, i32),
    (flyer, building): (bool, bool),
) -> UnitTypeData {
    UnitTypeData {
        name,
        bwapi_id,
        race,
        hp,
        shields,
        armor,
        size,
        top_speed_256: speed(top),
        top_speed_upgraded_256: speed(upgraded),
        acceleration,
        walk_cycle: &[],
        halt_distance,
        turn_rate,
        dim_left: l,
        dim_up: u,
        dim_right: r,
        dim_down: d,
        sight,
        seek: seek_tiles * 32,
        weapon,
        hits,
        attack_frames_first: first,
        attack_frames_repeat: repeat,
        flyer,
        building,
    }
}

const GROUND: (bool, bool) = (false, false);

// Each row's `(sight, seek)` pair: sight in pixels (BWAPI `sightRange`) and the seek range
// in build tiles (BWAPI 4.4 `seekRangeTiles`, from units.dat).

// Attack animation frames for units that bw_units.md does not list (Goliath, Siege Tank,
// workers, Lurker, Archon, Medic) are approximations: 1/1, i.e. damage right after the
// attack starts, which is what their BW iscripts do to within a frame or two.
unit_types! {
    TerranMarine = "Terran_Marine" => unit("Terran_Marine", 0, Terran, (40, 0, 0), Small, (400, 400), (1, 1, 40), (8, 9, 8, 10), (224, 0),
        weapon("Gauss_Rifle", 6, 1, 15, 128, 160, Normal, Splash::None, true), 1, (8, 6), GROUND),
    TerranFirebat = "Terran_Firebat" => unit("Terran_Firebat", 32, Terran, (50, 0, 1), Small, (400, 400), (1, 1, 40), (11, 7, 11, 14), (224, 3),
        weapon("Flame_Thrower", 8, 1, 22, 32, 32, Concussive, Splash::EnemyRadial { inner: 15, medium: 20, outer: 25 }, false), 3, (8, 8), GROUND),
    TerranMedic = "Terran_Medic" => unit("Terran_Medic", 34, Terran, (60, 0, 1), Small, (400, 400), (1, 1, 40), (8, 9, 8, 10), (288, 9),
        None, 0, (1, 1), GROUND),
    TerranVulture = "Terran_Vulture" => unit("Terran_Vulture", 2, Terran, (80, 0, 0), Medium, (640, 960), (100, 14569, 40), (16, 16, 15, 15), (256, 0),
        weapon("Fragmentation_Grenade", 20, 2, 30, 160, 160, Concussive, Splash::None, false), 1, (1, 1), GROUND),
    TerranGoliath = "Terran_Goliath" => unit("Terran_Goliath", 3, Terran, (125, 0, 1), Large, (457, 457), (1, 1, 17), (16, 16, 15, 15), (256, 5),
        weapon("Twin_Autocannons", 12, 1, 22, 192, 192, Normal, Splash::None, true), 1, (1, 1), GROUND),
    TerranSiegeTankTankMode = "Terran_Siege_Tank_Tank_Mode" => unit("Terran_Siege_Tank_Tank_Mode", 5, Terran, (150, 0, 1), Large, (400, 400), (1, 1, 13), (16, 16, 15, 15), (320, 8),
        weapon("Arclite_Cannon", 30, 3, 37, 224, 224, Explosive, Splash::None, false), 1, (1, 1), GROUND),
    TerranScv = "Terran_SCV" => unit("Terran_SCV", 7, Terran, (60, 0, 0), Small, (492, 492), (67, 12227, 40), (11, 11, 11, 11), (224, 1),
        weapon("Fusion_Cutter", 5, 1, 15, 10, 10, Normal, Splash::None, false), 1, (1, 1), GROUND),
    ZergZergling = "Zerg_Zergling" => walking(unit("Zerg_Zergling", 37, Zerg, (35, 0, 0), Small, (549, 824), (1, 1, 27), (8, 4, 7, 11), (160, 3),
        weapon("Claws", 5, 1, 8, 15, 15, Normal, Splash::None, false), 1, (5, 5), GROUND), &[2, 8, 9, 5, 6, 7, 2]),
    ZergHydralisk = "Zerg_Hydralisk" => walking(unit("Zerg_Hydralisk", 38, Zerg, (80, 0, 0), Medium, (366, 549), (1, 1, 27), (10, 10, 10, 12), (192, 0),
        weapon("Needle_Spines", 10, 1, 15, 128, 160, Explosive, Splash::None, true), 1, (3, 2), GROUND), &[2, 2, 2, 6, 6, 6, 2]),
    ZergUltralisk = "Zerg_Ultralisk" => unit("Zerg_Ultralisk", 39, Zerg, (400, 0, 1), Large, (512, 768), (1, 1, 40), (19, 16, 18, 15), (224, 3),
        weapon("Kaiser_Blades", 20, 3, 15, 25, 25, Normal, Splash::None, false), 1, (14, 14), GROUND),
    ZergLurker = "Zerg_Lurker" => unit("Zerg_Lurker", 103, Zerg, (125, 0, 1), Medium, (582, 582), (1, 1, 40), (15, 15, 16, 16), (256, 6),
        weapon("Subterranean_Spines", 20, 2, 37, 192, 192, Normal, Splash::Line { width: 20 }, false), 1, (1, 1), GROUND),
    ZergMutalisk = "Zerg_Mutalisk" => unit("Zerg_Mutalisk", 43, Zerg, (120, 0, 0), Small, (667, 667), (67, 21745, 40), (22, 22, 21, 21), (224, 3),
        weapon("Glave_Wurm", 9, 1, 30, 96, 96, Normal, Splash::Bounce { bounces: 2 }, true), 1, (1, 1), (true, false)),
    ZergDrone = "Zerg_Drone" => unit("Zerg_Drone", 41, Zerg, (40, 0, 0), Small, (492, 492), (67, 12227, 40), (11, 11, 11, 11), (224, 0),
        weapon("Spines", 5, 0, 22, 32, 32, Normal, Splash::None, false), 1, (1, 1), GROUND),
    ProtossZealot = "Protoss_Zealot" => unit("Protoss_Zealot", 65, Protoss, (100, 60, 1), Small, (400, 600), (1, 1, 40), (11, 5, 11, 13), (224, 3),
        weapon("Psi_Blades", 8, 1, 22, 15, 15, Normal, Splash::None, false), 2, (8, 7), GROUND),
    ProtossDragoon = "Protoss_Dragoon" => walking(unit("Protoss_Dragoon", 66, Protoss, (100, 80, 1), Large, (500, 500), (1, 1, 40), (15, 15, 16, 16), (256, 0),
        weapon("Phase_Disruptor", 20, 2, 30, 128, 192, Explosive, Splash::None, true), 1, (7, 3), GROUND), &[4, 6, 8, 8, 2, 2, 6, 6]),
    ProtossDarkTemplar = "Protoss_Dark_Templar" => unit("Protoss_Dark_Templar", 61, Protoss, (80, 40, 1), Small, (492, 492), (27, 13474, 40), (12, 6, 11, 19), (224, 3),
        weapon("Warp_Blades", 40, 3, 30, 15, 15, Normal, Splash::None, false), 1, (9, 9), GROUND),
    ProtossArchon = "Protoss_Archon" => unit("Protoss_Archon", 68, Protoss, (10, 350, 0), Large, (492, 492), (160, 5120, 40), (16, 16, 15, 15), (256, 3),
        weapon("Psionic_Shockwave", 30, 3, 20, 64, 64, Normal, Splash::Radial { inner: 3, medium: 15, outer: 30 }, true), 1, (1, 1), GROUND),
    ProtossProbe = "Protoss_Probe" => unit("Protoss_Probe", 64, Protoss, (20, 20, 0), Small, (492, 492), (67, 12227, 40), (11, 11, 11, 11), (256, 0),
        weapon("Particle_Beam", 5, 0, 22, 32, 32, Normal, Splash::None, false), 1, (1, 1), GROUND),
    ProtossPhotonCannon = "Protoss_Photon_Cannon" => unit("Protoss_Photon_Cannon", 162, Protoss, (100, 100, 0), Large, (0, 0), (0, 0, 0), (20, 16, 20, 16), (352, 0),
        weapon("STS_Photon_Cannon", 20, 0, 22, 224, 224, Normal, Splash::None, true), 1, (1, 1), (false, true)),
}

impl UnitType {
    /// BWAPI name of the type.
    pub fn name(self) -> &'static str {
        self.data().name
    }

    /// Looks a type up by BWAPI's numeric id.
    pub fn from_bwapi_id(id: u16) -> Option<UnitType> {
        UnitType::ALL
            .iter()
            .copied()
            .find(|t| t.data().bwapi_id == id)
    }
}

impl fmt::Display for UnitType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error for a unit type name that qsrmicro does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown unit type `{name}` (known: {known})")]
pub struct UnknownUnitType {
    pub name: String,
    pub known: String,
}

impl FromStr for UnitType {
    type Err = UnknownUnitType;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnitType::ALL
            .iter()
            .copied()
            .find(|t| t.name() == s)
            .ok_or_else(|| UnknownUnitType {
                name: s.to_string(),
                known: UnitType::ALL
                    .iter()
                    .map(|t| t.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_indexed_by_variant() {
        for (i, t) in UnitType::ALL.iter().enumerate() {
            assert_eq!(*t as usize, i);
            assert_eq!(t.name().parse::<UnitType>().unwrap(), *t);
            assert_eq!(
                serde_json::to_string(t).unwrap(),
                format!("\"{}\"", t.name())
            );
        }
    }

    #[test]
    fn figures_match_bwapi() {
        let d = UnitType::ProtossDragoon.data();
        assert_eq!((d.hp, d.shields, d.armor), (100, 80, 1));
        assert_eq!(
            d.top_speed_256, 1344,
            "5.25 px/frame, its walk cycle's mean"
        );
        assert_eq!(d.weapon.unwrap().max_range, 128);
        let v = UnitType::TerranVulture.data();
        assert_eq!(v.top_speed_256, 1638); // 6.40 px/frame
        assert_eq!((v.acceleration, v.halt_distance), (100, 14569));
        assert_eq!(UnitType::ProtossZealot.data().hits, 2);
        // Seek ranges (BWAPI 4.4 seekRange), and acquisition within weapon range for the
        // ranged units whose seek range is 0 (audit M27).
        let acq = |t: UnitType| t.data().acquisition_range();
        assert_eq!(acq(UnitType::TerranMarine), 128);
        assert_eq!(acq(UnitType::ZergHydralisk), 128);
        assert_eq!(acq(UnitType::ProtossDragoon), 128);
        assert_eq!(acq(UnitType::TerranVulture), 160);
        assert_eq!(acq(UnitType::ZergZergling), 96);
        assert_eq!(acq(UnitType::ProtossZealot), 96);
        assert_eq!(acq(UnitType::TerranFirebat), 96);
        assert_eq!(acq(UnitType::TerranSiegeTankTankMode), 256);
        assert_eq!(UnitType::from_bwapi_id(38), Some(UnitType::ZergHydralisk));
    }

    #[test]
    fn unknown_name_is_a_clear_error() {
        let e = "Terran_Battlecruiser".parse::<UnitType>().unwrap_err();
        assert!(e.to_string().contains("Terran_Battlecruiser"));
        assert!(e.to_string().contains("Protoss_Dragoon"));
        let j: Result<UnitType, _> = serde_json::from_str("\"Zerg_Queen\"");
        assert!(j.unwrap_err().to_string().contains("Zerg_Queen"));
    }
}
