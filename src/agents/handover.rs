//! The `handover` agent, an ablation for finding where a learned agent loses its score.
//! The expert commands our units in one phase of play, and another agent (usually a
//! learned model) commands them in every other phase. Both run every frame on the whole
//! observation, so each keeps its memory and its unit histories.
//!
//! The score with the expert in phase P, minus the other agent's own score, is what the
//! other agent loses in P. On The Fall of the Empire the plain QSR model scores 14.13
//! kills. With the expert in `cooling` it scores 24.23, against the expert's own 24.47.
//! With the expert in `ready` it scores 16.57. So the plain model loses its kills in how it
//! moves between shots, not in when it fires (docs/experiments/the-fall-of-the-empire.md,
//! "Where the kills are lost").
//! `targets` splits `ready` once more: the enemy-frame DAgger model scored 18.37 alone and
//! 26.77 with only its targets chosen by the expert, so its loss there was at whom it
//! fired, not when (docs/experiments/target-matcher.md).
//!
//! Spec: `handover:PHASE:SPEC`, for example
//! `handover:cooling:learned:models/fall_of_the_empire.json.gz`. SPEC is any agent spec;
//! PHASE is one of [`Phase::NAMES`].

use super::expert::{Expert, Priority, preferred_target};
use super::{Agent, EpisodeInfo};
use crate::game::{Command, Observation, Order, UnitId, UnitState};
use std::str::FromStr;

/// When the expert commands a unit; every phase is decided per unit and frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// An enemy is in sight.
    Fight,
    /// No enemy is in sight: the walk between fights.
    Calm,
    /// In a fight, with the unit's weapon ready: when and what it fires at.
    Ready,
    /// In a fight, with the unit's weapon cooling down: how it moves between shots.
    Cooling,
    /// In a fight, with the unit's weapon ready, the other agent still decides whether to
    /// fire or move; only whom it fires at is the expert's ([`preferred_target`]). It
    /// splits `ready` into when (the other agent's) and what (the expert's).
    Targets,
}

impl Phase {
    /// The phases' names in agent specs.
    pub const NAMES: [&'static str; 5] = ["fight", "calm", "ready", "cooling", "targets"];

    /// Whether unit `u` of observation `obs` is in this phase.
    pub fn holds(self, u: &UnitState, obs: &Observation) -> bool {
        let fight = !obs.enemies.is_empty();
        match self {
            Phase::Fight => fight,
            Phase::Calm => !fight,
            Phase::Ready | Phase::Targets => fight && u.cooldown <= 0,
            Phase::Cooling => fight && u.cooldown > 0,
        }
    }
}

impl FromStr for Phase {
    type Err = String;

    fn from_str(s: &str) -> Result<Phase, String> {
        Ok(match s {
            "fight" => Phase::Fight,
            "calm" => Phase::Calm,
            "ready" => Phase::Ready,
            "cooling" => Phase::Cooling,
            "targets" => Phase::Targets,
            _ => {
                return Err(format!(
                    "phase `{s}`: expected one of {}",
                    Phase::NAMES.join(", ")
                ));
            }
        })
    }
}

/// The expert in one phase, another agent in the rest.
pub struct Handover {
    name: String,
    phase: Phase,
    expert: Expert,
    other: Box<dyn Agent>,
    expert_out: Vec<Command>,
    other_out: Vec<Command>,
    /// Scratch space of the expert's targeting (`targets`).
    pending: Vec<(UnitId, i32)>,
    in_range: Vec<(Priority, (UnitId, i32, i32))>,
    /// Unit decisions the expert made, and all unit decisions (living own units × frames).
    expert_decisions: u64,
    decisions: u64,
}

impl Handover {
    pub fn new(name: impl Into<String>, phase: Phase, other: Box<dyn Agent>) -> Self {
        Handover {
            name: name.into(),
            phase,
            expert: Expert::new(),
            other,
            expert_out: Vec::with_capacity(16),
            other_out: Vec::with_capacity(16),
            pending: Vec::new(),
            in_range: Vec::new(),
            expert_decisions: 0,
            decisions: 0,
        }
    }

