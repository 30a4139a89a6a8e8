//! The BWAPI relay: joins a real Brood War game (or replay) as a BWAPI 4.4 client and
//! speaks qsrmicro's wire protocol (`bridge/PROTOCOL.md`), so a qsrmicro bot cannot tell
//! StarCraft from the emulator.
//!
//! * [`source`] — the small trait the conversion reads from; [`live`] implements it on a
//!   live rsbwapi `Game`, [`game_data`] on a raw `BWAPI_GameData` buffer.
//! * [`convert`] — BWAPI → `MapInfo`, `UnitState`, `start` / `frame` messages.
//! * [`commands`] — the bot's commands checked and applied to the game.
//! * [`link`] — the bot's TCP connection, never blocking the game.
//! * [`relay`] — the frame loop ([`relay::RelayCore`], testable without a game) and the
//!   rsbwapi `AiModule` around it.
//! * [`replay`] — replay mode: replays of real games as learning traces (`src/trace/`).
//! * [`map_file`] — `--save-map`: a real map as an emulator map file (`maps/*.json`).

pub mod commands;
pub mod convert;
pub mod game_data;
pub mod link;
pub mod live;
pub mod map_file;
pub mod relay;
pub mod replay;
pub mod source;
