//! Benchmark runners: every agent on the same seeded episodes, one table.
