//! What the relay reads from BWAPI, behind one small trait so the same conversion runs on
//! a live rsbwapi `Game` ([`crate::live::LiveGame`]) and on a raw `BWAPI_GameData`
//! buffer ([`crate::game_data::GameDataBuffer`]), which is how it is tested.

/// BWAPI's "no unit" / "no player" index.
pub const NONE: i32 = -1;

/// One BWAPI unit as the relay needs it, with BWAPI's own numbers (types and orders are
/// BWAPI enum values, positions pixels, velocities pixels per frame).
#[derive(Clone, Debug, PartialEq)]
pub struct RawUnit {
    /// BWAPI unit index (`getID`).
    pub id: u32,
    /// BWAPI `UnitType` id.
    pub bwapi_type: i32,
    /// BWAPI player index.
    pub player: i32,
    pub x: i32,
    pub y: i32,
    pub vx: f64,
    pub vy: f64,
    /// Radians, 0 = east, clockwise on screen.
    pub angle: f64,
    pub hp: i32,
    pub shields: i32,
    /// Frames until the ground weapon is ready.
    pub ground_cooldown: i32,
    /// BWAPI `isAttackFrame`.
    pub attack_frame: bool,
    /// BWAPI `Order` id.
    pub order: i32,
    pub order_target: Option<u32>,
    /// Pixels; `None` when BWAPI's value lies outside the map (its `Positions::None`).
    pub order_target_position: Option<(i32, i32)>,
    pub target: Option<u32>,
    pub target_position: Option<(i32, i32)>,
    pub completed: bool,
}

/// One BWAPI region (`BWAPI::Region`): bounds in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawRegion {
    pub id: i32,
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    pub accessible: bool,
}

/// One BWAPI player slot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawPlayer {
    pub id: i32,
    pub name: String,
    /// BWAPI `Race` id (0 Zerg, 1 Terran, 2 Protoss, 6 Random, 7 None …).
    pub race: i32,
    pub neutral: bool,
    /// Observers and empty slots do not play.
    pub participating: bool,
    /// BWAPI `leftGame`: the player has left the game (BWAPI turns it on when Brood War
    /// marks the slot as left, and raises its `PlayerLeft` event on that frame).
    pub left: bool,
}

/// Read access to one BWAPI game state (one frame).
pub trait GameSource {
    /// The map's name (`Game::mapName`; may hold StarCraft colour codes).
    fn map_name(&self) -> String;
    /// The map's file name (`Game::mapFileName`, e.g. `(2)Benzene.scx`).
    fn map_file_name(&self) -> String;
    /// Map width and height in build tiles (32 px).
    fn map_size_tiles(&self) -> (u32, u32);
    /// Whether walk tile (8 px) (wx, wy) is walkable; false outside the map.
    fn is_walkable(&self, wx: u32, wy: u32) -> bool;
    /// BWAPI's regions.
    fn regions(&self) -> Vec<RawRegion>;
    /// Start locations: top-left build tile of each resource depot spot.
    fn start_locations(&self) -> Vec<(i32, i32)>;
    /// Every unit BWAPI gives access to this frame (in a game: what the client sees; in a
    /// replay: all).
    fn units(&self) -> Vec<RawUnit>;
    fn players(&self) -> Vec<RawPlayer>;
    /// The client's player, `None` in a replay.
    fn self_player(&self) -> Option<i32>;
    fn frame(&self) -> i32;
    fn is_replay(&self) -> bool;
    /// The game's random seed (`Game::getRandomSeed`); in a replay, the recorded game's,
    /// so it tells replays apart.
    fn random_seed(&self) -> u32;

    /// Map size in pixels.
    fn map_size_px(&self) -> (u32, u32) {
        let (w, h) = self.map_size_tiles();
        (w * 32, h * 32)
    }

    /// A BWAPI position if it lies on the map (BWAPI marks "none" with positions off it).
    fn on_map(&self, x: i32, y: i32) -> Option<(i32, i32)> {
        let (w, h) = self.map_size_px();
        (x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h).then_some((x, y))
    }
}
