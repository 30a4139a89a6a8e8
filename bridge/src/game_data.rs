//! A raw BWAPI 4.4 `GameData` buffer (the shared memory a BWAPI server writes each frame),
//! loaded from a zlib-compressed dump such as rsbwapi's `*_frame0_buffer.bin`.
//!
//! The buffer is an 8-byte-aligned `Vec<u64>` of exactly `size_of::<BWAPI_GameData>()`
//! bytes (~33 MB). Fields are read through a raw pointer, never through a
//! `&BWAPI_GameData`, and `bool` fields are read as bytes, so an arbitrary (corrupt)
//! file cannot produce an invalid `bool`: bad files give errors, not undefined behaviour.

use crate::source::{GameSource, NONE, RawPlayer, RawRegion, RawUnit};
use bwapi_wrapper::BWAPI_GameData;
use flate2::read::ZlibDecoder;
use std::io::Read;
use std::path::Path;

/// Why a game-data file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{path}: inflates to {got} bytes, but BWAPI 4.4's GameData is {want} bytes: not a BWAPI 4.4 game-data buffer"
    )]
    Size {
        path: String,
        got: usize,
        want: usize,
    },
    #[error("{path}: field `{field}` is {value}, outside {range}: not a BWAPI game-data buffer")]
    Field {
        path: String,
        field: &'static str,
        value: i64,
        range: &'static str,
    },
}

/// An owned copy of one frame's `BWAPI_GameData`.
pub struct GameDataBuffer {
    words: Vec<u64>,
}

/// Size of BWAPI 4.4's `GameData`, bytes.
pub const GAME_DATA_SIZE: usize = std::mem::size_of::<BWAPI_GameData>();

impl GameDataBuffer {
    /// Loads a zlib-compressed game-data dump and checks its size and map dimensions.
    pub fn load_zlib(path: &Path) -> Result<Self, LoadError> {
        let p = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|source| LoadError::Io {
            path: p.clone(),
            source,
        })?;
        Self::from_zlib_reader(file, &p)
    }

    /// Inflates a zlib stream (`name` is used in errors).
    pub fn from_zlib_reader(reader: impl Read, name: &str) -> Result<Self, LoadError> {
        let mut words = vec![0u64; GAME_DATA_SIZE.div_ceil(8)];
        // SAFETY: a u64 slice viewed as bytes: same memory, alignment 1 ≤ 8, any byte
        // pattern is a valid u64.
        let bytes = unsafe {
            std::slice::from_raw_parts_mut(words.as_mut_ptr().cast::<u8>(), words.len() * 8)
        };
        let mut dec = ZlibDecoder::new(reader);
        let mut got = 0;
        let io = |source| LoadError::Io {
            path: name.to_string(),
            source,
        };
        while got < GAME_DATA_SIZE {
            match dec.read(&mut bytes[got..GAME_DATA_SIZE]) {
                Ok(0) => break,
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(io(e)),
            }
        }
        if got == GAME_DATA_SIZE {
            // Anything after the struct means it is not this struct.
            let mut rest = [0u8; 4096];
            loop {
                match dec.read(&mut rest) {
                    Ok(0) => break,
                    Ok(n) => got += n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(io(e)),
                }
            }
        }
        if got != GAME_DATA_SIZE {
            return Err(LoadError::Size {
                path: name.to_string(),
                got,
                want: GAME_DATA_SIZE,
            });
        }
        let buf = GameDataBuffer { words };
        buf.validate(name)?;
        Ok(buf)
    }

    fn ptr(&self) -> *const BWAPI_GameData {
        self.words.as_ptr().cast()
    }

    fn validate(&self, name: &str) -> Result<(), LoadError> {
        let d = self.ptr();
        // SAFETY: `d` points at GAME_DATA_SIZE initialised, 8-aligned bytes; i32 fields
        // accept any bit pattern and are read by value through the raw pointer.
        let (w, h, units, regions, starts, players) = unsafe {
            (
                (*d).mapWidth,
                (*d).mapHeight,
                (*d).initialUnitCount,
                (*d).regionCount,
                (*d).startLocationCount,
                (*d).playerCount,
            )
        };
        let check = |field, value: i32, lo: i32, hi: i32, range| {
            if value < lo || value > hi {
                Err(LoadError::Field {
                    path: name.to_string(),
                    field,
                    value: value.into(),
                    range,
                })
            } else {
                Ok(())
            }
        };
        check("mapWidth", w, 1, 256, "1..=256 build tiles")?;
        check("mapHeight", h, 1, 256, "1..=256 build tiles")?;
        check("initialUnitCount", units, 0, 10000, "0..=10000")?;
        check("regionCount", regions, 0, 5000, "0..=5000")?;
        check("startLocationCount", starts, 0, 8, "0..=8")?;
        check("playerCount", players, 0, 12, "0..=12")?;
        Ok(())
    }

    /// Reads a `bool` field of the buffer as a byte (non-zero = true).
    ///
    /// # Safety
    /// `p` must point inside this buffer.
    unsafe fn flag(p: *const bool) -> bool {
        // SAFETY: caller: `p` is inside the buffer; read as u8, any value is valid.
        unsafe { p.cast::<u8>().read() != 0 }
    }

    fn unit(&self, i: usize) -> Option<RawUnit> {
        let d = self.ptr();
        // SAFETY: i < 10000 (checked by the caller's range); fields read by value.
        unsafe {
            let u = &raw const (*d).units[i];
            if !Self::flag(&raw const (*u).exists) {
                return None;
            }
            let idx = |v: i32| (v != NONE && (0..10000).contains(&v)).then_some(v as u32);
            Some(RawUnit {
                id: i as u32,
                bwapi_type: (*u).type_,
                player: (*u).player,
                x: (*u).positionX,
                y: (*u).positionY,
                vx: (*u).velocityX,
                vy: (*u).velocityY,
                angle: (*u).angle,
                hp: (*u).hitPoints,
                shields: (*u).shields,
                ground_cooldown: (*u).groundWeaponCooldown,
                attack_frame: Self::flag(&raw const (*u).isAttackFrame),
                order: (*u).order,
                order_target: idx((*u).orderTarget),
                order_target_position: self
                    .on_map((*u).orderTargetPositionX, (*u).orderTargetPositionY),
                target: idx((*u).target),
                target_position: self.on_map((*u).targetPositionX, (*u).targetPositionY),
                completed: Self::flag(&raw const (*u).isCompleted),
            })
        }
    }
}

