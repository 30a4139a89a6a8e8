//! Reinforcement learning's arithmetic: action values linear in hashed binary features,
//! SARSA(λ) with replacing eligibility traces, softmax and ε-greedy selection, and the
//! features themselves (a QSR state as a tabular key plus one key per relation; a metric
//! state by tile coding). Pure functions over numbers; the player that learns with them is
//! `agents::rl`, the training runs are `rl`.

pub mod q;
pub mod select;
pub mod tiles;

pub use q::{QFunction, SarsaParams, Traces};
pub use select::{argmax, softmax_pick};
pub use tiles::{MetricTiling, QsrTiling, StateCoding};
