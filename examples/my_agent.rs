//! A Rust agent, benchmarked next to the shipped ones on the same seeded episodes.
//!
//! `cargo run --release --example my_agent -- [MAP] [EPISODES]`
//! (default: maps/dragoons_vs_hydralisks.json, 100 episodes, seed 1001).

use qsrmicro::agents::timed::{DecisionTimes, Timed};
use qsrmicro::agents::{Agent, by_name};
use qsrmicro::bench::{BenchOptions, BenchReport, format_report, run_bench, summarize};
use qsrmicro::game::{Command, Observation, UnitState};
use qsrmicro::sim::{Scenario, episode_seed, run_episode};
use std::{path::Path, sync::atomic::AtomicBool, time::Instant};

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
    };
    // The shipped agents go by their specs (as `qsrmicro bench --agents` takes them).
    let specs = ["builtin".to_string(), "expert".to_string()];
    let mut report = run_bench(&scenario, &specs, &opts, &AtomicBool::new(false))?;
    // Ours plays the same episodes: episode i is seeded `episode_seed(seed, i)`.
    let (started, mut results, mut times) = (Instant::now(), Vec::new(), Vec::new());
    for i in 0..episodes {
        let mut me = Timed::new(Box::new(HitAndRun)); // Timed: decision time per frame
        let mut opponent = by_name(scenario.opponent())?;
        let seed = episode_seed(opts.seed, i as u64);
        results.push(run_episode(&scenario, [&mut me, opponent.as_mut()], seed));
        times.extend(me.take_times());
    }
    let secs = started.elapsed().as_secs_f64();
    let dt = DecisionTimes::from_ns(&mut times);
    report
        .results
        .push(summarize(HitAndRun.name(), &results, secs, dt));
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
