//! Helpers shared by the integration tests (`mod common;` in each test file that needs them).

use std::path::PathBuf;

/// Set to `1` to make missing reference data a test failure instead of a skip (`.ci/run`
/// sets it: a misplaced `../shared` would otherwise show as green tests in CI).
pub const REQUIRE_SHARED: &str = "QSRMICRO_REQUIRE_SHARED";

/// Overrides where the reference data lives (the directory that holds `c45/` and
/// `qsrlib/`); by default `../shared/data` beside the checkout.
pub const SHARED_DATA: &str = "QSRMICRO_SHARED_DATA";

/// The reference data directory `<shared data>/<sub>`, when it holds `marker` (a file or
/// directory relative to it; `""` for the directory itself). When it does not: `None`
/// after a skip message, or a panic naming the missing path when `QSRMICRO_REQUIRE_SHARED=1`.
pub fn shared_data(sub: &str, marker: &str) -> Option<PathBuf> {
    let base = match std::env::var_os(SHARED_DATA) {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"),
    };
    let dir = base.join(sub);
    let probe = if marker.is_empty() {
        dir.clone()
    } else {
        dir.join(marker)
    };
    if probe.exists() {
        return Some(dir);
    }
    let required = std::env::var(REQUIRE_SHARED).is_ok_and(|v| v == "1");
    assert!(
        !required,
        "reference data missing: {} does not exist ({REQUIRE_SHARED}=1 makes this a failure)",
        probe.display()
    );
    // libtest hides the output of passing tests: print on both streams so the skip shows
    // with `--nocapture`, and set QSRMICRO_REQUIRE_SHARED=1 where a skip must not pass.
    let msg = format!(
        "SKIPPED: reference data {} not found (set {REQUIRE_SHARED}=1 to fail instead)",
        probe.display()
    );
    println!("{msg}");
    eprintln!("{msg}");
    None
}
