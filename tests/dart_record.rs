//! `record --noise` (DART): the trace keeps the demonstrator's intended commands while
//! perturbed ones are played, repeats bit for bit under a seed, says so in its header, and
//! trains from the recorded commands.

use qsrmicro::agents::by_name;
use qsrmicro::game::{Agent, Command, EpisodeInfo, Observation};
use qsrmicro::run::Recorder;
use qsrmicro::run::perturb::{Noise, Perturber};
use qsrmicro::run::record::{RecordOptions, record};
use qsrmicro::run::run_episode;
use qsrmicro::sim::Scenario;
use qsrmicro::trace::{FrameRecord, LABELS_COMMANDS, read_trace};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn map(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("maps")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Keeps what the wrapped agent's commands are once it has acted: what is played.
struct Played<'a> {
    inner: &'a mut dyn Agent,
    played: Vec<Vec<Command>>,
}

impl Agent for Played<'_> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.inner.start_episode(info);
    }
    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.inner.act(obs, out);
        self.played.push(out.clone());
    }
}

/// One kiting episode of the expert recorded with `noise`: (recorded frames, played commands).
fn episode(noise: Option<Noise>, seed: u64) -> (Vec<FrameRecord>, Vec<Vec<Command>>) {
    let s = Scenario::load(&map("kiting.json")).unwrap();
    let mut expert = by_name("expert").unwrap();
    let mut opponent = by_name(s.opponent()).unwrap();
    let mut rec = Recorder::new(expert.as_mut());
    rec.set_noise(noise.map(|n| Perturber::new(n, seed)));
    let mut played = Played {
        inner: &mut rec,
        played: Vec::new(),
    };
    run_episode(&s, [&mut played, opponent.as_mut()], seed);
    let played = played.played;
    (rec.take_frames(), played)
}

const NOISE: Noise = Noise {
    p: 0.3,
    max_turn_deg: 90.0,
};

#[test]
fn the_trace_keeps_the_intended_commands_while_perturbed_ones_are_played() {
    let (clean, clean_played) = episode(None, 7);
    let (noisy, played) = episode(Some(NOISE), 7);
    assert_eq!(noisy.len(), played.len());
    // Without noise the recorded commands are the played ones.
    assert!(
        clean
            .iter()
            .zip(&clean_played)
            .all(|(f, p)| f.commands == *p)
    );
    // With noise, some played moves differ from the recorded ones — only in their point:
    // the same units, the same kinds of command, in the same order.
    let mut differ = 0;
    for (f, p) in noisy.iter().zip(&played) {
        assert_eq!(f.commands.len(), p.len(), "frame {}", f.obs.frame);
        for (want, got) in f.commands.iter().zip(p) {
            assert_eq!(want.unit(), got.unit());
            assert_eq!(std::mem::discriminant(want), std::mem::discriminant(got));
            if want != got {
                assert!(matches!(want, Command::Move { .. }), "{want:?} perturbed");
                differ += 1;
            }
        }
    }
    assert!(
        differ > 10,
        "only {differ} perturbed commands in an episode at p = 0.3"
    );
    // Up to the first perturbed frame both episodes are the same play; there the noisy
    // trace records what the expert meant (the clean episode's command), not what was played.
    let first = noisy
        .iter()
        .zip(&played)
        .position(|(f, p)| f.commands != *p)
        .expect("a perturbed frame");
    for t in 0..=first {
        assert_eq!(noisy[t].obs, clean[t].obs, "frame {t} observed the same");
        assert_eq!(
            noisy[t].commands, clean[t].commands,
            "frame {t}: the intended commands"
        );
    }
    assert_ne!(played[first], clean_played[first]);
    // After it, the perturbation takes the episode elsewhere.
    assert!(
        noisy.iter().zip(&clean).any(|(a, b)| a.obs != b.obs),
        "the perturbed moves changed nothing"
    );
}

