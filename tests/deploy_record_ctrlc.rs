//! `qsrmicro record` under Ctrl-C: it stops after the episode in progress, reports what it
//! recorded, exits cleanly, and the trace holds exactly the reported whole episodes.

#[cfg(unix)]
#[path = "common/cli.rs"]
mod cli;

#[cfg(unix)]
#[test]
fn ctrl_c_stops_record_cleanly_after_whole_episodes() {
    use std::path::Path;
    let dir = std::env::temp_dir().join(format!("qsrmicro-ctrlc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("kiting.trace.gz");
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/kiting.json");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_qsrmicro"));
    cmd.args(["record", "--map"])
        .arg(&map)
        .args([
            "--agent",
            "expert",
            "--episodes",
            "100000",
            "--seed",
            "3",
            "--out",
        ])
        .arg(&out);
    // Until the file has grown past its header: the first episode is being written (file
    // sizes only: reading a trace that grows by megabytes a second never catches up).
    let len = || std::fs::metadata(&out).map_or(0, |m| m.len());
    let mut header = 0;
    let output = cli::interrupt_when(
        &mut cmd,
        || {
            if header == 0 {
                header = len();
                return false;
            }
            len() > header
        },
        120,
        "an episode recorded",
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "record exited with {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    // "recorded N episodes (...); FILE holds N episodes"
    let n: usize = stdout
        .strip_prefix("recorded ")
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no summary on stdout: {stdout}"));
    assert!((1..100000).contains(&n), "{stdout}");
    let t = qsrmicro::trace::read_trace(&out).unwrap();
    assert_eq!(t.episodes.len(), n, "{stdout}");
    assert!(
        t.dropped.is_none(),
        "a torn episode was left: {:?}",
        t.dropped
    );
    let _ = std::fs::remove_dir_all(&dir);
}
