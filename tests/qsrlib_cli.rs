//! The `qsrmicro qsrlib` subcommand: JSON lines out, clear errors for bad input.

use std::process::Command;

#[path = "common/cli.rs"]
mod cli;
mod common;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
}

#[test]
fn cli_prints_one_json_line_per_relation() {
    let Some(dir) = common::shared_data("qsrlib", "data1.csv") else {
        return;
    };
    let out = cli::succeed(
        bin()
            .args(["qsrlib", "--input"])
            .arg(dir.join("data1.csv"))
            .args([
                "--qsr",
                "rcc8",
                "--args",
                r#"{"rcc8": {"qsrs_for": [["o1", "o2"]]}}"#,
            ]),
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 49); // one per time stamp for the one requested pair
    assert_eq!(lines[0]["t"], 1.0);
    assert_eq!(lines[0]["between"], serde_json::json!(["o1", "o2"]));
    // o2 (2x2 at (2,2)) is far from o1 (2x2 at (5,5)) at the first stamp.
    assert_eq!(lines[0]["qsr"]["rcc8"], "dc");
    // At the 25th stamp o2 sits exactly on o1.
    assert_eq!(lines[24]["qsr"]["rcc8"], "eq");
}

#[test]
fn cli_errors_name_the_line_or_field() {
    let tmp = std::env::temp_dir().join(format!("qsrmicro_cli_{}.csv", std::process::id()));
    std::fs::write(
        &tmp,
        "o1,x1,y1,o2,x2,y2\no1,1,2,o2,3,4\no1,1,2,o2,three,4\n",
    )
    .unwrap();
    let run = |qsr: &str, args: &str| {
        let out = bin()
            .args(["qsrlib", "--input"])
            .arg(&tmp)
            .args(["--qsr", qsr, "--args", args])
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let e = run("rcc5", "{}");
    assert!(e.contains("line 3") && e.contains("`x2`"), "{e}");
    std::fs::write(&tmp, "o1,x1,y1,o2,x2,y2\no1,1,2,o2,3,4\no1,1,2,o2,3,5\n").unwrap();
    let e = run("qtcbs", r#"{"qtcbs": {"no_collapse": "yes"}}"#);
    assert!(e.contains("qtcbs.no_collapse"), "{e}");
    let e = run("rcc5", r#"{"rcc5": {"quantisation_factor": [1]}}"#);
    assert!(e.contains("rcc5.quantisation_factor"), "{e}");
    let e = run("argd", "{}");
    assert!(e.contains("qsr_relations_and_values"), "{e}");
    let e = run("rcc9", "{}");
    assert!(e.contains("unknown qsr `rcc9`"), "{e}");
    let e = run("rcc5", "{not json");
    assert!(e.contains("not valid JSON"), "{e}");
    std::fs::remove_file(&tmp).ok();
}
