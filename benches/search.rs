//! Representation-search speed: `search` (cross-validated C4.5 over QSR granularities) on
//! recorded traces, timed apart from reading them. `QSRMICRO_SEARCH_TRACES` names trace
//! files (comma-separated; default: a synthetic toy trace), `QSRMICRO_SEARCH_ITERATIONS`
//! the candidates (default 16). The search is `train`'s (its folds and action labels).
//! Prints the search time and a fingerprint of its result (timing fields excluded), so two
//! builds can be compared for identical searches.

use qsrmicro::learn::lbo::train::{DEFAULT_FOLDS, default_actions};
use qsrmicro::learn::lbo::{Observed, SearchConfig, search};
use std::time::Instant;

/// CPU seconds (user + system) this process has used so far, from `/proc/self/stat`
/// (0 where it cannot be read): on a shared machine a steadier figure than wall time.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |(_, s)| s);
    let f: Vec<f64> = after
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

fn main() {
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let dir = std::env::temp_dir().join(format!("qsrmicro-search-bench-{}", std::process::id()));
    let paths: Vec<std::path::PathBuf> = match env("QSRMICRO_SEARCH_TRACES") {
        Some(v) => v.split(',').map(Into::into).collect(),
        None => {
            std::fs::create_dir_all(&dir).expect("temp dir");
            let p = dir.join("toy.jsonl.gz");
            qsrmicro::learn::lbo::toy_world::write_trace(&p, 20, 7, 400).expect("toy trace");
            vec![p]
        }
    };
    let iterations = env("QSRMICRO_SEARCH_ITERATIONS").map_or(16, |v| v.parse().expect("number"));
    let t = Instant::now();
    let data = Observed::from_traces(&paths).expect("traces");
    let read = t.elapsed().as_secs_f64();
    let vocab = data.vocab(&default_actions());
    let cfg = SearchConfig {
        iterations,
        folds: DEFAULT_FOLDS,
        ..SearchConfig::default()
    };
    let (t, cpu) = (Instant::now(), cpu_seconds());
    let mut res = search(&data, &vocab, &cfg).expect("search");
    let (secs, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - cpu);
    res.seconds = 0.0;
    let json = serde_json::to_vec(&res).expect("json");
    let fp = qsrmicro::learn::lbo::observed::fnv1a64(&json);
    println!(
        "search: {iterations} candidates on {} rows in {secs:.2} s ({cpu:.2} CPU s; traces read in {read:.1} s); \
         result fingerprint {fp:016x}",
        res.rows
    );
    let _ = std::fs::remove_dir_all(&dir);
}
