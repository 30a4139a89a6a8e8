//! Sharded jobs (`--shard I/N`, `qsrmicro merge`): three shards run as separate
//! processes of the built binary, merged, give the unsharded run's output; parts that are
//! missing, doubled or from another run are refused with an error naming them.

#[path = "common/cli.rs"]
mod cli;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qsrmicro_shard_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A run's stdout; a failed run fails the test with its stderr.
fn ok(o: Output) -> String {
    String::from_utf8(cli::checked("qsrmicro", o).stdout).unwrap()
}

fn failed(o: Output) -> String {
    assert!(!o.status.success(), "expected a failure");
    String::from_utf8(o.stderr).unwrap()
}

/// The benchmark's command line (seed 7, 30 episodes of kiting).
const BENCH: &[&str] = &[
    "bench",
    "--map",
    "maps/kiting.json",
    "--agents",
    "builtin,expert",
    "--episodes",
    "30",
    "--seed",
    "7",
];

/// The fields that measure time, not play: they differ from run to run.
const TIMING: &[&str] = &[
    "sim_frames_per_second",
    "episodes_per_second",
    "decision_us_p50",
    "decision_us_p99",
    "decision_us_max",
];

fn without_timing(mut v: serde_json::Value) -> serde_json::Value {
    for k in TIMING {
        v.as_object_mut().unwrap().remove(*k);
        for r in v["results"].as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove(*k);
        }
    }
    v
}

fn bench_parts(dir: &Path, args: &[&str]) -> Vec<PathBuf> {
    // Shard 3 first: the parts do not depend on the order they are made in.
    for i in [3, 1, 2] {
        let out = ok(bin()
            .args(args)
            .args(["--shard", &format!("{i}/3"), "--part-out"])
            .arg(dir.join("bench-{I}-of-{N}.json"))
            .output()
            .unwrap());
        assert!(out.starts_with(&format!("shard {i}/3: episodes")), "{out}");
    }
    (1..=3)
        .map(|i| dir.join(format!("bench-{i}-of-3.json")))
        .collect()
}