/// Edits of a loaded buffer, to derive a sequence of frames from one real dump (units
/// moved, orders changed, a unit destroyed) the way BWAPI would have written them.
impl GameDataBuffer {
    fn ptr_mut(&mut self) -> *mut BWAPI_GameData {
        self.words.as_mut_ptr().cast()
    }

    /// Writes `u` into unit slot `u.id` (which then exists); `None` targets and positions
    /// are written as BWAPI writes them (index -1, `Positions::None` = (32000, 32032)).
    /// Slots are 0..10000.
    pub fn set_unit(&mut self, u: &RawUnit) -> Result<(), String> {
        let i = u.id as usize;
        if i >= 10000 {
            return Err(format!(
                "unit id {} is not a BWAPI unit slot (0..10000)",
                u.id
            ));
        }
        let idx = |t: Option<u32>| t.map_or(NONE, |t| t as i32);
        let (nx, ny) = (32000, 32032);
        let d = self.ptr_mut();
        // SAFETY: i < 10000, the array's length; plain fields written through the raw
        // pointer into this buffer's own memory; bools written as 0/1 bytes.
        unsafe {
            let p = &raw mut (*d).units[i];
            (&raw mut (*p).exists).cast::<u8>().write(1);
            (&raw mut (*p).isCompleted)
                .cast::<u8>()
                .write(u8::from(u.completed));
            (&raw mut (*p).isAttackFrame)
                .cast::<u8>()
                .write(u8::from(u.attack_frame));
            (*p).type_ = u.bwapi_type;
            (*p).player = u.player;
            (*p).positionX = u.x;
            (*p).positionY = u.y;
            (*p).velocityX = u.vx;
            (*p).velocityY = u.vy;
            (*p).angle = u.angle;
            (*p).hitPoints = u.hp;
            (*p).shields = u.shields;
            (*p).groundWeaponCooldown = u.ground_cooldown;
            (*p).order = u.order;
            (*p).orderTarget = idx(u.order_target);
            let (ox, oy) = u.order_target_position.unwrap_or((nx, ny));
            (*p).orderTargetPositionX = ox;
            (*p).orderTargetPositionY = oy;
            (*p).target = idx(u.target);
            let (tx, ty) = u.target_position.unwrap_or((nx, ny));
            (*p).targetPositionX = tx;
            (*p).targetPositionY = ty;
        }
        Ok(())
    }

    /// Empties unit slot `id` (the unit no longer exists); ids ≥ 10000 are ignored.
    pub fn remove_unit(&mut self, id: u32) {
        if id < 10000 {
            let d = self.ptr_mut();
            // SAFETY: id < 10000; a bool field written as a 0 byte.
            unsafe {
                (&raw mut (*d).units[id as usize].exists)
                    .cast::<u8>()
                    .write(0)
            }
        }
    }

    /// Renames player slot `id` (0..12; BWAPI keeps 24 bytes of a name).
    pub fn set_player_name(&mut self, id: usize, name: &str) -> Result<(), String> {
        if id >= 12 {
            return Err(format!("player {id} is not a BWAPI player slot (0..12)"));
        }
        let d = self.ptr_mut();
        // SAFETY: id < 12, the array's length; c_chars written inside the 25-byte field,
        // NUL-terminated.
        unsafe {
            let field = &mut (*d).players[id].name;
            field.fill(0);
            for (c, b) in field.iter_mut().zip(name.bytes().take(24)) {
                *c = b as std::os::raw::c_char;
            }
        }
        Ok(())
    }

