//! The agents on the benchmark maps, through the emulator: the expert clearly beats the
//! built-in behaviour where scores are kills, and wins 2 Dragoons vs 3 Hydralisks. (The full calibration numbers come from `qsrmicro bench`; see
//! maps/README.md.) `trace_episode` (ignored) prints one episode frame by frame for
//! tuning: `QSR_MAP=maps/kiting.json QSR_SEED=1 cargo test --release --test
//! agents_calibration trace -- --ignored --nocapture`.

use qsrmicro::agents::{Agent, EpisodeInfo, by_name};
use qsrmicro::game::{Command, Observation};
use qsrmicro::run::run_episode;
use qsrmicro::sim::{Scenario, episode_seed};
use std::path::Path;

fn scenario(name: &str) -> Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("maps")
        .join(name);
    Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Mean score of `agent` over `n` episodes of `map` (episode seeds as `bench --seed 0`).
fn mean_score(map: &Scenario, agent: &str, n: u64) -> f64 {
    let mut total = 0.0;
    for i in 0..n {
        let mut a = by_name(agent).unwrap();
        let mut b = by_name(map.opponent()).unwrap();
        let r = run_episode(map, [a.as_mut(), b.as_mut()], episode_seed(0, i));
        total += r.score_value;
    }
    total / n as f64
}

#[test]
fn expert_beats_builtin_at_kiting() {
    let map = scenario("kiting.json");
    let expert = mean_score(&map, "expert", 3);
    let builtin = mean_score(&map, "builtin", 3);
    // 100 episodes give 58.7 against 2.4 (maps/README.md); 3 episodes leave room for noise.
    assert!(expert >= 12.0, "expert {expert}");
    // The calibration: the builtin under a quarter of the expert.
    assert!(
        expert >= 4.0 * builtin.max(1.0),
        "expert {expert} builtin {builtin}"
    );
}

#[test]
fn expert_beats_builtin_through_the_corridors() {
    let map = scenario("fall_of_the_empire.json");
    let expert = mean_score(&map, "expert", 3);
    let builtin = mean_score(&map, "builtin", 3);
    // 100 episodes give 25.0 against 9.5 (maps/README.md).
    assert!(expert > builtin + 6.0, "expert {expert} builtin {builtin}");
}

#[test]
fn expert_wins_two_dragoons_vs_three_hydralisks() {
    // (Attack-moving wins about one in seven, when BW's call for help brings both
    // Dragoons onto one Hydralisk in time: see tests/sim_maps.rs for the Dragoons left
    // to the engine, which lose.)
    let map = scenario("dragoons_vs_hydralisks.json");
    let expert = mean_score(&map, "expert", 6);
    assert!(expert >= 5.0 / 6.0, "expert win rate {expert}");
}

/// Prints what player 0 sees and commands every frame.
struct Tracer(Box<dyn Agent>);

impl Agent for Tracer {
    fn name(&self) -> String {
        self.0.name()
    }
    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.0.start_episode(info)
    }
    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.0.act(obs, out);
        let own: Vec<String> = obs
            .own
            .iter()
            .map(|u| {
                format!(
                    "#{} ({},{}) v({:.1},{:.1}) a{:.2} hp{}+{} cd{} {:?}{}{:?}",
                    u.id,
                    u.x,
                    u.y,
                    u.vx,
                    u.vy,
                    u.angle,
                    u.hp,
                    u.shields,
                    u.cooldown,
                    u.order,
                    if u.attacking { "*" } else { "" },
                    u.order_target
                )
            })
            .collect();
        let enemies: Vec<String> = obs
            .enemies
            .iter()
            .map(|e| {
                format!(
                    "#{}({},{}) hp{} ->{:?}",
                    e.id,
                    e.x,
                    e.y,
                    e.health(),
                    e.order_target
                )
            })
            .collect();
        println!(
            "f{} k{} | {} | {} | {:?}",
            obs.frame,
            obs.score.kills,
            own.join(" "),
            enemies.join(" "),
            out
        );
    }
}

#[test]
#[ignore = "debug tool: prints one episode chosen by QSR_MAP, QSR_SEED and QSR_AGENT"]
fn trace_episode() {
    let map = std::env::var("QSR_MAP").unwrap_or_else(|_| "maps/kiting.json".into());
    let seed: u64 = std::env::var("QSR_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let agent = std::env::var("QSR_AGENT").unwrap_or_else(|_| "expert".into());
    let s = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(map)).unwrap();
    let mut a = Tracer(by_name(&agent).unwrap());
    let mut b = by_name(s.opponent()).unwrap();
    let r = run_episode(&s, [&mut a, b.as_mut()], episode_seed(0, seed));
    println!("{r:?}");
}
