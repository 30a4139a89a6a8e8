//! The learned agent: a fixed hand-made policy plays whole episodes through the move
//! sampler and the target matcher, deterministically; bench JSON carries decision times.

use qsrmicro::agents::by_name;
use qsrmicro::agents::learned::{Learned, Policy};
use qsrmicro::learn::lbo::features::star_sector;
use qsrmicro::learn::lbo::{ActionKind, ActionQsr, ActionSpec, UnitHistory};
use qsrmicro::qsr::action_label::ring_of;
use qsrmicro::run::run_episode;
use qsrmicro::sim::{Scenario, episode_seed};
use std::path::Path;

#[path = "common/cli.rs"]
mod cli;

/// Kiting by hand, in action QSRs: shoot the nearest enemy when the weapon is ready,
/// otherwise move to the point opposite it, ring 1.
struct HandKiter {
    spec: ActionSpec,
}

impl Policy for HandKiter {
    fn actions(&self) -> &ActionSpec {
        &self.spec
    }
    fn predict(&mut self, h: &UnitHistory) -> (ActionQsr, f32) {
        let v = h.get(0);
        let e = v.enemies[0];
        if !e.present {
            return (ActionQsr::IDLE, 1.0);
        }
        let s = &self.spec;
        if v.cooldown == 0 {
            let a = ActionQsr {
                kind: ActionKind::Attack,
                sector: star_sector(s.sectors, e.dx, e.dy),
                ring: ring_of(s.attack_ring_width, s.attack_rings, e.dist),
                detail: 0,
            };
            return (a, 1.0);
        }
        let away = ActionQsr {
            kind: ActionKind::Move,
            sector: star_sector(s.sectors, -e.dx, -e.dy),
            ring: 1,
            detail: 0,
        };
        (away, 1.0)
    }
}

/// A shipped model these tests play; missing, it is a failure, not a skip.
fn shipped_model() -> std::path::PathBuf {
    let m = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/kiting.json.gz");
    assert!(m.is_file(), "shipped model {} is missing", m.display());
    m
}

fn map(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("maps")
        .join(name)
}

#[test]
fn a_hand_made_policy_plays_deterministically() {
    let s = Scenario::load(&map("kiting.json")).unwrap();
    let play = |seed| {
        let mut a = Learned::new(
            "learned:hand",
            HandKiter {
                spec: ActionSpec::default(),
            },
        );
        let mut b = by_name(s.opponent()).unwrap();
        let r = run_episode(&s, [&mut a, b.as_mut()], seed);
        (r, a.stats())
    };
    let (r1, st1) = play(11);
    let (r2, st2) = play(11);
    assert_eq!(r1, r2, "same seed, same episode");
    assert_eq!(st1, st2);
    // The policy's actions were realised as commands: shots and retreats.
    assert!(st1.attacks > 0 && st1.moves > 0, "{st1:?}");
    assert!(st1.sampler.exact > 0, "{st1:?}");
    assert!(r1.score[0].kills > 0, "{r1:?}");
}