    /// `targets`: the other agent's commands for `u`, with every attack (a new one, or an
    /// attack order it keeps) turned onto the expert's preferred target. A unit inside its
    /// attack animation is never retargeted (that would cancel the shot).
    fn retarget(&mut self, u: &UnitState, obs: &Observation, out: &mut Vec<Command>) {
        let pick = preferred_target(u, obs, &mut self.pending, &mut self.in_range);
        let mut commanded = false;
        for c in self.other_out.iter().filter(|c| c.unit() == u.id) {
            commanded = true;
            match (*c, pick) {
                (Command::Attack { target, .. }, Some(t)) => {
                    self.expert_decisions += (target != t) as u64;
                    out.push(Command::Attack {
                        unit: u.id,
                        target: t,
                    });
                }
                _ => out.push(*c),
            }
        }
        if !commanded
            && u.order == Order::AttackUnit
            && let Some(t) = pick
            && u.order_target != Some(t)
        {
            self.expert_decisions += 1;
            out.push(Command::Attack {
                unit: u.id,
                target: t,
            });
        }
    }
}

impl Agent for Handover {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.expert.start_episode(info);
        self.other.start_episode(info);
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        self.expert_out.clear();
        self.other_out.clear();
        self.expert.act(obs, &mut self.expert_out);
        self.other.act(obs, &mut self.other_out);
        for u in obs.own.iter().filter(|u| u.hp > 0) {
            self.decisions += 1;
            let by_expert = self.phase.holds(u, obs);
            if self.phase == Phase::Targets {
                if by_expert && !u.attacking {
                    self.retarget(u, obs, out);
                } else {
                    out.extend(self.other_out.iter().filter(|c| c.unit() == u.id));
                }
                continue;
            }
            self.expert_decisions += by_expert as u64;
            let from = if by_expert {
                &self.expert_out
            } else {
                &self.other_out
            };
            out.extend(from.iter().filter(|c| c.unit() == u.id));
        }
    }

    /// The other agent's counters, plus how many unit decisions the expert made (for
    /// `targets`: how many attacks it turned onto another target).
    fn counters(&self) -> Vec<(&'static str, u64)> {
        let mut c = self.other.counters();
        c.push(("handover_expert_decisions", self.expert_decisions));
        c.push(("handover_decisions", self.decisions));
        c
    }
}

