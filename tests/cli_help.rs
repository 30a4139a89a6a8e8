//! The command line's promises: every option of every command says what it does, `--help`
//! lists every command under one task, an option name means one thing in every command,
//! and `train` without options makes the kind of model `reproduce` ships.

use clap::Parser;
use qsrmicro::cli::{Cli, Cmd, GROUPS, command};
use std::path::{Path, PathBuf};
use std::process::Command;

fn help(path: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
        .args(path)
        .arg("--help")
        .output()
        .expect("run qsrmicro");
    assert!(out.status.success(), "{path:?} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// Every command path below `cmd` (`["maps", "check"]`, …), `help` aside.
fn paths(cmd: &clap::Command, prefix: &[String], out: &mut Vec<Vec<String>>) {
    for s in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        let mut p = prefix.to_vec();
        p.push(s.get_name().to_string());
        out.push(p.clone());
        paths(s, &p, out);
    }
}

/// The option and argument lines of a `--help` text that no description follows (clap
/// prints an option without help as its bare flag, perhaps with its default).
fn undescribed(text: &str) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let indent = |l: &str| l.len() - l.trim_start().len();
    let not_text = |t: &str| t.is_empty() || t.starts_with('[') || t.starts_with("Possible values");
    let mut out = Vec::new();
    let mut in_args = false;
    for (i, line) in lines.iter().enumerate() {
        if !line.starts_with(' ') && line.ends_with(':') {
            in_args = !matches!(*line, "Commands:" | "Usage:");
            continue;
        }
        let t = line.trim_start();
        if !in_args || indent(line) > 6 || !(t.starts_with('-') || t.starts_with('<')) {
            continue;
        }
        let rest = t.split_once("  ").map_or("", |(_, r)| r.trim());
        let next = lines.get(i + 1).copied().unwrap_or("");
        let described = !not_text(rest)
            || (indent(next) > indent(line)
                && !not_text(next.trim())
                && !next.trim_start().starts_with('-'));
        if !described {
            out.push(t.to_string());
        }
    }
    out
}

