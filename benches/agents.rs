//! Decision time of the expert: one `act` call on an observation from the middle of a
//! fight (the budget is well under 1 ms per frame; tournaments allow 55 ms).
//!
//! `cargo bench --bench agents`.

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::agents::expert::Expert;
use qsrmicro::agents::{Agent, EpisodeInfo, by_name};
use qsrmicro::game::{Command, Observation};
use qsrmicro::sim::{Episode, Scenario};
use std::hint::black_box;
use std::path::Path;

/// Plays `frames` frames of `map` with the expert against the map's opponent and returns
/// the expert (in its mid-episode state) with player 0's observation of that frame.
fn mid_fight(map: &str, frames: u32) -> (Expert, Observation) {
    let s =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("maps").join(map)).expect("map");
    let mut ep = Episode::new(&s, 1);
    let mut expert = Expert::new();
    let mut opp = by_name(s.opponent()).expect("opponent");
    for (p, a) in [&mut expert as &mut dyn Agent, opp.as_mut()]
        .into_iter()
        .enumerate()
    {
        a.start_episode(&EpisodeInfo {
            map: s.map(),
            player: p as u8,
            seed: 7 + p as u64,
            index: 0,
        });
    }
    let (mut c0, mut c1) = (Vec::<Command>::new(), Vec::<Command>::new());
    for _ in 0..frames {
        if ep.result().is_some() {
            break;
        }
        c0.clear();
        c1.clear();
        expert.act(&ep.observe(0), &mut c0);
        opp.act(&ep.observe(1), &mut c1);
        ep.step([&c0, &c1]);
    }
    let obs = ep.observe(0);
    assert!(
        !obs.own.is_empty() && !obs.enemies.is_empty(),
        "{map}: no fight at frame {frames}"
    );
    (expert, obs)
}

fn decisions(c: &mut Criterion) {
    for (name, map, frames) in [
        ("expert act: kiting, frame 900", "kiting.json", 900),
        (
            "expert act: 2 Dragoons vs 3 Hydralisks, frame 150",
            "dragoons_vs_hydralisks.json",
            150,
        ),
        (
            "expert act: Fall of the Empire, frame 150",
            "fall_of_the_empire.json",
            150,
        ),
    ] {
        let (mut expert, obs) = mid_fight(map, frames);
        let mut out = Vec::new();
        c.bench_function(name, |b| {
            b.iter(|| {
                out.clear();
                expert.act(black_box(&obs), &mut out);
                black_box(out.len())
            })
        });
    }
}

criterion_group!(benches, decisions);
criterion_main!(benches);
