//! The BWAPI relay.