    /// Marks player slot `id` (0..12) as having left the game (`leftGame`), as BWAPI
    /// writes it on the frame of the player's `PlayerLeft` event.
    pub fn set_player_left(&mut self, id: usize, left: bool) -> Result<(), String> {
        if id >= 12 {
            return Err(format!("player {id} is not a BWAPI player slot (0..12)"));
        }
        // SAFETY: id < 12, the array's length; a bool field written as a 0/1 byte.
        unsafe {
            (&raw mut (*self.ptr_mut()).players[id].leftGame)
                .cast::<u8>()
                .write(u8::from(left))
        }
        Ok(())
    }

    /// Sets the frame count.
    pub fn set_frame(&mut self, frame: i32) {
        // SAFETY: a plain field of this buffer.
        unsafe { (*self.ptr_mut()).frameCount = frame }
    }

    /// Marks the buffer as a replay's (BWAPI then has no self player).
    pub fn set_replay(&mut self, replay: bool) {
        // SAFETY: a bool field written as a 0/1 byte.
        unsafe {
            (&raw mut (*self.ptr_mut()).isReplay)
                .cast::<u8>()
                .write(u8::from(replay))
        }
    }

    /// Sets the game's random seed (`Game::getRandomSeed`).
    pub fn set_random_seed(&mut self, seed: u32) {
        // SAFETY: a plain field of this buffer.
        unsafe { (*self.ptr_mut()).randomSeed = seed }
    }
}

/// Reads a C string field (NUL-terminated or full length), lossy UTF-8.
fn c_string(chars: &[std::os::raw::c_char]) -> String {
    let bytes: Vec<u8> = chars
        .iter()
        .map(|&c| c as u8)
        .take_while(|&b| b != 0)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

impl GameSource for GameDataBuffer {
    fn map_name(&self) -> String {
        // SAFETY: a c_char array inside the buffer; any byte is a valid c_char.
        unsafe { c_string(&(*self.ptr()).mapName) }
    }

    fn map_file_name(&self) -> String {
        // SAFETY: as `map_name`.
        unsafe { c_string(&(*self.ptr()).mapFileName) }
    }

    fn map_size_tiles(&self) -> (u32, u32) {
        // SAFETY: validated on load to 1..=256.
        unsafe {
            (
                (*self.ptr()).mapWidth as u32,
                (*self.ptr()).mapHeight as u32,
            )
        }
    }

    fn is_walkable(&self, wx: u32, wy: u32) -> bool {
        let (w, h) = self.map_size_tiles();
        if wx >= w * 4 || wy >= h * 4 {
            return false;
        }
        // SAFETY: wx, wy < 1024 (map ≤ 256 tiles); BWAPI indexes [x][y].
        unsafe { Self::flag(&raw const (*self.ptr()).isWalkable[wx as usize][wy as usize]) }
    }

    fn regions(&self) -> Vec<RawRegion> {
        let d = self.ptr();
        // SAFETY: regionCount validated ≤ 5000, the array's length.
        unsafe {
            (0..(*d).regionCount as usize)
                .map(|i| {
                    let r = &raw const (*d).regions[i];
                    RawRegion {
                        id: (*r).id,
                        left: (*r).leftMost,
                        top: (*r).topMost,
                        right: (*r).rightMost,
                        bottom: (*r).bottomMost,
                        accessible: Self::flag(&raw const (*r).isAccessible),
                    }
                })
                .collect()
        }
    }

    fn start_locations(&self) -> Vec<(i32, i32)> {
        let d = self.ptr();
        // SAFETY: startLocationCount validated ≤ 8, the array's length.
        unsafe {
            (0..(*d).startLocationCount as usize)
                .map(|i| ((*d).startLocations[i].x, (*d).startLocations[i].y))
                .collect()
        }
    }

    fn units(&self) -> Vec<RawUnit> {
        // Units created after the start live above `initialUnitCount`, so all 10000
        // slots are scanned for `exists`.
        (0..10000).filter_map(|i| self.unit(i)).collect()
    }

    fn players(&self) -> Vec<RawPlayer> {
        let d = self.ptr();
        // SAFETY: playerCount validated ≤ 12, the array's length.
        unsafe {
            (0..(*d).playerCount as usize)
                .map(|i| {
                    let p = &raw const (*d).players[i];
                    RawPlayer {
                        id: i as i32,
                        name: c_string(&(*p).name),
                        race: (*p).race,
                        neutral: Self::flag(&raw const (*p).isNeutral),
                        participating: Self::flag(&raw const (*p).isParticipating),
                        left: Self::flag(&raw const (*p).leftGame),
                    }
                })
                .collect()
        }
    }

    fn self_player(&self) -> Option<i32> {
        // SAFETY: plain fields.
        let (s, replay) = unsafe {
            (
                (*self.ptr()).self_,
                Self::flag(&raw const (*self.ptr()).isReplay),
            )
        };
        (!replay && (0..12).contains(&s)).then_some(s)
    }

    fn frame(&self) -> i32 {
        // SAFETY: plain field.
        unsafe { (*self.ptr()).frameCount }
    }

    fn is_replay(&self) -> bool {
        // SAFETY: bool read as a byte.
        unsafe { Self::flag(&raw const (*self.ptr()).isReplay) }
    }

    fn random_seed(&self) -> u32 {
        // SAFETY: plain field.
        unsafe { (*self.ptr()).randomSeed }
    }
}