/// Makes the agent of spec `handover:PHASE:SPEC` (`rest` is what follows `handover:`).
pub fn from_spec(spec: &str, rest: &str) -> Result<Handover, String> {
    let Some((phase, other)) = rest.split_once(':') else {
        return Err(format!(
            "expected handover:PHASE:AGENT (PHASE one of {})",
            Phase::NAMES.join(", ")
        ));
    };
    let phase: Phase = phase.parse()?;
    let other = super::by_name(other).map_err(|e| e.to_string())?;
    Ok(Handover::new(spec, phase, other))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::expert::test_util::unit;
    use crate::game::{MapInfo, UnitType};
    use std::sync::Arc;

    /// Proposes a stop for every own unit, every frame: easy to tell from the expert.
    struct Stopper;
    impl Agent for Stopper {
        fn name(&self) -> String {
            "stopper".into()
        }
        fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
            out.extend(obs.own.iter().map(|u| Command::Stop { unit: u.id }));
        }
    }

    fn obs(enemies: bool) -> Observation {
        let mut cooling = unit(2, UnitType::ProtossDragoon, 0, 260, 300);
        cooling.cooldown = 20;
        Observation {
            frame: 0,
            player: 0,
            map: Arc::new(MapInfo::open("test", 640, 640)),
            own: vec![unit(1, UnitType::ProtossDragoon, 0, 300, 300), cooling],
            enemies: if enemies {
                vec![unit(10, UnitType::ZergZergling, 1, 360, 300)]
            } else {
                Vec::new()
            },
            score: Default::default(),
        }
    }

    /// Which units got the stopper's stop, and which got anything else.
    fn split(out: &[Command]) -> (Vec<u32>, Vec<u32>) {
        let stops = out
            .iter()
            .filter(|c| matches!(c, Command::Stop { .. }))
            .map(|c| c.unit())
            .collect();
        let others = out
            .iter()
            .filter(|c| !matches!(c, Command::Stop { .. }))
            .map(|c| c.unit())
            .collect();
        (stops, others)
    }

    /// One frame of a fresh handover in `phase` with the stopper as the other agent.
    fn first_frame(phase: Phase, o: &Observation) -> (Handover, Vec<Command>) {
        let mut h = Handover::new("h", phase, Box::new(Stopper));
        h.start_episode(&EpisodeInfo {
            map: &o.map,
            player: 0,
            seed: 1,
            index: 0,
        });
        let mut out = Vec::new();
        h.act(o, &mut out);
        (h, out)
    }

    #[test]
    fn the_expert_commands_only_the_units_in_its_phase() {
        let o = obs(true);
        // Unit 1 is ready, unit 2 cooling, a Zergling 60 px from unit 1.
        let (h, out) = first_frame(Phase::Cooling, &o);
        let (stops, _) = split(&out);
        assert_eq!(stops, vec![1], "{out:?}");
        assert_eq!(
            h.counters()[..],
            [("handover_expert_decisions", 1), ("handover_decisions", 2)]
        );

        let (_, out) = first_frame(Phase::Ready, &o);
        let (stops, others) = split(&out);
        assert_eq!(stops, vec![2], "{out:?}");
        assert!(others.iter().all(|&u| u == 1), "{out:?}");

        // No enemy in sight: `calm` is the expert's, `fight` the stopper's.
        let calm = obs(false);
        let (_, out) = first_frame(Phase::Fight, &calm);
        assert_eq!(split(&out).0, vec![1, 2]);
        assert!(Phase::Calm.holds(&calm.own[0], &calm));
        assert!(!Phase::Calm.holds(&o.own[0], &o));
    }

    /// Attacks the first enemy with every unit.
    struct FirstEnemy;
    impl Agent for FirstEnemy {
        fn name(&self) -> String {
            "first".into()
        }
        fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
            let t = obs.enemies[0].id;
            out.extend(obs.own.iter().map(|u| Command::Attack {
                unit: u.id,
                target: t,
            }));
        }
    }

    #[test]
    fn targets_turns_only_ready_attacks_onto_the_experts_target() {
        let mut o = obs(true);
        // A wounded Zergling in range of unit 1 as well: the expert's priority.
        let mut wounded = unit(11, UnitType::ZergZergling, 1, 370, 310);
        wounded.hp = 5;
        o.enemies.push(wounded);
        let mut h = Handover::new("h", Phase::Targets, Box::new(FirstEnemy));
        h.start_episode(&EpisodeInfo {
            map: &o.map,
            player: 0,
            seed: 1,
            index: 0,
        });
        let mut out = Vec::new();
        h.act(&o, &mut out);
        // Ready unit 1 fires at the wounded one; cooling unit 2 keeps the other agent's.
        assert!(
            out.contains(&Command::Attack {
                unit: 1,
                target: 11
            }),
            "{out:?}"
        );
        assert!(
            out.contains(&Command::Attack {
                unit: 2,
                target: 10
            }),
            "{out:?}"
        );
        assert_eq!(out.len(), 2, "{out:?}");
        assert_eq!(h.counters()[0], ("handover_expert_decisions", 1));

        // A move of the other agent stands; an attack order it keeps (no command) turns.
        let mut h = Handover::new("h", Phase::Targets, Box::new(Stopper));
        let mut out = Vec::new();
        h.act(&o, &mut out);
        assert!(out.contains(&Command::Stop { unit: 1 }), "{out:?}");
        struct Quiet;
        impl Agent for Quiet {
            fn name(&self) -> String {
                "quiet".into()
            }
            fn act(&mut self, _: &Observation, _: &mut Vec<Command>) {}
        }
        o.own[0].order = Order::AttackUnit;
        o.own[0].order_target = Some(10);
        let mut h = Handover::new("h", Phase::Targets, Box::new(Quiet));
        let mut out = Vec::new();
        h.act(&o, &mut out);
        assert_eq!(
            out,
            vec![Command::Attack {
                unit: 1,
                target: 11
            }]
        );
        // Inside its attack animation it is left alone.
        o.own[0].attacking = true;
        let mut out = Vec::new();
        h.act(&o, &mut out);
        assert!(out.is_empty(), "{out:?}");
    }

    #[test]
    fn specs_parse_and_bad_ones_say_why() {
        let h = from_spec("handover:ready:expert", "ready:expert").unwrap();
        assert_eq!(h.name(), "handover:ready:expert");
        assert_eq!(h.phase, Phase::Ready);
        let e = from_spec("handover:sometimes:expert", "sometimes:expert")
            .err()
            .unwrap();
        assert!(
            e.contains("phase `sometimes`") && e.contains("cooling"),
            "{e}"
        );
        let e = from_spec("handover:ready", "ready").err().unwrap();
        assert!(e.contains("handover:PHASE:AGENT"), "{e}");
        let e = from_spec("handover:ready:nobody", "ready:nobody")
            .err()
            .unwrap();
        assert!(e.contains("unknown agent `nobody`"), "{e}");
    }
}
