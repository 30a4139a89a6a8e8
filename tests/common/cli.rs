//! Running a command from an integration test (`#[path = "common/cli.rs"] mod cli;`):
//! a failed run panics with its command line and its stderr, so a red test says why.
// Each test file uses the helpers it needs.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs `cmd` to its end; a run that fails (or cannot start) panics with its stderr.
pub fn succeed(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{cmd:?} did not start: {e}"));
    checked(&format!("{cmd:?}"), out)
}

/// A finished run's output (`Child::wait_with_output`), checked as [`succeed`] does.
pub fn checked(what: &str, out: Output) -> Output {
    assert!(
        out.status.success(),
        "{what} failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The run's standard output as one JSON value.
pub fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the output is not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Starts `cmd` with its output captured, waits until `ready()` holds (polling every
/// 10 ms; after `secs` s the run is killed and the test fails naming `what`), then sends
/// it SIGINT, as Ctrl-C would, and returns its output once it has exited.
#[cfg(unix)]
pub fn interrupt_when(
    cmd: &mut Command,
    mut ready: impl FnMut() -> bool,
    secs: u64,
    what: &str,
) -> Output {
    use std::process::Stdio;
    use std::time::{Duration, Instant};
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{cmd:?} did not start: {e}"));
    let t0 = Instant::now();
    while !ready() {
        if t0.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("{what}: not seen in {secs} s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success(), "kill -INT {} failed", child.id());
    child.wait_with_output().expect("the interrupted run exits")
}
