//! QSRlib's own test vectors (`../shared/data/qsrlib`, release 0.4.1): every expected file
//! must be reproduced exactly, as a multiset of (t, between, value).

use flate2::read::GzDecoder;
use qsrmicro::qsr::qsrlib::{self, DynamicArgs, Qsr, csv};
use serde_json::Value;
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

mod common;

/// `../shared/data/qsrlib`, or `None` (skip) when its MANIFEST.json is absent; a failure
/// under `QSRMICRO_REQUIRE_SHARED=1`.
fn data_dir() -> Option<PathBuf> {
    common::shared_data("qsrlib", "MANIFEST.json")
}

/// (t as bits, "o1,o2", value), sorted: a multiset.
type Bag = Vec<(u64, String, String)>;

fn bag(rels: impl Iterator<Item = (f64, Vec<String>, String)>) -> Bag {
    let mut v: Bag = rels
        .map(|(t, b, q)| ((t + 0.0).to_bits(), b.join(","), q))
        .collect();
    v.sort();
    v
}

fn expected(path: &Path) -> Bag {
    let mut text = String::new();
    GzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    bag(text.lines().filter(|l| !l.trim().is_empty()).map(|l| {
        let v: Value = serde_json::from_str(l).unwrap();
        let t = v["t"].as_f64().expect("t is a number");
        let between = v["between"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        let q = v["qsr"].as_object().unwrap();
        assert_eq!(q.len(), 1);
        let value = q.values().next().unwrap().as_str().unwrap().to_string();
        (t, between, value)
    }))
}

#[test]
fn every_expected_file_is_reproduced() {
    let Some(dir) = data_dir() else { return };
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("MANIFEST.json")).unwrap()).unwrap();
    let manifest = manifest.as_object().unwrap();
    let mut traces: HashMap<String, csv::Trace> = HashMap::new();
    let mut checked = 0;
    let mut failures = Vec::new();
    let mut listed: Vec<String> = std::fs::read_dir(dir.join("expected"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".jsonl.gz"))
        .collect();
    listed.sort();
    for file in &listed {
        let entry = manifest
            .get(file)
            .unwrap_or_else(|| panic!("{file} is not in MANIFEST.json"));
        let input = entry["input"].as_str().unwrap();
        let trace = traces.entry(input.to_string()).or_insert_with(|| {
            let text = std::fs::read_to_string(dir.join(input)).unwrap();
            csv::parse(&text, input).unwrap()
        });
        let qsr: Qsr = entry["which_qsr"].as_str().unwrap().parse().unwrap();
        let args = DynamicArgs::from_value(entry["dynamic_args"].clone()).unwrap();
        let got = qsrlib::compute(trace, qsr, &args).unwrap();
        let got = bag(got
            .iter()
            .map(|r| (r.t, r.between.clone(), r.value().to_string())));
        let want = expected(&dir.join("expected").join(file));
        if got != want {
            let extra = got
                .iter()
                .filter(|x| !want.contains(x))
                .take(3)
                .collect::<Vec<_>>();
            let missing = want
                .iter()
                .filter(|x| !got.contains(x))
                .take(3)
                .collect::<Vec<_>>();
            failures.push(format!(
                "{file}: {} relations, expected {}; e.g. extra {extra:?}, missing {missing:?}",
                got.len(),
                want.len()
            ));
        }
        checked += 1;
    }
    assert_eq!(checked, manifest.len(), "every MANIFEST entry has a file");
    assert!(
        failures.is_empty(),
        "{} of {checked} differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("reproduced {checked} QSRlib expected files");
}

#[test]
fn qtc_no_collapse_lists_are_reproduced_in_order() {
    let Some(dir) = data_dir() else { return };
    let text = std::fs::read_to_string(dir.join("qtc.csv")).unwrap();
    let trace = csv::parse(&text, "qtc.csv").unwrap();
    for qsr in [Qsr::Qtcbs, Qsr::Qtccs, Qsr::Qtcbcs] {
        let name = qsr.name();
        let want: Vec<Value> = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{name}_nocollapse.txt"))).unwrap(),
        )
        .unwrap();
        let want: Vec<String> = want
            .iter()
            .map(|d| d[name].as_str().unwrap().to_string())
            .collect();
        let args = DynamicArgs::from_value(serde_json::json!({
            name: {"quantisation_factor": 0.01, "validate": false, "no_collapse": true,
                   "distance_threshold": 1.2, "qsrs_for": [["human", "robot"]]}
        }))
        .unwrap();
        let mut got = qsrlib::compute(&trace, qsr, &args).unwrap();
        got.sort_by(|a, b| a.t.total_cmp(&b.t));
        let got: Vec<String> = got.iter().map(|r| r.value().to_string()).collect();
        assert_eq!(got.len(), want.len(), "{name}: number of steps");
        let diff: Vec<usize> = (0..got.len()).filter(|&i| got[i] != want[i]).collect();
        assert!(
            diff.is_empty(),
            "{name}: steps {diff:?} differ (first: got {}, want {})",
            diff.first().map_or("", |&i| got[i].as_str()),
            diff.first().map_or("", |&i| want[i].as_str())
        );
    }
}

#[test]
fn qsr_namespace_wins_over_for_all_qsrs() {
    let Some(dir) = data_dir() else { return };
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("MANIFEST.json")).unwrap()).unwrap();
    let mut checked = 0;
    for (file, entry) in manifest.as_object().unwrap() {
        if !file.contains("qsrs_for_qsr_namespace") {
            continue;
        }
        let qsr_name = entry["which_qsr"].as_str().unwrap();
        let mut args = entry["dynamic_args"].clone();
        // Give for_all_qsrs the mirrored tuples: the QSR's own namespace must still win.
        let mirrored: Vec<Value> = args[qsr_name]["qsrs_for"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| match p.as_array() {
                Some(t) => Value::Array(t.iter().rev().cloned().collect()),
                None => Value::String("o2".into()),
            })
            .collect();
        args["for_all_qsrs"] = serde_json::json!({ "qsrs_for": mirrored });
        let input = entry["input"].as_str().unwrap();
        let trace = csv::parse(&std::fs::read_to_string(dir.join(input)).unwrap(), input).unwrap();
        let qsr: Qsr = qsr_name.parse().unwrap();
        let got = qsrlib::compute(&trace, qsr, &DynamicArgs::from_value(args).unwrap()).unwrap();
        let got = bag(got
            .iter()
            .map(|r| (r.t, r.between.clone(), r.value().to_string())));
        assert_eq!(got, expected(&dir.join("expected").join(file)), "{file}");
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} qsr-namespace files");
}
