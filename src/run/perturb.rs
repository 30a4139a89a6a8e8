//! DART (Laskey, Lee, Fox, Dragan & Goldberg 2017, "DART: Noise Injection for Robust
//! Imitation Learning"): while a demonstrator is recorded, some of its commands are
//! perturbed before they are played, and the trace keeps the commands it meant. Its
//! episodes then pass through the states a learner that errs a little drifts into, each
//! labelled with what the demonstrator would do there — without asking it anything after
//! the recording, so it works for people as for the scripted expert.
//!
//! The perturbation turns a move: with probability p, a command with a target point
//! (move, attack-move, patrol) has its point turned about the unit's centre by an angle
//! drawn uniformly in ±`max_turn` (the same distance, kept on the map). Attacks, stops
//! and holds are played as given: a perturbed attack would leave the unit on an order the
//! demonstrator did not give, which the labels of its next frames would repeat.

use crate::game::{Command, Observation, splitmix64};
use crate::trace::TraceHeader;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// How much of a demonstration is perturbed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Probability that one command with a target point is turned, 0..=1.
    pub p: f64,
    /// Largest turn of a perturbed point about the unit, degrees (0..=180).
    pub max_turn_deg: f64,
}

impl Noise {
    /// An error naming the option when a value is out of range.
    pub fn check(&self) -> Result<(), String> {
        self.check_named("--noise", "--noise-turn")
    }

    /// An error naming the value out of range as `p_name` (the probability) or
    /// `turn_name` (the turn): the command line's options, or a message's fields.
    pub fn check_named(&self, p_name: &str, turn_name: &str) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.p) {
            return Err(format!(
                "{p_name}: {} is not a probability in 0..=1",
                self.p
            ));
        }
        if !(0.0..=180.0).contains(&self.max_turn_deg) {
            return Err(format!(
                "{turn_name}: {}° is not in 0..=180",
                self.max_turn_deg
            ));
        }
        Ok(())
    }

    /// The trace header's words for it: `dart p=0.2 turn=90`.
    pub fn describe(&self) -> String {
        format!("dart p={} turn={}", self.p, self.max_turn_deg)
    }

    /// Marks `h` as a trace of `labeller`'s commands played with this noise: the labels
    /// are the commands as given, and the header says how the played ones differed.
    pub fn mark_header(&self, h: &mut TraceHeader, labeller: &str) {
        h.set_command_labels(labeller);
        h.perturbation = Some(self.describe());
    }

    /// Its words in a file name: `dart-p0.2-t90` (a trace recorded with it cannot be
    /// appended to one recorded without it, nor with another noise).
    pub fn file_tag(&self) -> String {
        format!("dart-p{}-t{}", self.p, self.max_turn_deg)
    }
}

/// Stream of the perturbation's draws apart from the agents' and the emulator's.
const NOISE_STREAM: u64 = 0xDA27;

/// Perturbs one episode's commands; its draws are seeded by the episode's seed.
#[derive(Clone, Debug)]
pub struct Perturber {
    noise: Noise,
    rng: Pcg64Mcg,
    /// Commands with a target point seen, and those turned.
    pub points: u64,
    pub turned: u64,
}

impl Perturber {
    /// The perturbation of the episode seeded `episode_seed`.
    pub fn new(noise: Noise, episode_seed: u64) -> Self {
        Perturber {
            noise,
            rng: Pcg64Mcg::seed_from_u64(splitmix64(episode_seed ^ NOISE_STREAM)),
            points: 0,
            turned: 0,
        }
    }

