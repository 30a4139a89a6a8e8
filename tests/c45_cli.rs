//! `qsrmicro c45`: JSON figures and the predictions file against J48's, and clear errors.

use std::io::Read;
use std::process::Command;

mod common;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
}

#[test]
fn c45_subcommand_reports_j48_figures_and_writes_predictions() {
    let Some(dir) = common::shared_data("c45", "") else {
        return;
    };
    let out = std::env::temp_dir().join(format!("qsrmicro_c45_cli_{}.txt", std::process::id()));
    let o = bin()
        .args(["c45", "--cf", "0.1", "--min-obj", "5", "--json", "--train"])
        .arg(dir.join("train.arff.gz"))
        .arg("--test")
        .arg(dir.join("test.arff.gz"))
        .arg("--predictions")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    let e = &expected["categorical"]["C01_M5"];
    assert_eq!(got["leaves"], e["leaves"]);
    assert_eq!(got["size"], e["size"]);
    assert!(
        (got["test_accuracy"].as_f64().unwrap() - e["test_accuracy"].as_f64().unwrap()).abs()
            < 1e-12
    );
    assert!((got["r_k"].as_f64().unwrap() - e["r_k"].as_f64().unwrap()).abs() < 1e-12);
    // A wall-clock figure: present and a number, not timed.
    assert!(got["fit_seconds"].is_f64(), "{got}");
    let mut want = String::new();
    flate2::read::GzDecoder::new(
        std::fs::File::open(dir.join(e["predictions_file"].as_str().unwrap())).unwrap(),
    )
    .read_to_string(&mut want)
    .unwrap();
    let ours = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    assert!(
        ours.lines().eq(want.lines()),
        "predictions file differs from J48's"
    );
}

#[test]
fn c45_subcommand_fails_clearly_on_a_bad_file() {
    let bad = std::env::temp_dir().join(format!("qsrmicro_bad_{}.arff", std::process::id()));
    std::fs::write(
        &bad,
        "@relation r\n@attribute a {x,y}\n@attribute class {p,q}\n@data\nx,p\nw,q\n",
    )
    .unwrap();
    let o = bin()
        .args(["c45", "--json", "--train"])
        .arg(&bad)
        .arg("--test")
        .arg(&bad)
        .output()
        .unwrap();
    std::fs::remove_file(&bad).unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("{}:6:", bad.display())) && err.contains("`w`"),
        "{err}"
    );
    let o = bin()
        .args(["c45", "--cf", "abc", "--train", "x", "--test", "y"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("confidence factor `abc`"));
}