#[test]
fn a_noisy_recording_repeats_under_its_seed_and_says_where_its_labels_are() {
    let dir = scratch("dart_record");
    let opts = |out: PathBuf, seed: u64, noise: Option<Noise>| RecordOptions {
        map: map("kiting.json"),
        agent: "expert".into(),
        episodes: 2,
        seed,
        out,
        noise,
        progress: false,
    };
    let stop = AtomicBool::new(false);
    let a = dir.join("a.trace.gz");
    let b = dir.join("b.trace.gz");
    let c = dir.join("c.trace.gz");
    let sa = record(&opts(a.clone(), 3, Some(NOISE)), &stop).unwrap();
    record(&opts(b.clone(), 3, Some(NOISE)), &stop).unwrap();
    record(&opts(c.clone(), 4, Some(NOISE)), &stop).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
    let (points, turned) = sa.perturbed;
    let share = turned as f64 / points as f64;
    assert!(
        (0.2..0.4).contains(&share),
        "{turned} of {points} turned at p = 0.3"
    );
    let t = read_trace(&a).unwrap();
    assert_eq!(t.header.labels.as_deref(), Some(LABELS_COMMANDS));
    assert_eq!(t.header.labeller.as_deref(), Some("expert"));
    assert_eq!(t.header.perturbation.as_deref(), Some("dart p=0.3 turn=90"));
    // A plain trace is not appended to with perturbed episodes, nor the other way round.
    let plain = dir.join("plain.trace.gz");
    record(&opts(plain.clone(), 3, None), &stop).unwrap();
    let e = record(&opts(plain.clone(), 3, Some(NOISE)), &stop).unwrap_err();
    assert!(e.to_string().contains("dart p=0.3"), "{e}");
    let e = record(&opts(a.clone(), 3, None), &stop).unwrap_err();
    assert!(e.to_string().contains("labels `commands`"), "{e}");
    let e = record(
        &opts(
            dir.join("bad.trace.gz"),
            3,
            Some(Noise {
                p: 2.0,
                max_turn_deg: 90.0,
            }),
        ),
        &stop,
    )
    .unwrap_err();
    assert!(e.to_string().contains("--noise"), "{e}");
}

#[test]
fn command_labels_read_a_plain_trace_as_a_noiseless_dart_trace_reads() {
    use qsrmicro::learn::lbo::{LabelSource, Observed};
    let dir = scratch("command_labels");
    let opts = |out: PathBuf, noise: Option<Noise>| RecordOptions {
        map: map("kiting.json"),
        agent: "expert".into(),
        episodes: 2,
        seed: 9,
        out,
        noise,
        progress: false,
    };
    let stop = AtomicBool::new(false);
    let plain = dir.join("plain.trace.gz");
    let zero = dir.join("zero.trace.gz");
    record(&opts(plain.clone(), None), &stop).unwrap();
    record(
        &opts(
            zero.clone(),
            Some(Noise {
                p: 0.0,
                max_turn_deg: 90.0,
            }),
        ),
        &stop,
    )
    .unwrap();
    let orders = Observed::from_traces(&[&plain]).unwrap();
    let relabelled = Observed::from_traces_labelled(&[&plain], LabelSource::Commands).unwrap();
    let recorded = Observed::from_traces(&[&zero]).unwrap();
    // The same play: the noiseless trace's labels are the commands, as --command-labels reads them.
    assert_eq!(relabelled.samples, recorded.samples);
    let differ = orders
        .samples
        .iter()
        .zip(&relabelled.samples)
        .filter(|(a, b)| a.action != b.action)
        .count();
    assert!(
        differ > 0,
        "the orders and the commands label every sample alike"
    );
    assert_eq!(
        relabelled.sources[0].labels.as_deref(),
        Some(LABELS_COMMANDS)
    );
    assert_eq!(
        recorded.sources[0].labels, None,
        "its header says so already"
    );
    assert_eq!(orders.sources[0].labels, None);
}
