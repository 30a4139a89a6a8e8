//! The shipped maps, the scenario scripts, determinism and the `play` / `bench` /
//! `maps check` commands.

use qsrmicro::agents::by_name;
use qsrmicro::run::run_episode;
use qsrmicro::sim::{Episode, Scenario, Scoring};
use std::path::{Path, PathBuf};
use std::process::Command as Process;

fn maps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("maps")
}

fn shipped_maps() -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(maps_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

fn qsrmicro(args: &[&str]) -> std::process::Output {
    Process::new(env!("CARGO_BIN_EXE_qsrmicro"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn every_shipped_map_loads_and_plays_a_little() {
    let maps = shipped_maps();
    for name in ["kiting", "dragoons_vs_hydralisks", "fall_of_the_empire"] {
        assert!(
            maps.iter().any(|p| p.file_stem().unwrap() == name),
            "{name}.json is shipped"
        );
        let variants = maps
            .iter()
            .filter(|p| {
                let s = p.file_stem().unwrap().to_string_lossy().to_string();
                s.starts_with(name) && s != name
            })
            .count();
        assert!(variants >= 1, "{name} has a held-out variant");
    }
    for p in &maps {
        let s = Scenario::load(p).unwrap_or_else(|e| panic!("{e}"));
        assert!(by_name(s.opponent()).is_ok(), "{}: opponent", p.display());
        let mut ep = Episode::new(&s, 7);
        assert!(
            ep.observe(0).own.len() as u32 == s.initial_units(0),
            "{}",
            p.display()
        );
        for _ in 0..50 {
            ep.step([&[], &[]]);
        }
    }
}

/// Gives no orders: the units do what Brood War's engine does by itself (guard: acquire
/// within the seek range, chase, answer attackers).
struct Unordered;

impl qsrmicro::game::Agent for Unordered {
    fn name(&self) -> String {
        "unordered".into()
    }
    fn act(&mut self, _: &qsrmicro::game::Observation, _: &mut Vec<qsrmicro::game::Command>) {}
}

#[test]
fn dragoons_left_to_the_engine_lose_to_three_hydralisks_and_builtin_scores_kills_in_kiting() {
    // The thesis's built-in AI won none of these fights. (Attack-moving Dragoons win about
    // one in seven here: when the first Hydralisk hits one, BW's call for help gives the
    // other the same target, and if it comes in time the pair focuses while the
    // Hydralisks split.)
    let s = Scenario::load(&maps_dir().join("dragoons_vs_hydralisks.json")).unwrap();
    assert_eq!(s.scoring(), Scoring::WinLoss);
    let mut wins = 0;
    for seed in 0..10 {
        let mut b = by_name("builtin").unwrap();
        let r = run_episode(&s, [&mut Unordered, b.as_mut()], seed);
        assert!(r.winner.is_some() && r.frames > 100, "{r:?}");
        wins += u32::from(r.winner == Some(0));
        assert_eq!(r.score_value, f64::from(u8::from(r.winner == Some(0))));
    }
    assert!(
        wins <= 1,
        "Dragoons without orders should not win 2 Dragoons vs 3 Hydralisks ({wins}/10)"
    );
    let s = Scenario::load(&maps_dir().join("kiting.json")).unwrap();
    let (mut a, mut b) = (by_name("builtin").unwrap(), by_name("builtin").unwrap());
    let r = run_episode(&s, [a.as_mut(), b.as_mut()], 3);
    assert_eq!(r.winner, Some(1), "the Vulture dies: {r:?}");
    assert_eq!(r.score_value, r.score[0].kills as f64);
    assert_eq!(r.score[0].losses, 1);
}

#[test]
fn fall_of_the_empire_releases_groups_and_reinforcements() {
    use qsrmicro::game::{Command, UnitType};
    let s = Scenario::load(&maps_dir().join("fall_of_the_empire.json")).unwrap();
    let (mut a, mut b) = (by_name("builtin").unwrap(), by_name("builtin").unwrap());
    let r = run_episode(&s, [a.as_mut(), b.as_mut()], 1);
    // The first group (9 units) appears on entering corridor 1; builtin kills some.
    assert!(r.score[0].kills >= 5, "{r:?}");
    assert!(r.frames < 40_000, "ends before the guard: {r:?}");

    // The same episode frame by frame: player 0 starts with 4 Dragoons, and clearing a
    // corridor brings a reinforcement Dragoon, a unit id player 0 did not have before.
    let (mut a, mut b) = (by_name("builtin").unwrap(), by_name("builtin").unwrap());
    let mut ep = Episode::new(&s, 1);
    let start: Vec<_> = ep.observe(0).own.iter().map(|u| u.id).collect();
    assert_eq!(start.len(), 4);
    let mut reinforcements = std::collections::BTreeSet::new();
    let mut enemies_seen = 0;
    for p in 0..2u8 {
        let info = qsrmicro::agents::EpisodeInfo {
            map: s.map(),
            player: p,
            seed: qsrmicro::sim::splitmix64(1 ^ (0xA6E7 + p as u64)),
            index: 0,
        };
        [&mut a, &mut b][p as usize].start_episode(&info);
    }
    let (mut c0, mut c1) = (Vec::<Command>::new(), Vec::<Command>::new());
    while ep.result().is_none() {
        let (o0, o1) = (ep.observe(0), ep.observe(1));
        for u in o0.own.iter().filter(|u| !start.contains(&u.id)) {
            assert_eq!(u.unit_type, UnitType::ProtossDragoon, "{u:?}");
            if reinforcements.insert(u.id) && reinforcements.len() == 1 {
                // Only a cleared corridor brings one: the first comes once no enemy is
                // left in corridor 1.
                let c = &s.map().region("corridor1").unwrap().rect;
                assert!(
                    o1.own.iter().all(|e| !c.contains(e.x, e.y)),
                    "frame {}: enemies still in corridor 1",
                    o0.frame
                );
            }
        }
        enemies_seen = enemies_seen.max(o1.own.len());
        c0.clear();
        c1.clear();
        a.act(&o0, &mut c0);
        b.act(&o1, &mut c1);
        ep.step([&c0, &c1]);
    }
    assert_eq!(ep.result().unwrap(), r, "the frame loop is run_episode");
    assert!(enemies_seen > 0, "enemy groups were released");
    assert!(
        !reinforcements.is_empty(),
        "no reinforcement arrived: {r:?}"
    );
    if r.winner == Some(1) {
        // Every Dragoon player 0 ever had was lost: the 4 and the reinforcements.
        assert_eq!(
            r.score[0].losses as usize,
            4 + reinforcements.len(),
            "{r:?}"
        );
    }
}

#[test]
fn same_seed_same_result_different_seeds_differ() {
    for map in ["dragoons_vs_hydralisks.json", "kiting.json"] {
        let s = Scenario::load(&maps_dir().join(map)).unwrap();
        let play = |seed| {
            let (mut a, mut b) = (by_name("builtin").unwrap(), by_name("builtin").unwrap());
            run_episode(&s, [a.as_mut(), b.as_mut()], seed)
        };
        let r1 = play(42);
        assert_eq!(r1, play(42), "{map}: rerun is identical");
        let distinct: std::collections::BTreeSet<_> = (0..8)
            .map(|seed| (play(seed).frames, play(seed).score[1].losses))
            .collect();
        assert!(
            distinct.len() >= 2,
            "{map}: seeds change the episode: {distinct:?}"
        );
    }
    // Unit states are bit-identical frame by frame.
    let s = Scenario::load(&maps_dir().join("dragoons_vs_hydralisks.json")).unwrap();
    let (mut e1, mut e2) = (Episode::new(&s, 9), Episode::new(&s, 9));
    let mut agents = [
        by_name("builtin").unwrap(),
        by_name("builtin").unwrap(),
        by_name("builtin").unwrap(),
        by_name("builtin").unwrap(),
    ];
    while e1.result().is_none() {
        let (o1, o2) = (e1.observe(0), e2.observe(0));
        assert_eq!(o1, o2);
        let mut c = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        agents[0].act(&o1, &mut c[0]);
        agents[1].act(&e1.observe(1), &mut c[1]);
        agents[2].act(&o2, &mut c[2]);
        agents[3].act(&e2.observe(1), &mut c[3]);
        e1.step([&c[0], &c[1]]);
        e2.step([&c[2], &c[3]]);
    }
    assert_eq!(e1.result(), e2.result());
}

#[test]
fn fog_of_war_hides_distant_enemies() {
    let s = Scenario::load(&maps_dir().join("dragoons_vs_hydralisks.json")).unwrap();
    let ep = Episode::new(&s, 1);
    // Dragoons (sight 256) start ~576 px from the Hydralisks; player 1 has full vision.
    assert_eq!(ep.observe(0).enemies.len(), 0);
    assert_eq!(ep.observe(1).enemies.len(), 2);
    assert_eq!(ep.observe(0).own.len(), 2);
}

#[test]
fn maps_check_names_file_and_field_of_errors() {
    let out = qsrmicro(&[
        "maps",
        "check",
        "maps/kiting.json",
        "maps/dragoons_vs_hydralisks.json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("maps/kiting.json: ok") && text.contains("2 vs 3"),
        "{text}"
    );

    let dir = std::env::temp_dir().join(format!("qsrmicro-sim-maps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(maps_dir().join("kiting.json")).unwrap();
    let cases = [
        (
            good.replace("\"Zerg_Zergling\"", "\"Zerg_Queen\""),
            "waves[0].unit_type",
            "Zerg_Queen",
        ),
        (
            good.replace("\"every\": 300", "\"every\": 0"),
            "waves[0].every",
            "at least 1",
        ),
        (
            good.replace("\"spawn_sw\"]", "\"spawn_south\"]"),
            "waves[0].regions[3]",
            "unknown region",
        ),
        (
            good.replace("\"opponent\"", "\"oponent\""),
            "oponent",
            "unknown field",
        ),
    ];
    for (i, (text, field, what)) in cases.iter().enumerate() {
        assert_ne!(text, &good, "case {i} changes the file");
        let f = dir.join(format!("bad{i}.json"));
        std::fs::write(&f, text).unwrap();
        let out = qsrmicro(&["maps", "check", f.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("bad{i}.json")) && err.contains(field) && err.contains(what),
            "case {i}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn play_and_bench_commands() {
    let out = qsrmicro(&[
        "play",
        "--map",
        "maps/dragoons_vs_hydralisks.json",
        "--agent",
        "builtin",
        "--seed",
        "3",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seed"], 3);
    assert!(v["frames"].as_u64().unwrap() > 0);

    let out = qsrmicro(&[
        "bench",
        "--map",
        "maps/dragoons_vs_hydralisks.json",
        "--agent",
        "builtin,builtin",
        "--episodes",
        "6",
        "--seed",
        "5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 1, "exactly one JSON object: {text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["map"], "dragoons_vs_hydralisks");
    assert_eq!(v["episodes"], 6);
    assert_eq!(v["seed"], 5);
    // A wall-clock figure: present and a number, not timed.
    assert!(v["sim_frames_per_second"].is_f64(), "{v}");
    let r = v["results"].as_array().unwrap();
    assert_eq!(r.len(), 2);
    for k in ["agent", "score_mean", "score_sd", "win_rate", "frames_mean"] {
        assert!(!r[0][k].is_null(), "{k}");
    }
    // The same seeded episodes for every agent: identical agents, identical numbers.
    assert_eq!(r[0]["score_mean"], r[1]["score_mean"]);
    assert_eq!(r[0]["frames_mean"], r[1]["frames_mean"]);

    let out = qsrmicro(&[
        "bench",
        "--map",
        "maps/kiting.json",
        "--agent",
        "nobody",
        "--episodes",
        "1",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown agent `nobody`"));
}