    /// Turns the target point of each point command with probability p (one draw per
    /// such command, in order; the angle drawn only when it turns).
    pub fn apply(&mut self, obs: &Observation, cmds: &mut [Command]) {
        // The last pixel column and row (0 on a map without size: a trace frame's
        // observation whose map is in the trace's header).
        let (w, h) = (
            (obs.map.width as f64 - 1.0).max(0.0),
            (obs.map.height as f64 - 1.0).max(0.0),
        );
        for c in cmds.iter_mut() {
            let Some(to) = c.point() else { continue };
            let Some(me) = obs.own_unit(c.unit()) else {
                continue;
            };
            self.points += 1;
            if self.noise.p <= 0.0 || !self.rng.random_bool(self.noise.p) {
                continue;
            }
            let max = self.noise.max_turn_deg.to_radians();
            let a = self.rng.random_range(-max..=max);
            let (dx, dy) = ((to.x - me.x) as f64, (to.y - me.y) as f64);
            let (s, k) = a.sin_cos();
            let nx = (me.x as f64 + dx * k - dy * s).round().clamp(0.0, w) as i32;
            let ny = (me.y as f64 + dx * s + dy * k).round().clamp(0.0, h) as i32;
            self.turned += 1;
            match c {
                Command::Move { x, y, .. }
                | Command::AttackMove { x, y, .. }
                | Command::Patrol { x, y, .. } => {
                    *x = nx;
                    *y = ny;
                }
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, UnitState, UnitType};
    use std::sync::Arc;

    fn obs() -> Observation {
        let mut u = UnitState::new(7, UnitType::ProtossDragoon, 0, 500, 400);
        u.hp = 100;
        Observation {
            frame: 0,
            player: 0,
            map: Arc::new(MapInfo::open("t", 1024, 1024)),
            own: vec![u],
            enemies: Vec::new(),
            score: Default::default(),
        }
    }

    fn moves() -> Vec<Command> {
        (0..200)
            .map(|i| Command::Move {
                unit: 7,
                x: 600,
                y: 400 + i % 3,
            })
            .collect()
    }

    #[test]
    fn turns_about_the_share_asked_keeps_distance_and_repeats_under_a_seed() {
        let noise = Noise {
            p: 0.3,
            max_turn_deg: 90.0,
        };
        let o = obs();
        let mut a = moves();
        let mut p = Perturber::new(noise, 11);
        p.apply(&o, &mut a);
        let mut b = moves();
        Perturber::new(noise, 11).apply(&o, &mut b);
        assert_eq!(
            a, b,
            "the same seed perturbs the same commands the same way"
        );
        let mut c = moves();
        Perturber::new(noise, 12).apply(&o, &mut c);
        assert_ne!(a, c, "another episode seed draws other perturbations");
        let changed = a.iter().zip(moves()).filter(|(x, y)| **x != *y).count();
        assert_eq!(changed as u64, p.turned);
        assert_eq!(p.points, 200);
        assert!(
            (40..=80).contains(&changed),
            "{changed} of 200 turned at p = 0.3"
        );
        for (x, y) in a.iter().zip(moves()) {
            let (q, r) = (x.point().unwrap(), y.point().unwrap());
            let d = |p: crate::game::Position| {
                (((p.x - 500).pow(2) + (p.y - 400).pow(2)) as f64).sqrt()
            };
            assert!((d(q) - d(r)).abs() < 1.5, "a turn keeps the distance");
            // Within ±90° of east: never west of the unit.
            assert!(q.x >= 499, "{q:?} turned more than 90°");
        }
    }

    #[test]
    fn attacks_and_no_noise_are_played_as_given() {
        let o = obs();
        let mut a = vec![Command::Attack { unit: 7, target: 3 }; 50];
        Perturber::new(
            Noise {
                p: 1.0,
                max_turn_deg: 180.0,
            },
            5,
        )
        .apply(&o, &mut a);
        assert!(
            a.iter()
                .all(|c| *c == Command::Attack { unit: 7, target: 3 })
        );
        let mut m = moves();
        Perturber::new(
            Noise {
                p: 0.0,
                max_turn_deg: 90.0,
            },
            5,
        )
        .apply(&o, &mut m);
        assert_eq!(m, moves());
    }

    #[test]
    fn out_of_range_options_are_named() {
        let e = Noise {
            p: 1.5,
            max_turn_deg: 90.0,
        }
        .check()
        .unwrap_err();
        assert!(e.contains("--noise"), "{e}");
        let e = Noise {
            p: 0.5,
            max_turn_deg: 200.0,
        }
        .check()
        .unwrap_err();
        assert!(e.contains("--noise-turn"), "{e}");
    }
}
