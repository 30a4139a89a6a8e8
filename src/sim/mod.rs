//! The emulator: a headless, deterministic Brood War micro-combat simulator at 23.81 frames per second, and the scenarios of the map files.
