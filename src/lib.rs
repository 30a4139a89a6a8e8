//! # qsrmicro
//!
//! Learning StarCraft: Brood War micro-management by observation, with Qualitative
//! Spatial Relations (after Jay Young, "Learning by Observation Using Qualitative
//! Spatial Relations", Birmingham 2015; Young & Hawes, AIIDE 2014, AAMAS 2015).
//!
//! The stages, one module each:
//!
//! * [`game`] — the shared vocabulary: unit types, unit states, observations, commands, maps.
//! * [`sim`] — a headless, deterministic Brood War micro-combat emulator and its scenarios.
//! * [`agents`] — the [`agents::Agent`] trait and the players: built-in, expert, random.
//! * [`qsr`] — the qualitative calculi (Star, ring distance, QTC, RCC5, health) and the
//!   QSR state of a unit.
//! * [`learn`] — classifiers (C4.5 first), cross-validation, scores.
//! * [`protocol`] — the wire messages shared by the emulator server and the BWAPI relay.
//! * [`net`] — `qsrmicro serve` and `qsrmicro bot`: the emulator and a bot as two processes over TCP.
//! * [`bench`] — benchmark runners and tables.

pub mod act;
pub mod agents;
pub mod bench;
pub mod game;
pub mod learn;
pub mod net;
pub mod protocol;
pub mod qsr;
pub mod sim;
pub mod trace;