#[test]
fn a_bad_model_file_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("qsrmicro-deploy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"format\": \"something else\"}").unwrap();
    let spec = format!("learned:{}", bad.display());
    let e = by_name(&spec)
        .err()
        .expect("a bad model is refused")
        .to_string();
    assert!(
        e.contains("bad.json") && e.contains("not a qsrmicro model"),
        "{e}"
    );
    let e = by_name("learned:/no/such/model.json")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("/no/such/model.json"), "{e}");
    let e = by_name("learned:").err().unwrap().to_string();
    assert!(e.contains("learned:PATH"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_json_has_decision_times_and_the_fraction_of_the_expert() {
    let model = shipped_model();
    let agents = format!(
        "expert,random,handover:cooling:random,learned:{}",
        model.display()
    );
    let out = cli::succeed(
        std::process::Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
            .args(["bench", "--map"])
            .arg(map("kiting.json"))
            .args([
                "--agents",
                &agents,
                "--episodes",
                "2",
                "--seed",
                "5",
                "--json",
            ]),
    );
    let v = cli::json(&out);
    for key in [
        "map",
        "episodes",
        "seed",
        "sim_frames_per_second",
        "results",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    let results = v["results"].as_array().unwrap();
    for r in results {
        for key in ["agent", "score_mean", "score_sd", "win_rate", "frames_mean"] {
            assert!(r.get(key).is_some(), "missing {key}: {r}");
        }
        // Wall-clock figures: present and numbers, not timed.
        for key in ["decision_us_p50", "decision_us_p99"] {
            assert!(r[key].is_f64(), "missing {key}: {r}");
        }
    }
    // The expert's row is the expert's play: its mean kills over the same seeded episodes
    // (bench's episode i plays `episode_seed(5, i)`) played here through the library.
    let s = Scenario::load(&map("kiting.json")).unwrap();
    let expert_kills: f64 = (0..2)
        .map(|i| {
            let (mut a, mut b) = (by_name("expert").unwrap(), by_name(s.opponent()).unwrap());
            run_episode(&s, [a.as_mut(), b.as_mut()], episode_seed(5, i)).score_value
        })
        .sum::<f64>()
        / 2.0;
    assert_eq!(results[0]["agent"], "expert");
    assert_eq!(results[0]["score_mean"].as_f64(), Some(expert_kills), "{v}");
    assert!(expert_kills > 0.0);
    // The random floor has no fraction; the expert-in-a-phase ablation and the learned
    // agent have theirs: their mean kills over the expert's (kiting scores kills).
    assert!(results[1]["fraction_of_expert"].is_null(), "{v}");
    for r in &results[2..] {
        let want = r["score_mean"].as_f64().unwrap() / expert_kills;
        let got = r["fraction_of_expert"].as_f64().unwrap();
        assert!(
            (got - want).abs() < 1e-12,
            "{}: {got} != {want}",
            r["agent"]
        );
    }
    assert!(
        results[3]["agent"]
            .as_str()
            .unwrap()
            .starts_with("learned:"),
        "{v}"
    );
    // --agent still works as an alias.
    let out = cli::succeed(
        std::process::Command::new(env!("CARGO_BIN_EXE_qsrmicro"))
            .args(["bench", "--map"])
            .arg(map("kiting.json"))
            .args(["--agent", "builtin", "--episodes", "1", "--json"]),
    );
    let v = cli::json(&out);
    assert_eq!(v["episodes"], 1, "{v}");
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 1, "{v}");
    assert_eq!(results[0]["agent"], "builtin", "{v}");
}

/// A model file is read once while agents hold it (benchmarks make a fresh agent per
/// episode) and freed when none does (a study plays dozens of DAgger iterates in turn;
/// each Fall of the Empire model takes a few hundred MB).
#[test]
fn a_model_stays_loaded_while_an_agent_holds_it_and_is_freed_after() {
    use qsrmicro::agents::learned::load_model;
    use std::sync::Arc;
    let shipped = shipped_model();
    // A private copy: no other test holds this file's model.
    let dir = std::env::temp_dir().join(format!("qsrmicro-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("kiting.json.gz");
    std::fs::copy(&shipped, &path).unwrap();

    let a = load_model(&path).unwrap();
    let b = load_model(&path).unwrap();
    assert!(Arc::ptr_eq(&a, &b), "read once while held");
    let freed = Arc::downgrade(&a);
    drop((a, b));
    assert!(freed.upgrade().is_none(), "held by nobody: freed");

    // Agents hold their model: the learned agent, the oracle with that model's actions,
    // and a handover agent around a learned one.
    for spec in [
        format!("learned:{}", path.display()),
        format!("oracle:{}", path.display()),
        format!("handover:cooling:learned:{}", path.display()),
    ] {
        let agent = by_name(&spec).unwrap();
        let held = Arc::downgrade(&load_model(&path).unwrap());
        assert!(
            held.upgrade().is_some(),
            "{spec}: the agent holds its model"
        );
        drop(agent);
        assert!(held.upgrade().is_none(), "{spec}: freed with the agent");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A bot is ready before frame 0: the walking routes its views read (the goal heading and
/// turn, ~0.1 s to compute per unit size on a corridor map) are computed when the episode
/// starts, not by the first decision.
#[test]
fn the_goal_routes_are_ready_before_the_first_frame() {
    for name in ["kiting.json", "fall_of_the_empire.json"] {
        let s = Scenario::load(&map(name)).unwrap();
        let types = s.unit_types();
        assert!(!types.is_empty(), "{name}: no unit types");
        assert!(
            types.iter().all(|&t| !s.map().goal_routes_ready(t)),
            "{name}: routes computed at load"
        );
        let _game = qsrmicro::run::Game::new(&s, 1);
        for t in types {
            assert!(
                s.map().goal_routes_ready(t),
                "{name}: no routes for {t:?} at frame 0"
            );
        }
    }
}
