//! The `qsrmicro-bridge buffer` command on a real BWAPI buffer.

use qsrmicro::protocol::{Message, MessageReader};
use std::path::Path;
use std::process::Command;

#[test]
fn buffer_command_saves_the_map_and_prints_start_and_frame() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("qsrmicro-bridge-cli-{}.json", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_qsrmicro-bridge"))
        .arg("buffer")
        .arg(dir.join("tests/data/heartbreak_ridge_frame0_buffer.bin"))
        .arg("--save-map")
        .arg(&out)
        .arg("--messages")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("128×96 build tiles"), "{stderr}");
    assert!(stderr.contains("4 units converted"), "{stderr}");
    let msgs: Vec<_> = MessageReader::new(&run.stdout[..])
        .map(|m| m.unwrap().unwrap())
        .collect();
    assert!(matches!(&msgs[..], [Message::Start(s), Message::Frame(f)]
        if s.map.walk.width == 512 && f.units.len() == 4));
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(map["walk_rows"].as_array().unwrap().len(), 384);
    assert_eq!(map["players"][0]["units"].as_array().unwrap().len(), 4);
    std::fs::remove_file(&out).ok();

    let bad = Command::new(env!("CARGO_BIN_EXE_qsrmicro-bridge"))
        .args(["buffer", "/nonexistent/x.bin"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent/x.bin"));
}
