//! `qsrmicro rl` as a user runs it: a run is reproducible from its seed, resumes from its
//! checkpoint to the very policy an uninterrupted run learns, refuses a checkpoint of
//! other options, writes its learning curve; EXPERT-LbO with φ = 1 plays exactly the
//! learned model; the `rl:PATH` agent plays the policy in `bench` and a bad policy file is
//! a clear error; several seeds train in one job, sharded or not, to the same policies.

#[path = "common/cli.rs"]
mod cli;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn qsrmicro(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("qsrmicro runs")
}

fn ok(args: &[&str]) -> String {
    let o = qsrmicro(args);
    assert!(
        o.status.success(),
        "qsrmicro {args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qsrmicro-rl-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The arguments of a short 2 Dragoons vs 3 Hydralisks run of `algo` into `out`.
fn train_args(algo: &str, out: &Path, episodes: u32, seed: u32) -> Vec<String> {
    short_run(algo, out, episodes, &["--seed".into(), seed.to_string()])
}

/// [`train_args`] with the seed arguments `seeds` (`--seed S` or `--seeds A,B,…`).
fn short_run(algo: &str, out: &Path, episodes: u32, seeds: &[String]) -> Vec<String> {
    let mut args: Vec<String> = [
        "rl",
        "--map",
        "maps/dragoons_vs_hydralisks.json",
        "--expert",
        "models/dragoons_vs_hydralisks.json.gz",
        "--algo",
        algo,
        "--checkpoint-every",
        "2",
        "--eval-episodes",
        "2",
        "--bits",
        "16",
    ]
    .map(String::from)
    .to_vec();
    args.extend(["--episodes".into(), episodes.to_string()]);
    args.extend(seeds.iter().cloned());
    args.extend(["--out".into(), out.display().to_string()]);
    args
}

/// Runs [`train_args`] with `extra` arguments.
fn train(algo: &str, out: &Path, episodes: u32, seed: u32, extra: &[&str]) -> String {
    let mut args = train_args(algo, out, episodes, seed);
    args.extend(extra.iter().map(|a| a.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&args)
}

fn gunzip(p: &Path) -> String {
    use std::io::Read;
    let mut s = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(p).unwrap())
        .read_to_string(&mut s)
        .unwrap();
    s
}

fn side(p: &Path, suffix: &str) -> PathBuf {
    PathBuf::from(format!("{}{suffix}", p.display()))
}

#[test]
fn a_run_is_reproducible_and_resumes_from_its_checkpoint_to_the_same_policy() {
    let d = dir("resume");
    let whole = d.join("whole.json.gz");
    let again = d.join("again.json.gz");
    let parts = d.join("parts.json.gz");
    let other = d.join("other.json.gz");
    let printed = train("rl-qsr-expert", &whole, 4, 7, &[]);
    assert!(printed.contains("4 episodes"), "{printed}");
    train("rl-qsr-expert", &again, 4, 7, &[]);
    train("rl-qsr-expert", &other, 4, 8, &[]);
    // Stopped after its checkpoint at episode 2, then run again for 4: it resumes.
    train("rl-qsr-expert", &parts, 2, 7, &[]);
    train("rl-qsr-expert", &parts, 4, 7, &[]);
    let policy = gunzip(&whole);
    assert_eq!(policy, gunzip(&again), "same seed, same policy");
    assert_eq!(
        policy,
        gunzip(&parts),
        "a resumed run learns what an uninterrupted one does"
    );
    assert_ne!(policy, gunzip(&other), "another seed, another policy");
    let csv = std::fs::read_to_string(side(&whole, ".csv")).unwrap();
    assert_eq!(csv, std::fs::read_to_string(side(&parts, ".csv")).unwrap());
    // One row per episode, with the greedy evaluation at the checkpoints.
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 5, "{csv}");
    assert!(rows[0].starts_with("episode,score,"), "{}", rows[0]);
    assert!(!rows[2].ends_with(',') && rows[1].ends_with(','), "{csv}");
    let svg = std::fs::read_to_string(side(&whole, ".svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("expert"), "{svg}");

    // A checkpoint of other options is not resumed.
    let mut args = train_args("rl-qsr-expert", &parts, 6, 7);
    args.extend(["--alpha".to_string(), "0.5".to_string()]);
    let o = qsrmicro(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint of a run with other options"),
        "{err}"
    );
    assert!(err.contains("parts.json.gz.checkpoint.state.json"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn expert_lbo_that_always_follows_the_model_plays_the_learned_model() {
    let d = dir("phi1");
    let out = d.join("phi1.json.gz");
    let (seed, n) = (3u32, 2u32);
    let _ = ok(&[
        "rl",
        "--map",
        "maps/kiting.json",
        "--expert",
        "models/kiting.json.gz",
        "--episodes",
        &n.to_string(),
        "--seed",
        &seed.to_string(),
        "--checkpoint-every",
        "100",
        "--eval-episodes",
        "1",
        "--bits",
        "16",
        "--phi",
        "1",
        "--phi-min",
        "1",
        "--rho",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(side(&out, ".csv")).unwrap();
    let (mut score, mut frames) = (0.0, 0.0);
    for row in csv.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        score += f[1].parse::<f64>().unwrap() / n as f64;
        frames += f[3].parse::<f64>().unwrap() / n as f64;
        assert_eq!(f[6], "1.0000", "every decision advised: {row}");
    }
    let bench = ok(&[
        "bench",
        "--map",
        "maps/kiting.json",
        "--agents",
        "learned:models/kiting.json.gz",
        "--episodes",
        &n.to_string(),
        "--seed",
        &seed.to_string(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&bench).unwrap();
    let r = &v["results"][0];
    assert!(score > 5.0, "the model kills: {score}");
    assert_eq!(r["score_mean"].as_f64().unwrap(), score, "{csv}");
    assert_eq!(r["frames_mean"].as_f64().unwrap(), frames, "{csv}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_rl_agent_plays_a_policy_in_bench_and_a_bad_policy_is_a_clear_error() {
    let d = dir("agent");
    let out = d.join("metric.json.gz");
    train("rl-metric", &out, 2, 1, &[]);
    let spec = format!("rl:{}", out.display());
    let bench = ok(&[
        "bench",
        "--map",
        "maps/dragoons_vs_hydralisks.json",
        "--agents",
        &spec,
        "--episodes",
        "2",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&bench).unwrap();
    assert_eq!(v["results"][0]["episodes"].as_u64(), Some(2), "{bench}");

    let bad = d.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"format": "qsrmicro-rl", "version": 1, "algo": "rl-qsr"}"#,
    )
    .unwrap();
    // `bench` with the policy `file`: it fails; its error message.
    let refused = |file: &Path| {
        let o = qsrmicro(&[
            "bench",
            "--map",
            "maps/dragoons_vs_hydralisks.json",
            "--agents",
            &format!("rl:{}", file.display()),
            "--episodes",
            "1",
        ]);
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = refused(&bad);
    assert!(
        err.contains("bad.json") && err.contains("not a qsrmicro RL policy"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");

    let model = d.join("model.json.gz");
    std::fs::write(&model, b"not gzip").unwrap();
    let err = refused(&model);
    assert!(err.contains("not a gzip file"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Ctrl-C stops a run between episodes; run again, it resumes from its last checkpoint and
/// ends with the policy of a run never interrupted.
#[cfg(unix)]
#[test]
fn an_interrupted_run_resumes_to_the_policy_of_an_uninterrupted_one() {
    let d = dir("ctrlc");
    let whole = d.join("whole.json.gz");
    let cut = d.join("cut.json.gz");
    train("rl-qsr-expert", &whole, 12, 5, &[]);
    let state = side(&cut, ".checkpoint.state.json");
    let out = cli::interrupt_when(
        Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(train_args("rl-qsr-expert", &cut, 12, 5)),
        || state.exists(),
        120,
        "a checkpoint",
    );
    cli::checked("the interrupted rl run", out);
    train("rl-qsr-expert", &cut, 12, 5, &[]);
    assert_eq!(gunzip(&whole), gunzip(&cut));
    let _ = std::fs::remove_dir_all(&d);
}

/// The summary of a multi-seed run without what differs between runs of the same job:
/// each seed's seconds and policy path.
fn summary_without_timing(s: &str) -> Vec<String> {
    s.lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.first().is_some_and(|w| w.parse::<u64>().is_ok()) {
                // seed, episodes, [seconds], expert, model, greedy, [path]
                format!("{} {} {} {} {}", f[0], f[1], f[3], f[4], f[5])
            } else {
                l.to_string()
            }
        })
        .collect()
}

#[test]
fn three_seeds_sharded_over_three_processes_merge_to_the_one_process_summary() {
    let d = dir("seeds");
    let run = |prefix: &str, extra: &[String]| -> String {
        let out = d.join(format!("{prefix}-{{seed}}.json.gz"));
        let seeds = ["--seeds".to_string(), "1,2,3".to_string()];
        let mut args = short_run("rl-qsr-expert", &out, 4, &seeds);
        args.extend(extra.iter().cloned());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&args)
    };
    let whole = run("whole", &[]);
    assert!(whole.contains("greedy policy over 3 seeds:"), "{whole}");
    let part = d.join("part-{I}.json");
    for i in 1..=3 {
        let said = run(
            "shard",
            &[
                "--shard".into(),
                format!("{i}/3"),
                "--part-out".into(),
                part.display().to_string(),
            ],
        );
        assert!(said.contains(&format!("shard {i}/3: seeds")), "{said}");
    }
    for seed in 1..=3 {
        let p = |prefix: &str| d.join(format!("{prefix}-{seed}.json.gz"));
        assert_eq!(
            gunzip(&p("whole")),
            gunzip(&p("shard")),
            "seed {seed}: the shard learned another policy"
        );
    }
    let parts: Vec<String> = (1..=3)
        .rev()
        .map(|i| d.join(format!("part-{i}.json")).display().to_string())
        .collect();
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    let merged = ok(&args);
    assert_eq!(
        summary_without_timing(&merged),
        summary_without_timing(&whole)
    );
    // A missing shard is named.
    let o = qsrmicro(&["merge", &parts[0], &parts[1]]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("missing: shard 1"), "{err}");
}