#[test]
fn three_bench_shards_merge_into_the_unsharded_report() {
    let dir = scratch("bench");
    let whole: serde_json::Value =
        serde_json::from_str(&ok(bin().args(BENCH).arg("--json").output().unwrap())).unwrap();
    let parts = bench_parts(&dir, BENCH);
    let merged: serde_json::Value = serde_json::from_str(&ok(bin()
        .arg("merge")
        .args(parts.iter().rev())
        .arg("--json")
        .output()
        .unwrap()))
    .unwrap();
    assert_eq!(whole["results"][1]["episodes"], 30);
    assert_eq!(
        without_timing(merged.clone()),
        without_timing(whole.clone())
    );
    // The timing fields are there, merged: the maximum decision time is a part's maximum.
    assert!(merged["results"][0]["decision_us_max"].as_f64().unwrap() > 0.0);

    // The text table is the same report's.
    let table = ok(bin().arg("merge").args(&parts).output().unwrap());
    assert!(
        table.starts_with("map kiting — 30 episodes, seed 7\n"),
        "{table}"
    );

    // A missing shard, a doubled one and one of another seed are named.
    let e = failed(
        bin()
            .arg("merge")
            .arg(&parts[0])
            .arg(&parts[2])
            .output()
            .unwrap(),
    );
    assert!(e.contains("missing: shard 2 "), "{e}");
    let e = failed(
        bin()
            .arg("merge")
            .args(&parts)
            .arg(&parts[1])
            .output()
            .unwrap(),
    );
    assert!(e.contains("shard 2 of 3 is given twice"), "{e}");
    let other = scratch("bench_other");
    let mut seed8: Vec<&str> = BENCH.to_vec();
    *seed8.last_mut().unwrap() = "8";
    let foreign = ok(bin()
        .args(&seed8)
        .args(["--shard", "2/3", "--part-out"])
        .arg(other.join("b2.json"))
        .output()
        .unwrap());
    assert!(foreign.contains("episodes 10..20 of 30"), "{foreign}");
    let e = failed(
        bin()
            .arg("merge")
            .arg(&parts[0])
            .arg(other.join("b2.json"))
            .arg(&parts[2])
            .output()
            .unwrap(),
    );
    assert!(e.contains("b2.json: from another configuration"), "{e}");
    assert!(e.contains("`seed` is 7 there, 8 here"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&other);
}

#[test]
fn a_shard_reads_its_index_from_the_cluster_engine() {
    let dir = scratch("env");
    let args = [
        "bench",
        "--map",
        "maps/kiting.json",
        "--episodes",
        "4",
        "--seed",
        "3",
    ];
    // Kubernetes counts its completion index from 0: index 1 is shard 2.
    let out = ok(bin()
        .args(args)
        .args(["--shard", "env/2", "--part-out"])
        .arg(dir.join("k-{I}.json"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env("JOB_COMPLETION_INDEX", "1")
        .output()
        .unwrap());
    assert!(out.starts_with("shard 2/2: episodes 2..4 of 4"), "{out}");
    assert!(dir.join("k-2.json").is_file());
    // Slurm's array ids are the script's: from 1 (`--array=1-N`).
    let out = ok(bin()
        .args(args)
        .args(["--shard", "env", "--part-out"])
        .arg(dir.join("s-{I}.json"))
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .output()
        .unwrap());
    assert!(out.starts_with("shard 1/2: episodes 0..2 of 4"), "{out}");
    let e = failed(
        bin()
            .args(args)
            .args(["--shard", "env", "--part-out"])
            .arg(dir.join("x.json"))
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap(),
    );
    assert!(
        e.contains("neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX"),
        "{e}"
    );
    // Both shards' parts make the 4-episode run, whichever engine numbered them.
    let merged = ok(bin()
        .arg("merge")
        .arg(dir.join("s-1.json"))
        .arg(dir.join("k-2.json"))
        .arg("--json")
        .output()
        .unwrap());
    let merged: serde_json::Value = serde_json::from_str(&merged).unwrap();
    let whole: serde_json::Value =
        serde_json::from_str(&ok(bin().args(args).arg("--json").output().unwrap())).unwrap();
    assert_eq!(without_timing(merged), without_timing(whole));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The recording's command line (seed 7, 6 episodes of kiting by the expert).
const RECORD: &[&str] = &[
    "record",
    "--map",
    "maps/kiting.json",
    "--agent",
    "expert",
    "--episodes",
    "6",
    "--seed",
    "7",
];

#[test]
fn three_record_shards_merge_into_the_file_one_process_writes() {
    let dir = scratch("record");
    for ext in ["jsonl", "jsonl.gz"] {
        let whole = dir.join(format!("whole.{ext}"));
        let one = ok(bin()
            .args(RECORD)
            .arg("--out")
            .arg(&whole)
            .output()
            .unwrap());
        for i in [2, 3, 1] {
            let out = ok(bin()
                .args(RECORD)
                .args(["--shard", &format!("{i}/3"), "--out"])
                .arg(dir.join(format!("part-{{I}}.{ext}")))
                .output()
                .unwrap());
            assert!(
                out.starts_with(&format!("shard {i}/3: recorded episodes")),
                "{out}"
            );
        }
        let parts: Vec<PathBuf> = (1..=3)
            .map(|i| dir.join(format!("part-{i}.{ext}")))
            .collect();
        // A part is itself a trace: its block of episodes, numbered as in the whole run.
        let t = qsrmicro::trace::read_trace(&parts[1]).unwrap();
        let ids: Vec<u32> = t.episodes.iter().map(|e| e.episode).collect();
        assert_eq!(ids, [2, 3]);
        assert_eq!(t.header.part.as_ref().unwrap().shard, 2);

        let merged = dir.join(format!("merged.{ext}"));
        let said = ok(bin()
            .arg("merge")
            .args(parts.iter().rev())
            .arg("--out")
            .arg(&merged)
            .output()
            .unwrap());
        assert_eq!(
            std::fs::read(&merged).unwrap(),
            std::fs::read(&whole).unwrap(),
            "{ext}: the merged trace differs from the one-process recording"
        );
        // The same summary line as the one-process recording, but for the file's name.
        let name = |s: &str, p: &Path| s.replace(&p.display().to_string(), "OUT");
        assert_eq!(name(&said, &merged), name(&one, &whole));

        let e = failed(
            bin()
                .arg("merge")
                .arg(&parts[0])
                .arg(&parts[1])
                .arg("--out")
                .arg(&merged)
                .output()
                .unwrap(),
        );
        assert!(e.contains("missing: shard 3 "), "{e}");
        let e = failed(
            bin()
                .arg("merge")
                .arg(&whole)
                .arg("--out")
                .arg(&merged)
                .output()
                .unwrap(),
        );
        assert!(e.contains("not a part file"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs shards 1..=3 of one job at the same time, shard i with the arguments `args(i)`
/// and `--shard i/3`; their outputs in shard order.
fn concurrent_shards(args: impl Fn(u32) -> Vec<String>) -> Vec<Output> {
    let children: Vec<_> = (1..=3)
        .map(|i| {
            bin()
                .args(args(i))
                .args(["--shard".to_string(), format!("{i}/3")])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect()
}

/// A JSON file with the fields `keys` (at any depth) removed.
fn json_without(path: &Path, keys: &[&str]) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value, keys: &[&str]) {
        match v {
            serde_json::Value::Object(m) => {
                for k in keys {
                    m.remove(*k);
                }
                m.values_mut().for_each(|x| strip(x, keys));
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| strip(x, keys)),
            _ => {}
        }
    }
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    strip(&mut v, keys);
    v
}

/// A small expert trace of kiting (4 episodes, seed 3) in `dir`.
fn small_trace(dir: &Path) -> PathBuf {
    let t = dir.join("kiting.trace.gz");
    ok(bin()
        .args(["record", "--map", "maps/kiting.json", "--agent", "expert"])
        .args(["--episodes", "4", "--seed", "3", "--out"])
        .arg(&t)
        .output()
        .unwrap());
    t
}

/// Strings of `xs`.
fn strings(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|x| x.to_string()).collect()
}

#[test]
fn three_train_shards_search_together_into_the_unsharded_model() {
    let dir = scratch("train");
    let trace = small_trace(&dir);
    let train = |out: &Path| -> Vec<String> {
        let mut a = strings(&["train", "--traces"]);
        a.extend([trace.display().to_string(), "--out".into()]);
        a.push(out.display().to_string());
        // Three outer steps of 8 candidates and one of 2: blocks of 2/3/3 and 0/1/1.
        a.extend(strings(&[
            "--search-iterations",
            "26",
            "--folds",
            "3",
            "--max-rows",
            "2000",
            "--final-rows",
            "2000",
        ]));
        a
    };
    let whole = dir.join("whole/m.json");
    ok(bin().args(train(&whole)).output().unwrap());
    let shard_out = |i: u32| dir.join(format!("shard{i}/m.json"));
    let sharded = |i: u32, exchange: &str| -> Vec<String> {
        let mut a = train(&shard_out(i));
        a.extend([
            "--shard-dir".to_string(),
            dir.join(exchange).display().to_string(),
        ]);
        a
    };
    let said: Vec<String> = concurrent_shards(|i| sharded(i, "exchange"))
        .into_iter()
        .map(ok)
        .collect();
    assert!(said[0].starts_with("trained "), "{}", said[0]);
    assert!(
        said[1].starts_with("shard 2/3: searched 26 candidates"),
        "{}",
        said[1]
    );
    // Shard 1 writes the model and the checkpoint one process writes, timing aside.
    let timing = ["search_seconds", "seconds"];
    assert_eq!(
        json_without(&shard_out(1), &timing),
        json_without(&whole, &timing)
    );
    assert_eq!(
        json_without(&dir.join("shard1/m.search.json"), &timing),
        json_without(&dir.join("whole/m.search.json"), &timing)
    );
    assert!(!shard_out(2).exists() && !shard_out(3).exists());
    let parts = std::fs::read_dir(dir.join("exchange")).unwrap().count();
    assert_eq!(parts, 4 * 3, "a part per step and shard");

    // A rerun shard (a pod rerun with the same index) finds every step's parts and
    // finishes alone, with the same model.
    std::fs::remove_dir_all(dir.join("shard1")).unwrap();
    let rerun = |exchange: &str, timeout: &str| {
        bin()
            .args(sharded(1, exchange))
            .args(["--shard", "1/3", "--shard-timeout", timeout])
            .output()
            .unwrap()
    };
    ok(rerun("exchange", "0"));
    assert_eq!(
        json_without(&shard_out(1), &timing),
        json_without(&whole, &timing)
    );

    // A shard alone in a fresh directory names the shards it waited for.
    let e = failed(rerun("empty", "1"));
    assert!(e.contains("shard 2 (") && e.contains("shard 3 ("), "{e}");
    assert!(e.contains("must run at the same time"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_parts_played_from_other_model_bytes_at_the_same_path_are_refused() {
    let dir = scratch("bench_model");
    let model = dir.join("m.json.gz");
    let agent = format!("learned:{}", model.display());
    let args = strings(&[
        "bench",
        "--map",
        "maps/kiting.json",
        "--episodes",
        "3",
        "--seed",
        "2",
    ]);
    let part = |i: u32, from: &str| {
        std::fs::copy(from, &model).unwrap();
        ok(bin()
            .args(&args)
            .args([
                "--agents",
                &agent,
                "--shard",
                &format!("{i}/3"),
                "--part-out",
            ])
            .arg(dir.join(format!("p{i}.json")))
            .output()
            .unwrap());
        dir.join(format!("p{i}.json"))
    };
    let parts = [
        part(1, "models/kiting-metric.json.gz"),
        part(2, "models/kiting-metric.json.gz"),
        part(3, "models/kiting-metric-dagger.json.gz"),
    ];
    let e = failed(bin().arg("merge").args(&parts).output().unwrap());
    assert!(e.contains("p3.json: from another configuration"), "{e}");
    assert!(e.contains("`files` is"), "{e}");
    // The same bytes merge.
    let p3 = part(3, "models/kiting-metric.json.gz");
    let merged = ok(bin()
        .arg("merge")
        .args(&parts[..2])
        .arg(p3)
        .arg("--json")
        .output()
        .unwrap());
    let whole = ok(bin()
        .args(&args)
        .args(["--agents", &agent, "--json"])
        .output()
        .unwrap());
    let v = |s: &str| without_timing(serde_json::from_str(s).unwrap());
    assert_eq!(v(&merged), v(&whole));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn three_dagger_shards_refit_the_unsharded_models() {
    let dir = scratch("dagger");
    let trace = small_trace(&dir);
    let mut args = strings(&["dagger", "--map", "maps/kiting.json", "--traces"]);
    args.push(trace.display().to_string());
    args.extend(strings(&[
        "--dagger-iterations",
        "1",
        "--episodes",
        "3",
        "--search-iterations",
        "10",
        "--final-rows",
        "2000",
        "--model-out",
    ]));
    // The unsharded run writes where shard 1 will, then moves aside: shard 1's files
    // then name the same paths as the unsharded run's.
    let run = dir.join("run");
    let mut whole = args.clone();
    whole.push(run.join("1/m.json").display().to_string());
    let one = ok(bin().args(&whole).output().unwrap());
    std::fs::rename(run.join("1"), dir.join("whole")).unwrap();
    let mut sharded = args.clone();
    sharded.push(run.join("{I}/m.json").display().to_string());
    sharded.extend([
        "--shard-dir".to_string(),
        dir.join("exchange").display().to_string(),
    ]);
    let said: Vec<String> = concurrent_shards(|_| sharded.clone())
        .into_iter()
        .map(ok)
        .collect();
    // Every shard reports the unsharded run's iterations and scores, and refits the same
    // models; shard 1's name the same files.
    let rows = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| {
                let mut w: Vec<&str> = l.split_whitespace().collect();
                if w[0].parse::<u32>().is_ok() {
                    w.remove(w.len() - 2); // an iteration's seconds
                }
                w.join(" ").replace(&run.display().to_string(), "RUN")
            })
            .collect()
    };
    let whole_rows = rows(&one);
    let timing = ["search_seconds", "seconds"];
    let files = ["m.json", "m.dagger-0.json", "m.dagger-1.json"];
    for (i, s) in said.iter().enumerate() {
        let mine = rows(s)
            .into_iter()
            .map(|l| l.replace(&format!("RUN/{}/", i + 1), "RUN/1/"))
            .collect::<Vec<_>>();
        assert_eq!(mine, whole_rows, "shard {}", i + 1);
        for f in files {
            let (a, b) = (
                dir.join("whole").join(f),
                run.join(format!("{}/{f}", i + 1)),
            );
            if i == 0 {
                assert_eq!(json_without(&a, &timing), json_without(&b, &timing), "{f}");
            } else {
                // Other shards' models name their own trace files.
                let paths = ["search_seconds", "seconds", "path", "agent", "fnv1a64"];
                assert_eq!(json_without(&a, &paths), json_without(&b, &paths), "{f}");
            }
        }
    }
    // The iteration's trace is the one one process records.
    assert_eq!(
        std::fs::read(dir.join("whole/m.dagger-1.trace.gz")).unwrap(),
        std::fs::read(run.join("1/m.dagger-1.trace.gz")).unwrap()
    );
    let e = failed(
        bin()
            .args(&args)
            .arg(run.join("m.json"))
            .args(["--shard", "1/3", "--shard-dir"])
            .arg(dir.join("exchange"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("put {I}"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exchanged_record_shards_each_join_the_trace_one_process_records() {
    // The study's sharded recording (reproduce --shard): three shards at once, each
    // ending with the whole trace.
    use qsrmicro::run::record::{RecordOptions, record, record_exchanged};
    use qsrmicro::shard::{Exchange, Shard};
    let dir = scratch("record_exchanged");
    let opts = |out: PathBuf| RecordOptions {
        map: PathBuf::from("maps/kiting.json"),
        agent: "expert".into(),
        episodes: 4,
        seed: 5,
        out,
        noise: None,
        progress: false,
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let whole = record(&opts(dir.join("whole.trace.gz")), &stop).unwrap();
    let handles: Vec<_> = (1..=3)
        .map(|i| {
            let (o, d) = (opts(dir.join(format!("s{i}/t.trace.gz"))), dir.clone());
            std::thread::spawn(move || {
                let x = Exchange {
                    dir: d.join("exchange"),
                    shard: Shard::new(i, 3).unwrap(),
                    timeout: std::time::Duration::from_secs(600),
                };
                let stop = std::sync::atomic::AtomicBool::new(false);
                record_exchanged(&o, &x, "record-kiting", &stop).unwrap()
            })
        })
        .collect();
    let want = std::fs::read(dir.join("whole.trace.gz")).unwrap();
    for (i, h) in handles.into_iter().enumerate() {
        let got = h.join().unwrap();
        assert_eq!(got, whole, "shard {}", i + 1);
        let t = dir.join(format!("s{}/t.trace.gz", i + 1));
        assert_eq!(std::fs::read(&t).unwrap(), want, "shard {}", i + 1);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The smallest study that still takes every sharded step of `reproduce`: one map (2
/// Dragoons vs 3 Hydralisks, whose episodes are short), 4 recorded expert episodes, two
/// search candidates per QSR model and one per metric model, one DAgger iteration of 2
/// episodes per model with its iterate chosen on 2 common selection episodes, 4 benchmark
/// episodes per agent.
const STUDY: &[&str] = &[
    "reproduce",
    "--quick",
    "--only-map",
    "dragoons_vs_hydralisks",
    "--record-episodes",
    "4",
    "--bench-episodes",
    "4",
    "--search-iterations",
    "2",
    "--metric-search-iterations",
    "1",
    "--dagger-iterations",
    "1",
    "--dagger-episodes",
    "2",
    "--select-episodes",
    "2",
    "--seed",
    "3",
];

/// A results page without what differs between runs of the same study: the command line,
/// the decision-time and training-seconds columns and the decision-time target's
/// measurement.
fn page_without_timing(page: &str) -> Vec<String> {
    let mut timed = false; // the last column of the table being read is a time
    page.lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("Written by `") {
                return format!("Written by `CMD{}", &rest[rest.find("` (").unwrap()..]);
            }
            if !l.starts_with('|') {
                timed = false;
                return l.to_string();
            }
            if l.contains("decision p50") || l.contains("training (s)") {
                timed = true;
                return l.to_string();
            }
            if l.contains("decision time p99") {
                return "decision time target".into();
            }
            if timed {
                let cells: Vec<&str> = l.trim_end_matches('|').split('|').collect();
                return cells[..cells.len() - 1].join("|");
            }
            l.to_string()
        })
        .collect()
}

#[test]
fn three_reproduce_shards_write_the_unsharded_study() {
    let dir = scratch("reproduce");
    let study = |work: &Path, doc: &Path| -> Vec<String> {
        let mut a = strings(STUDY);
        a.extend(["--work".into(), work.display().to_string()]);
        a.extend(["--doc".into(), doc.display().to_string()]);
        a
    };
    // The unsharded run works where shard 1 will, then moves aside: shard 1's models then
    // name the same trace paths.
    let run = dir.join("run");
    ok(bin()
        .args(study(&run.join("1"), &dir.join("whole/results.md")))
        .output()
        .unwrap());
    std::fs::rename(run.join("1"), dir.join("whole/work")).unwrap();
    let mut sharded = study(&run.join("{I}"), &dir.join("sharded/results.md"));
    sharded.extend([
        "--shard-dir".to_string(),
        dir.join("exchange").display().to_string(),
    ]);
    for o in concurrent_shards(|_| sharded.clone()) {
        ok(o);
    }
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
    let whole = page_without_timing(&read(&dir.join("whole/results.md")));
    // Every shard's page (shard 1's at --doc, the others' in their work directories) and
    // plots are the one process's.
    let pages = [
        dir.join("sharded"),
        run.join("2").to_path_buf(),
        run.join("3").to_path_buf(),
    ];
    for (i, d) in pages.iter().enumerate() {
        let page = page_without_timing(&read(&d.join("results.md")));
        assert_eq!(page, whole, "shard {}'s page", i + 1);
        let svg = "plots/dragoons_vs_hydralisks.svg";
        assert_eq!(
            read(&d.join(svg)),
            read(&dir.join("whole").join(svg)),
            "shard {}",
            i + 1
        );
    }
    // The masks hide the timings only: a score that differs is seen.
    let tampered = read(&dir.join("whole/results.md")).replacen("| 100.0 % [", "| 75.0 % [", 1);
    assert_ne!(page_without_timing(&tampered), whole);
    assert!(whole.iter().filter(|l| l.starts_with('|')).count() > 40);
    // The human study runs within the study: the page links its own page and plots it,
    // and sums it up in a line per map (the study's summary, not where its page went).
    assert!(
        whole.iter().any(|l| l == "## The human study"),
        "no human study on the page"
    );
    assert!(
        whole
            .iter()
            .any(|l| l.starts_with("- dragoons_vs_hydralisks: ") && l.contains(" subjects (")),
        "no summary line of the human study"
    );
    assert!(!whole.iter().any(|l| l.starts_with("- wrote ")));
    let human = |d: &Path| -> Vec<String> {
        let h = read(&d.join("human-study.md"));
        assert!(
            d.join("plots/human-study-dragoons_vs_hydralisks.svg")
                .exists()
        );
        // All but its command line.
        h.lines()
            .filter(|l| !l.starts_with("qsrmicro "))
            .map(String::from)
            .collect()
    };
    let h = human(&dir.join("whole"));
    assert!(h.iter().any(|l| l.contains("dragoons_vs_hydralisks")));
    assert_eq!(human(&dir.join("sharded")), h, "the human study's page");

    // Shard 1's traces are the unsharded run's, byte for byte; its models too, timing
    // fields aside.
    let mut files = 0;
    for e in std::fs::read_dir(dir.join("whole/work")).unwrap() {
        let a = e.unwrap().path();
        if a.is_dir() {
            continue; // the human study's own work: its page is compared above
        }
        let b = run.join("1").join(a.file_name().unwrap());
        let name = a.display().to_string();
        if name.ends_with(".json") {
            let timing = ["search_seconds", "seconds"];
            assert_eq!(
                json_without(&a, &timing),
                json_without(&b, &timing),
                "{name}"
            );
        } else {
            assert_eq!(
                std::fs::read(&a).unwrap(),
                std::fs::read(&b).unwrap(),
                "{name}"
            );
        }
        files += 1;
    }
    assert!(files >= 19, "{files} files");
    // The steps went through the exchange: the recording's, every search's and every
    // DAgger run's parts.
    let x = dir.join("exchange");
    assert!(
        x.join("record-dragoons_vs_hydralisks.shard-3-of-3.trace.gz")
            .is_file()
    );
    for model in ["qsr", "metric", "enemy"] {
        let search = x.join(format!("dragoons_vs_hydralisks-{model}"));
        assert!(
            std::fs::read_dir(&search).unwrap().count() >= 3,
            "{search:?}"
        );
        let rollouts = x.join(format!(
            "dragoons_vs_hydralisks-{model}-dagger/dagger-1-rollouts.shard-2-of-3.trace.gz"
        ));
        assert!(rollouts.is_file(), "{rollouts:?}");
        let select = rollouts.with_file_name("dagger-select-1.shard-1-of-3.json");
        assert!(select.is_file(), "{select:?}");
    }
    // Each iterate was chosen on the selection episodes.
    assert_eq!(
        whole
            .iter()
            .filter(|l| l.contains("; on 2 common selection episodes"))
            .count(),
        3,
        "{whole:#?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exchanged_bench_shards_each_play_their_block_and_report_the_whole_run() {
    // The study's sharded benchmarks: three shards at once, each playing a third of the
    // episodes and ending with the one-process report, its agents named by its own specs.
    use qsrmicro::bench::part::{BenchPart, run_exchanged};
    use qsrmicro::bench::{BenchOptions, run_bench_episodes};
    use qsrmicro::shard::{Exchange, Shard};
    let dir = scratch("bench_exchanged");
    let s = qsrmicro::sim::Scenario::load(Path::new("maps/kiting.json")).unwrap();
    // Each shard plays the same model from a path of its own.
    let model = |i: u32| {
        let p = dir.join(format!("s{i}/m.json.gz"));
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::copy("models/kiting-metric.json.gz", &p).unwrap();
        format!("learned:{}", p.display())
    };
    let specs = |i: u32| vec!["expert".to_string(), model(i)];
    let opts = BenchOptions {
        episodes: 5,
        seed: 4,
        progress: false,
        parallel: true,
        clock: qsrmicro::agents::timed::DecisionClock::Wall,
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (whole, whole_eps) = run_bench_episodes(&s, &specs(1), &opts, &stop).unwrap();
    let specs: Vec<Vec<String>> = (1..=3).map(specs).collect();
    let handles: Vec<_> = (1..=3)
        .map(|i| {
            let (s, specs, d) = (s.clone(), specs[i - 1].clone(), dir.clone());
            std::thread::spawn(move || {
                let x = Exchange {
                    dir: d.join("exchange"),
                    shard: Shard::new(i as u32, 3).unwrap(),
                    timeout: std::time::Duration::from_secs(600),
                };
                let stop = std::sync::atomic::AtomicBool::new(false);
                run_exchanged(&s, &specs, &opts, &x, "bench", &stop).unwrap()
            })
        })
        .collect();
    let v = |r: &qsrmicro::bench::BenchReport| without_timing(serde_json::to_value(r).unwrap());
    for (i, h) in handles.into_iter().enumerate() {
        let (mut r, eps) = h.join().unwrap();
        assert_eq!(eps, whole_eps, "shard {}", i + 1);
        assert_eq!(r.results[1].agent, specs[i][1], "shard {}", i + 1);
        r.results[1].agent = whole.results[1].agent.clone();
        assert_eq!(v(&r), v(&whole), "shard {}", i + 1);
    }
    // Shard 2 played episodes 1 and 2 (of 0..5) only.
    let p: BenchPart = serde_json::from_slice(
        &std::fs::read(dir.join("exchange/bench.shard-2-of-3.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(p.part.items, [1, 3]);
    assert_eq!(p.agents[1].episodes, whole_eps[1][1..3]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_dagger_shard_stopped_while_recording_writes_no_part_and_ends_as_one_process() {
    // Stopped before its first episode (Ctrl-C at once): the recording is short, as one
    // process's is, which DAgger does not train on; no part and no temporary file stay.
    use qsrmicro::dagger::record::{DaggerRecordOptions, Mixing};
    use qsrmicro::dagger::shard::record_dagger_sharded;
    use qsrmicro::shard::{Exchange, Shard};
    let dir = scratch("dagger_stopped");
    let x = Exchange {
        dir: dir.join("exchange"),
        shard: Shard::new(2, 3).unwrap(),
        timeout: std::time::Duration::from_secs(600),
    };
    let opts = DaggerRecordOptions {
        map: PathBuf::from("maps/kiting.json"),
        actor: "learned:models/kiting-qsr.json.gz".into(),
        labeller: "expert".into(),
        episodes: 6,
        seed: 2,
        out: dir.join("t.trace.gz"),
        progress: false,
        mixing: Mixing::default(),
    };
    let stop = std::sync::atomic::AtomicBool::new(true);
    let r = record_dagger_sharded(&opts, &x, "s", serde_json::json!("m"), &stop).unwrap();
    assert_eq!(r.written, 0);
    assert!(!opts.out.exists());
    let left: Vec<_> = std::fs::read_dir(&x.dir)
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ctrl-C stops a sharded `dagger` waiting for the other shards as it stops one process:
/// it prints the iterations it finished and the model it output, and exits with success;
/// run again with the other shard, it reuses its part.
#[cfg(unix)]
#[test]
fn an_interrupted_dagger_shard_stops_cleanly_and_its_rerun_reuses_its_part() {
    let dir = scratch("dagger_ctrlc");
    let trace = small_trace(&dir);
    let mut args = strings(&["dagger", "--map", "maps/kiting.json", "--traces"]);
    args.push(trace.display().to_string());
    args.extend(strings(&[
        "--base-model",
        "models/kiting-qsr.json.gz",
        "--dagger-iterations",
        "1",
        "--episodes",
        "2",
        "--final-rows",
        "2000",
        "--shard-timeout",
        "300",
        "--model-out",
    ]));
    args.push(dir.join("run/{I}/m.json").display().to_string());
    args.push("--shard-dir".into());
    args.push(dir.join("exchange").display().to_string());
    // Shard 1 of 2 alone: it records its block of iteration 1's rollouts, then waits for
    // shard 2's.
    let part = dir.join("exchange/dagger-1-rollouts.shard-1-of-2.json");
    let out = cli::interrupt_when(
        bin().args(&args).args(["--shard", "1/2"]),
        || part.exists(),
        240,
        "shard 1's part",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("interrupted while waiting for shard 2 of 2"),
        "{err}"
    );
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("(iterate 0,"), "{said}");
    assert!(!dir.join("run/1/m.dagger-1.json").exists());
    // Both shards now: shard 1 reuses its part (its trace part is not recorded again) and
    // both refit the same model.
    let kept = std::fs::metadata(part.with_extension("trace.gz"))
        .unwrap()
        .modified()
        .unwrap();
    let both: Vec<_> = (1..=2)
        .map(|i| {
            bin()
                .args(&args)
                .args(["--shard", &format!("{i}/2")])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in both {
        ok(c.wait_with_output().unwrap());
    }
    let again = std::fs::metadata(part.with_extension("trace.gz"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(kept, again);
    let paths = ["search_seconds", "seconds", "path", "agent", "fnv1a64"];
    assert_eq!(
        json_without(&dir.join("run/1/m.dagger-1.json"), &paths),
        json_without(&dir.join("run/2/m.dagger-1.json"), &paths)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