#[test]
fn every_option_of_every_command_has_help_text() {
    let mut all = Vec::new();
    paths(&command(), &[], &mut all);
    assert!(all.len() >= 16, "{all:?}");
    let mut missing = Vec::new();
    for p in &all {
        let p: Vec<&str> = p.iter().map(String::as_str).collect();
        for long in [true, false] {
            let mut args = p.clone();
            if !long {
                // `-h`: the short form, one line per option.
                let out = Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
                    .args(&args)
                    .arg("-h")
                    .output()
                    .unwrap();
                args.push("-h");
                let text = String::from_utf8(out.stdout).unwrap();
                missing.extend(
                    undescribed(&text)
                        .into_iter()
                        .map(|l| format!("{args:?}: {l}")),
                );
            } else {
                let text = help(&args);
                assert!(text.contains("Options:"), "{args:?}:\n{text}");
                missing.extend(
                    undescribed(&text)
                        .into_iter()
                        .map(|l| format!("{args:?}: {l}")),
                );
            }
        }
    }
    // The same from clap's definition.
    fn check(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
        for a in cmd.get_arguments().filter(|a| !a.is_hide_set()) {
            if a.get_help().is_none() && a.get_long_help().is_none() {
                missing.push(format!("{path}: {}", a.get_id()));
            }
        }
        for s in cmd.get_subcommands() {
            check(s, &format!("{path} {}", s.get_name()), missing);
        }
    }
    check(&command(), "qsrmicro", &mut missing);
    assert!(
        missing.is_empty(),
        "options without help text:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_checker_sees_an_option_without_help() {
    let text = "Usage: x [OPTIONS]\n\nOptions:\n      --map <MAP>\n\n      --seed <SEED>\n          \
                Seed\n\n      --episodes <EPISODES>  [default: 100]\n      --json  Print JSON\n  \
                -h, --help\n          Print help\n";
    assert_eq!(
        undescribed(text),
        ["--map <MAP>", "--episodes <EPISODES>  [default: 100]"]
    );
}

#[test]
fn help_lists_every_command_under_one_task() {
    let text = help(&[]);
    let names: Vec<String> = command()
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .filter(|n| n != "help")
        .collect();
    let grouped: Vec<&str> = GROUPS.iter().flat_map(|(_, c)| c.iter().copied()).collect();
    let mut a = names.clone();
    a.sort();
    let mut b: Vec<String> = grouped.iter().map(|s| s.to_string()).collect();
    b.sort();
    assert_eq!(a, b, "every command in exactly one group");
    for (title, cmds) in GROUPS {
        assert!(text.contains(&format!("{title}:\n")), "{text}");
        for c in *cmds {
            assert!(
                text.lines().any(|l| l.starts_with(&format!("  {c} "))),
                "`{c}` not listed:\n{text}"
            );
        }
    }
    assert!(!text.contains("Commands:"), "{text}");
}

fn parse(args: &[&str]) -> Cmd {
    Cli::try_parse_from(std::iter::once("qsrmicro").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("{args:?}: {e}"))
        .command
}

#[test]
fn train_without_options_gives_reproduces_plain_qsr_options() {
    let Cmd::Train(t) = parse(&["train", "--traces", "t.trace.gz", "--out", "m.json"]) else {
        panic!()
    };
    let Cmd::Reproduce(r) = parse(&["reproduce"]) else {
        panic!()
    };
    let mut train = t.options();
    let mut study = qsrmicro::study::plain_qsr_options(
        &r.options(String::new()),
        Path::new("t.trace.gz"),
        PathBuf::from("m.json"),
    );
    train.progress = false;
    study.progress = false;
    assert_eq!(format!("{train:?}"), format!("{study:?}"));
    assert_eq!(train.actions.health_bins, 3);
}

#[test]
fn search_action_and_seed_defaults_agree_across_commands() {
    let Cmd::Train(t) = parse(&["train", "--traces", "t", "--out", "m"]) else {
        panic!()
    };
    let Cmd::Dagger(d) = parse(&["dagger", "--map", "m", "--traces", "t", "--model-out", "o"])
    else {
        panic!()
    };
    let Cmd::Compare(c) = parse(&["compare", "--traces", "t"]) else {
        panic!()
    };
    let (t, d, c) = (t.options(), d.options(), c.options());
    assert_eq!(d.search_iterations, t.iterations);
    assert_eq!(c.iterations, t.iterations);
    assert_eq!(c.folds, t.folds);
    assert_eq!(d.actions, t.actions);
    assert_eq!(c.actions, t.actions);
    assert_eq!((d.seed, c.seed), (t.seed, t.seed));
    for args in [
        &["play", "--map", "m"][..],
        &["bench", "--map", "m"],
        &["record", "--map", "m", "--out", "o"],
        &["serve", "--map", "m", "--port", "0"],
    ] {
        let seed = match parse(args) {
            Cmd::Play(a) => a.seed.seed,
            Cmd::Bench(a) => a.options().seed,
            Cmd::Record(a) => a.options().seed,
            Cmd::Serve(a) => a.options().seed,
            _ => unreachable!(),
        };
        assert_eq!(seed, t.seed, "{args:?}");
    }
}

#[test]
fn an_option_name_means_one_thing() {
    // Search candidates: `--search-iterations` everywhere (`--iterations` a hidden alias
    // where it meant that).
    let Cmd::Train(t) = parse(&["train", "--traces", "t", "--out", "m", "--iterations", "4"])
    else {
        panic!()
    };
    assert_eq!(t.options().iterations, 4);
    let Cmd::Dagger(d) = parse(&[
        "dagger",
        "--map",
        "m",
        "--traces",
        "t",
        "--model-out",
        "o",
        "--dagger-iterations",
        "2",
        "--search-iterations",
        "7",
        "--research-search-iterations",
        "3",
    ]) else {
        panic!()
    };
    let d = d.options();
    assert_eq!(
        (d.iterations, d.search_iterations, d.research_iterations),
        (2, 7, 3)
    );
    // DAgger rounds are not `--iterations`.
    let dagger = [
        "qsrmicro",
        "dagger",
        "--map",
        "m",
        "--traces",
        "t",
        "--model-out",
        "o",
    ];
    assert!(Cli::try_parse_from(dagger.iter().chain(&["--iterations", "2"])).is_err());
    let Cmd::Reproduce(r) = parse(&[
        "reproduce",
        "--search-iterations",
        "9",
        "--dagger-iterations",
        "1",
    ]) else {
        panic!()
    };
    let r = r.options(String::new());
    assert_eq!((r.iterations, r.dagger_iterations), (Some(9), Some(1)));
}
