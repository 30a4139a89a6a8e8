//! Wire messages (newline-delimited JSON) shared by the emulator server, the bot and the BWAPI relay.
