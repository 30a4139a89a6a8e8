//! A Rust agent, benchmarked next to the shipped ones on the same seeded episodes.
//!
//! `cargo run --release --example my_agent -- [MAP] [EPISODES]`
//! (default: maps/dragoons_vs_hydralisks.json, 100 episodes, seed 1001).

use qsrmicro::bench::{BenchOptions, BenchReport, format_report, run_bench, run_with};
use qsrmicro::game::{Agent, Command, Observation, UnitState};
use qsrmicro::sim::Scenario;
use std::{path::Path, sync::atomic::AtomicBool};

/// Hit and run: a unit whose weapon is ready attacks the visible enemy with the fewest hit
/// points + shields; while its weapon cools down it steps 64 px away from the nearest
/// enemy; with no enemy in sight it attack-moves to its goal region `p<player>_goal`.
pub struct HitAndRun;

impl Agent for HitAndRun {
    fn name(&self) -> String {
        "hit-and-run".into()
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let weakest = obs.enemies.iter().min_by_key(|e| (e.health(), e.id));
        let goal = obs
            .map
            .region(&format!("p{}_goal", obs.player))
            .map(|r| r.rect.centre());
        // `attacking`: inside the attack animation, where a new order cancels the shot.
        for u in obs.own.iter().filter(|u| !u.attacking) {
            let d2 = |e: &&UnitState| (e.x - u.x).pow(2) + (e.y - u.y).pow(2);
            let nearest = obs.enemies.iter().min_by_key(d2);
            match (weakest, nearest, goal) {
                (Some(t), _, _) if u.weapon_ready() && u.order_target != Some(t.id) => {
                    out.push(Command::Attack {
                        unit: u.id,
                        target: t.id,
                    })
                }
                (Some(_), Some(e), _) if !u.weapon_ready() => {
                    let (dx, dy) = ((u.x - e.x) as f64, (u.y - e.y) as f64);
                    let k = 64.0 / dx.hypot(dy).max(1.0);
                    let x = (u.x + (dx * k) as i32).clamp(0, obs.map.width as i32 - 1);
                    let y = (u.y + (dy * k) as i32).clamp(0, obs.map.height as i32 - 1);
                    out.push(Command::Move { unit: u.id, x, y })
                }
                (None, _, Some((x, y))) if u.order_position.is_none() => {
                    out.push(Command::AttackMove { unit: u.id, x, y })
                }
                _ => {}
            }
        }
    }
}

/// Benchmarks `builtin`, `expert` and [`HitAndRun`] on `episodes` episodes of `map`.
pub fn run(map: &str, episodes: u32) -> anyhow::Result<BenchReport> {
    let scenario = Scenario::load(Path::new(map))?;
    let opts = BenchOptions {
        episodes,
        seed: 1001,
        progress: false,
        parallel: true,
        clock: qsrmicro::agents::timed::DecisionClock::Wall,
    };
    // The shipped agents go by their specs (as `qsrmicro bench --agents` takes them).
    let specs = ["builtin".to_string(), "expert".to_string()];
    let stop = AtomicBool::new(false);
    let mut report = run_bench(&scenario, &specs, &opts, &stop)?;
    // Ours plays the same seeded episodes: a fresh agent per episode from the closure.
    let (ours, _episodes) = run_with(&scenario, &|| Some(Box::new(HitAndRun)), &opts, &stop)?;
    report.results.push(ours);
    Ok(report)
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let map = args
        .next()
        .unwrap_or("maps/dragoons_vs_hydralisks.json".into());
    let episodes = args.next().map(|n| n.parse()).transpose()?.unwrap_or(100);
    print!("{}", format_report(&run(&map, episodes)?));
    Ok(())
}
