//! A toy kiting world for tests of the learning pipeline — **not the emulator** (`sim::`):
//! one Vulture, a few Zerglings running straight at it, no terrain, no collision, no
//! acceleration. Its expert attacks when its weapon is ready and the nearest enemy is in
//! range, runs away from an enemy that comes close, and otherwise stands. The traces it
//! writes have the real format, so every stage after recording can be tested on them.

use crate::game::{
    Command, MapInfo, Observation, Order, Position, Score, UnitState, UnitType, box_distance,
};
use crate::trace::{EpisodeEnd, EpisodeTrace, FrameRecord, TraceHeader, TraceSource, TraceWriter};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::path::Path;
use std::sync::Arc;

/// Map size of the toy world, pixels.
pub const SIZE: i32 = 640;

fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
    UnitState::new(id, t, player, x, y)
}

/// The toy expert's decision for the Vulture.
fn expert(obs: &Observation, out: &mut Vec<Command>) {
    let Some(me) = obs.own.first() else { return };
    let nearest = obs
        .enemies
        .iter()
        .filter(|e| e.hp > 0)
        .min_by_key(|e| (box_distance(&me.bbox(), &e.bbox()), e.id));
    let Some(e) = nearest else {
        if me.order != Order::Idle {
            out.push(Command::Stop { unit: me.id });
        }
        return;
    };
    let d = box_distance(&me.bbox(), &e.bbox());
    if me.cooldown == 0 && d <= 160 {
        if me.order_target != Some(e.id) || me.order != Order::AttackUnit {
            out.push(Command::Attack {
                unit: me.id,
                target: e.id,
            });
        }
    } else if d < 100 {
        let (dx, dy) = ((me.x - e.x) as f64, (me.y - e.y) as f64);
        let len = dx.hypot(dy).max(1.0);
        let x = (me.x as f64 + 150.0 * dx / len).clamp(16.0, (SIZE - 16) as f64) as i32;
        let y = (me.y as f64 + 150.0 * dy / len).clamp(16.0, (SIZE - 16) as f64) as i32;
        out.push(Command::Move { unit: me.id, x, y });
    } else if me.order != Order::Idle {
        out.push(Command::Stop { unit: me.id });
    }
}

fn step_towards(u: &mut UnitState, tx: i32, ty: i32, speed: f64) {
    let (dx, dy) = ((tx - u.x) as f64, (ty - u.y) as f64);
    let len = dx.hypot(dy);
    if len < 1.0 {
        u.vx = 0.0;
        u.vy = 0.0;
        return;
    }
    let s = speed.min(len);
    u.vx = s * dx / len;
    u.vy = s * dy / len;
    u.x = (u.x as f64 + u.vx).round() as i32;
    u.y = (u.y as f64 + u.vy).round() as i32;
}

/// One toy episode of at most `max_frames` frames from `seed`.
pub fn episode(seed: u64, episode: u32, max_frames: u32) -> EpisodeTrace {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let map = Arc::new(map());
    let mut me = unit(1, UnitType::TerranVulture, 0, SIZE / 2, SIZE / 2);
    let mut zs: Vec<UnitState> = (0..3)
        .map(|i| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let r = rng.random_range(200.0..300.0);
            unit(
                10 + i,
                UnitType::ZergZergling,
                1,
                (SIZE as f64 / 2.0 + r * a.cos()) as i32,
                (SIZE as f64 / 2.0 + r * a.sin()) as i32,
            )
        })
        .collect();
    let mut frames = Vec::new();
    let mut cmds = Vec::new();
    let mut score = Score::default();
    for frame in 0..max_frames {
        let obs = Observation {
            frame,
            player: 0,
            map: map.clone(),
            own: vec![me.clone()],
            enemies: zs.iter().filter(|z| z.hp > 0).cloned().collect(),
            score,
        };
        cmds.clear();
        expert(&obs, &mut cmds);
        frames.push(FrameRecord {
            episode,
            obs,
            commands: cmds.clone(),
        });
        for c in &cmds {
            match *c {
                Command::Move { x, y, .. } => {
                    me.order = Order::Move;
                    me.order_position = Some(Position::new(x, y));
                    me.order_target = None;
                }
                Command::Attack { target, .. } => {
                    me.order = Order::AttackUnit;
                    me.order_target = Some(target);
                    me.order_position = None;
                }
                _ => {
                    me.order = Order::Idle;
                    me.order_target = None;
                    me.order_position = None;
                }
            }
        }
        // The world moves.
        me.cooldown = (me.cooldown - 1).max(0);
        match me.order {
            Order::Move => {
                let p = me.order_position.unwrap_or_default();
                step_towards(&mut me, p.x, p.y, 6.4);
                if (me.x - p.x).abs() + (me.y - p.y).abs() <= 2 {
                    me.order = Order::Idle;
                    me.order_position = None;
                }
            }
            Order::AttackUnit => {
                me.vx = 0.0;
                me.vy = 0.0;
                let t = me.order_target;
                if let Some(z) = zs.iter_mut().find(|z| Some(z.id) == t && z.hp > 0) {
                    if me.cooldown == 0 && box_distance(&me.bbox(), &z.bbox()) <= 160 {
                        z.hp -= 20;
                        me.cooldown = 30;
                        if z.hp <= 0 {
                            score.kills += 1;
                            me.order = Order::Idle;
                            me.order_target = None;
                        }
                    }
                } else {
                    me.order = Order::Idle;
                    me.order_target = None;
                }
            }
            _ => {
                me.vx = 0.0;
                me.vy = 0.0;
            }
        }
        for z in zs.iter_mut().filter(|z| z.hp > 0) {
            step_towards(z, me.x, me.y, 5.0);
            z.cooldown = (z.cooldown - 1).max(0);
            if box_distance(&me.bbox(), &z.bbox()) <= 2 && z.cooldown == 0 {
                me.hp -= 5;
                z.cooldown = 8;
            }
        }
        if me.hp <= 0 || zs.iter().all(|z| z.hp <= 0) {
            break;
        }
    }
    let n = frames.len() as u32;
    EpisodeTrace {
        episode,
        seed,
        frames,
        end: EpisodeEnd {
            episode,
            seed,
            frames: n,
            score: vec![score, Score::default()],
            winner: None,
            score_value: score.kills as f64,
            disconnected: false,
        },
    }
}

/// The toy world's open map.
pub fn map() -> MapInfo {
    MapInfo::open("toy_kiting", SIZE as u32, SIZE as u32)
}

/// Writes `episodes` toy episodes (seeds `seed`, `seed + 1`, …) to a trace file.
pub fn write_trace(
    path: &Path,
    episodes: u32,
    seed: u64,
    max_frames: u32,
) -> Result<(), crate::trace::TraceError> {
    let header = TraceHeader::new(map(), "toy_expert", 0, seed, TraceSource::Emulator);
    let mut w = TraceWriter::create(path, &header)?;
    for e in 0..episodes {
        let ep = episode(seed + e as u64, e, max_frames);
        w.write_episode(ep.seed, &ep.frames, &ep.end)?;
    }
    Ok(())
}
