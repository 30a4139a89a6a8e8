//! # qsrmicro
//!
//! Learning StarCraft: Brood War micro-management by observation, with Qualitative
//! Spatial Relations (after Jay Young, "Learning by Observation Using Qualitative
//! Spatial Relations", Birmingham 2015; Young & Hawes, AIIDE 2014, AAMAS 2015).
//!
//! The stages, one module each, each using only the ones above it in this list
//! (`tests/architecture.rs` checks it):
//!
//! * [`game`] — the shared vocabulary: unit types, unit states, observations, commands,
//!   maps, and the [`game::Agent`] trait every player implements.
//! * [`sim`] — a headless, deterministic Brood War micro-combat emulator and its scenarios.
//! * [`qsr`] — the qualitative calculi (Star, ring distance, QTC, RCC5, health, …), the QSR
//!   state of a unit ([`qsr::Perspective`]) and the action vocabulary ([`qsr::ActionQsr`]).
//! * [`protocol`] — the wire messages shared by the emulator server and the BWAPI relay.
//! * [`shard`] — a long job split over a cluster's processes: work items, part headers.
//! * [`trace`] — the learning-trace file format.
//! * [`learn`] — classifiers (C4.5 with J48 parity, naive Bayes, kNN), cross-validation,
//!   scores; `learn::lbo`: labels, data sets, the representation search, behaviour models.
//! * [`act`] — a predicted action QSR back into a command: a sampled point or a matched target.
//! * [`agents`] — the players: built-in, expert, random, learned, oracle, handover.
//! * [`run`] — the one episode runner, recording, and the rows episodes are scored in.
//! * [`bench`] — benchmarks: every agent on the same seeded episodes, one table.
//! * [`dagger`] — DAgger: the learner plays, the expert labels, refit; repeat.
//! * [`rl`] — `qsrmicro rl`: SARSA(λ) from the learned model past it (EXPERT-LbO).
//! * [`net`] — `qsrmicro serve` and `qsrmicro bot`: the emulator and a bot as two processes.
//! * [`ui`] — `qsrmicro ui`: people play, and are recorded, in the browser.
//! * [`study`] — `qsrmicro reproduce`: the thesis-style study end to end.
//! * [`cli`] — the `qsrmicro` command line: arguments into the options of the stages above.

pub mod act;
pub mod agents;
pub mod bench;
pub mod cli;
pub mod dagger;
pub mod game;
pub mod learn;
pub mod net;
pub mod protocol;
pub mod qsr;
pub mod rl;
pub mod run;
pub mod shard;
pub mod sim;
pub mod study;
pub mod trace;
pub mod ui;
