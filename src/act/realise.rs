//! The realisation step: a predicted action QSR per unit per frame becomes a command (or
//! none) — a Monte-Carlo point for a move ([`MoveSampler`]), the best-matching visible
//! enemy for an attack ([`TargetMatcher`]), a stop for idle — shared by the `learned`
//! agent (the QSR comes from a model) and the `oracle` agent (from the expert's own
//! command), so that the two differ only in where the QSR comes from.
//!
//! Guards, each an option (BW bots' practice; all measured in docs/results.md):
//! - `guard`: no command to a unit inside its attack animation (any new order cancels the
//!   shot in BW: the damage is never dealt and the weapon is not on cooldown either).
//! - `commit`: a unit ordered to attack with a ready weapon and its target in range keeps
//!   that order for up to [`Realiser::commit_frames`] frames, until it fires (a Dragoon must
//!   stop and turn to fire; a move in between loses the shot).
//! - `nudge`: an attack on the unit's current target is given again when the unit is still
//!   moving with its weapon ready and the target in range: BW runs a unit's order only
//!   every 9th frame but a new order at once, so the re-issued order stops it and fires
//!   now (what the expert does; without it the oracle won 30 % of 2v3 fights, with it 100 %).
//! - `steer`: a unit that fires on the move (the Vulture) fires only facing its target
//!   within BW's attack angle, and its facing turns only toward where it moves; an attack
//!   order on a target it does not face stops it (a 57 px slide) to turn at rest. So, while
//!   it runs, a predicted attack is a move onto the target until it faces it; then the
//!   attack goes out and fires at once (Vulture micro; the kiting models' kills tripled).
//! - `hold`: a move whose predicted QSR is unchanged keeps its point for up to `hold`
//!   frames instead of re-sampling a fresh one every frame (off: it measured worse).
//! - `path`: candidate points must be reachable in a straight walkable line (off: no
//!   effect measured).
//!
//! Move points are chosen with the `centre` selection by default (the middle of the
//! matching QSR cell), which measured better than the thesis's `closest`.

use super::{MoveSampler, SamplerStats, Selection, TargetMatcher};
use crate::game::{
    Candidate, Command, Decision, Observation, Order, Outcome, Position, UnitId, UnitState,
    box_distance,
};
use crate::qsr::FrameRefs;
use crate::qsr::{ActionKind, ActionQsr, ActionSpec};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Options of the realisation step (agent spec `?guard=0|1&commit=0|1&nudge=0|1&steer=0|1&hold=N&path=0|1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealiseOptions {
    /// No command inside an attack animation.
    pub guard: bool,
    /// Keep an attack order whose shot is pending (weapon ready, target in range).
    pub commit: bool,
    /// Frames a move point is kept while the predicted QSR stays the same (0: off).
    pub hold: u32,
    /// Candidate move points must be reachable in a straight walkable line.
    pub path: bool,
    /// Re-issue an attack on the current target to a unit still moving with its weapon
    /// ready and the target in range, so that the order runs now, not at its next order
    /// frame (BW runs a unit's order every 9th frame, and at once on a new one).
    pub nudge: bool,
    /// A unit that fires on the move (the Vulture), running without facing the enemy it
    /// is to attack, is moved onto that enemy until it faces it, instead of ordered to
    /// attack at once (which would stop it to turn).
    pub steer: bool,
}

impl RealiseOptions {
    /// The realisation as first shipped: no guards (for before/after measurements).
    pub const RAW: RealiseOptions = RealiseOptions {
        guard: false,
        commit: false,
        hold: 0,
        path: false,
        nudge: false,
        steer: false,
    };
}

impl Default for RealiseOptions {
    /// The measured best (docs/results.md, "The realisation step").
    fn default() -> Self {
        RealiseOptions {
            guard: true,
            commit: true,
            hold: 0,
            path: false,
            nudge: true,
            steer: true,
        }
    }
}

/// Counts of what the realisation did, for reports (`bench` prints them per agent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RealiseStats {
    /// Units × frames decided.
    pub decisions: u64,
    /// The unit's current order already realised the QSR: no command.
    pub kept: u64,
    pub moves: u64,
    pub attacks: u64,
    pub stops: u64,
    /// Predicted attacks with no visible enemy, moves with no walkable candidate.
    pub unrealised: u64,
    /// Decisions where the predicted kind switched between attack and move (either way)
    /// from the same unit's previous frame.
    pub flips: u64,
    /// Commands given to a unit inside its attack animation (each loses a shot).
    pub cancelled_shots: u64,
    /// Commands that took a unit off a pending shot (ordered to attack, weapon ready,
    /// target in range, not yet fired).
    pub interrupted_shots: u64,
    /// Attack orders re-issued to a unit still moving with its shot due ([`stalled_shot`]).
    pub nudged: u64,
    /// Attacks realised as a move onto the target until the unit faces it ([`steers_to_fire`]).
    pub steered: u64,
    /// Decisions where a guard (animation, pending shot, move hold) kept the order.
    pub guarded: u64,
    /// Realised commands whose QSR differs from the prediction (CN distance > 0), and the
    /// sum of those distances.
    pub inexact: u64,
    pub distance_sum: u64,
    pub sampler: SamplerStats,
}

impl RealiseStats {
    /// The counts as (name, value) pairs, for [`crate::agents::Agent::counters`].
    pub fn counters(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("decisions", self.decisions),
            ("kept", self.kept),
            ("moves", self.moves),
            ("attacks", self.attacks),
            ("stops", self.stops),
            ("unrealised", self.unrealised),
            ("flips", self.flips),
            ("cancelled_shots", self.cancelled_shots),
            ("interrupted_shots", self.interrupted_shots),
            ("guarded", self.guarded),
            ("nudged", self.nudged),
            ("steered", self.steered),
            ("inexact", self.inexact),
            ("distance_sum", self.distance_sum),
            ("sampler_exact", self.sampler.exact),
            ("sampler_relaxed", self.sampler.relaxed),
            ("sampler_none", self.sampler.none),
        ]
    }
}

/// What the realisation remembers about one unit between frames.
#[derive(Clone, Copy, Debug)]
struct Memo {
    id: UnitId,
    seen: u32,
    last_want: Option<ActionQsr>,
    /// The move QSR last realised with a fresh point, and the frame.
    moved: Option<(ActionQsr, u32)>,
    /// First frame of the current pending shot.
    pending_since: Option<u32>,
}

/// Turns predicted action QSRs into commands, per unit per frame.
#[derive(Clone, Debug)]
pub struct Realiser {
    pub sampler: MoveSampler,
    pub matcher: TargetMatcher,
    pub options: RealiseOptions,
    /// Longest a pending shot is protected by `commit`, frames (the expert's 24).
    pub commit_frames: u32,
    rng: Pcg64Mcg,
    units: Vec<Memo>,
    stats: RealiseStats,
    /// Whether each decision is explained into `decisions` (off: nothing is kept).
    explaining: bool,
    decisions: Vec<Decision>,
}

/// Whether unit `me` has a shot pending: ordered to attack a visible target within weapon
/// range (plus 8 px slack) with its weapon ready.
pub fn shot_pending(me: &UnitState, obs: &Observation) -> bool {
    ready_on_target_within(me, obs, 8)
}

/// Whether unit `me`, ordered to attack, is still moving although its weapon is ready and
/// its target within weapon range: its order would stop it and fire only at its next order
/// frame (up to 8 frames later).
pub fn stalled_shot(me: &UnitState, obs: &Observation) -> bool {
    (me.vx != 0.0 || me.vy != 0.0) && ready_on_target_within(me, obs, 0)
}

/// Whether `me` is ordered to attack a visible, living target within its weapon range plus
/// `slack` pixels (box distance) with its weapon ready.
fn ready_on_target_within(me: &UnitState, obs: &Observation, slack: i32) -> bool {
    let Some(w) = me.unit_type.data().weapon else {
        return false;
    };
    me.order == Order::AttackUnit
        && me.cooldown <= 0
        && me
            .order_target
            .and_then(|t| obs.enemy(t))
            .is_some_and(|t| t.hp > 0 && box_distance(&me.bbox(), &t.bbox()) <= w.max_range + slack)
}

/// BW's attack angle: a unit fires only when its facing is within 16 of 256 directions
/// (22.5°) of its target (OpenBW `unit_can_fire_weapon` … `attack_angle`), radians.
pub const ATTACK_ANGLE_RAD: f64 = 16.0 * std::f64::consts::TAU / 256.0;

/// Whether unit `me` fires on the move (a one-frame attack and an accelerating flingy, as
/// the Vulture) and is moving without facing `target` within BW's attack angle: an attack
/// order now would slide it to a halt (57 px from top speed) and turn it at rest before
/// the shot, with its chasers closing in.
pub fn steers_to_fire(me: &UnitState, target: &UnitState) -> bool {
    me.unit_type.data().fires_on_move()
        && !me.attacking
        && (me.vx != 0.0 || me.vy != 0.0)
        && me.facing_error(target.x, target.y) > ATTACK_ANGLE_RAD
}

impl Realiser {
    /// The default realisation: guard and commit on, `centre` selection (the measured
    /// best; `raw=1` restores the first shipped one: no guards, `closest`).
    pub fn new(spec: &ActionSpec) -> Self {
        let mut sampler = MoveSampler::new(spec);
        sampler.selection = Selection::Centre;
        Realiser {
            sampler,
            matcher: TargetMatcher::new(spec),
            options: RealiseOptions::default(),
            commit_frames: 24,
            rng: Pcg64Mcg::seed_from_u64(0),
            units: Vec::with_capacity(16),
            stats: RealiseStats::default(),
            explaining: false,
            decisions: Vec::new(),
        }
    }

    /// Explains every decision from now on ([`Realiser::decisions`]), or stops; the
    /// commands given are the same either way.
    pub fn set_explaining(&mut self, on: bool) {
        self.explaining = on;
        self.decisions.clear();
    }

    pub fn explaining(&self) -> bool {
        self.explaining
    }

    /// The decisions explained since [`Realiser::clear_decisions`], in order.
    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }

    /// The last decision explained (to add what the caller knows, as a confidence).
    pub fn last_decision_mut(&mut self) -> Option<&mut Decision> {
        self.decisions.last_mut()
    }

    /// Forgets the decisions explained so far (call before a frame's decisions).
    pub fn clear_decisions(&mut self) {
        self.decisions.clear();
    }

    pub fn with_selection(mut self, s: Selection) -> Self {
        self.sampler.selection = s;
        self
    }

    pub fn spec(&self) -> &ActionSpec {
        self.sampler.spec()
    }

    /// Seeds the candidate points of an episode and forgets the last one.
    pub fn start_episode(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
        self.units.clear();
    }

    pub fn stats(&self) -> RealiseStats {
        let mut s = self.stats;
        s.sampler = self.sampler.stats;
        s
    }

    fn memo(&mut self, id: UnitId, frame: u32) -> usize {
        let i = match self.units.iter().position(|u| u.id == id) {
            Some(i) => i,
            None => {
                self.units.push(Memo {
                    id,
                    seen: frame,
                    last_want: None,
                    moved: None,
                    pending_since: None,
                });
                self.units.len() - 1
            }
        };
        self.units[i].seen = frame;
        i
    }

    /// Forgets units not decided for in `frame` (dead or gone). Call after each frame.
    pub fn end_frame(&mut self, frame: u32) {
        self.units.retain(|u| u.seen == frame);
    }

    /// Realises the predicted action `want` of own unit `me` in `obs`: pushes at most one
    /// command onto `out`, and returns the CN distance between the QSR of that command and
    /// `want` (0 = exact; a stop is exact), or `None` when no command was given.
    pub fn realise(
        &mut self,
        obs: &Observation,
        me: &UnitState,
        want: &ActionQsr,
        out: &mut Vec<Command>,
    ) -> Option<u32> {
        let map = &*obs.map;
        // The unit's frame in this observation, once for the decision: the labels took
        // theirs from the observation of the labelled frame in the same way.
        let refs = FrameRefs::of(me, &obs.enemies, &obs.map);
        let i = self.memo(me.id, obs.frame);
        self.stats.decisions += 1;
        let is_attack = |k: ActionKind| k == ActionKind::Attack;
        let is_move = |k: ActionKind| matches!(k, ActionKind::Move | ActionKind::AttackMove);
        if let Some(last) = self.units[i].last_want
            && ((is_attack(last.kind) && is_move(want.kind))
                || (is_move(last.kind) && is_attack(want.kind)))
        {
            self.stats.flips += 1;
        }
        self.units[i].last_want = Some(*want);
        let pending = shot_pending(me, obs);
        if pending {
            self.units[i].pending_since.get_or_insert(obs.frame);
        } else {
            self.units[i].pending_since = None;
        }
        if self.options.guard && me.attacking {
            self.stats.guarded += 1;
            if self.explaining {
                let d = self.explain(obs.frame, me, &refs, want, Outcome::Guarded, false, None);
                self.decisions.push(d);
            }
            return None;
        }
        let committed = pending
            && self.options.commit
            && self.units[i]
                .pending_since
                .is_some_and(|f| obs.frame.saturating_sub(f) <= self.commit_frames);

        let before = out.len();
        let mut distance = None;
        let mut nudged = false;
        // For the explanation: what became of `want`, and of the sampler's candidates.
        let mut outcome = Outcome::Kept;
        let mut sampled = false;
        let mut picked = None;
        let mut target = None;
        match want.kind {
            ActionKind::Idle => {
                if committed {
                    self.stats.guarded += 1;
                    outcome = Outcome::Guarded;
                // Stop only a walk: an idle unit that acquired a target in range
                // attacks by itself (the expert's labels call that an attack).
                } else if matches!(me.order, Order::Move | Order::AttackMove) {
                    out.push(Command::Stop { unit: me.id });
                    self.stats.stops += 1;
                    distance = Some(0);
                    outcome = Outcome::Stopped;
                } else {
                    self.stats.kept += 1;
                }
            }
            ActionKind::Move | ActionKind::AttackMove => {
                let order = if want.kind == ActionKind::Move {
                    Order::Move
                } else {
                    Order::AttackMove
                };
                if committed {
                    self.stats.guarded += 1;
                    outcome = Outcome::Guarded;
                } else if me.order == order
                    && me.order_position.is_some_and(|p| {
                        self.sampler.describe(map, me, &refs, want.kind, p) == *want
                    })
                {
                    self.stats.kept += 1;
                } else if me.order == order
                    && self.options.hold > 0
                    && self.units[i].moved.is_some_and(|(q, f)| {
                        q == *want && obs.frame.saturating_sub(f) < self.options.hold
                    })
                {
                    self.stats.guarded += 1;
                    outcome = Outcome::Guarded;
                } else {
                    self.sampler.path = self.options.path;
                    sampled = true;
                    match self.sampler.pick(&mut self.rng, map, me, &refs, want) {
                        Some(p) => {
                            outcome = Outcome::Moved;
                            picked = Some(p.point);
                            let (unit, x, y) = (me.id, p.point.x, p.point.y);
                            out.push(if want.kind == ActionKind::Move {
                                Command::Move { unit, x, y }
                            } else {
                                Command::AttackMove { unit, x, y }
                            });
                            self.units[i].moved = Some((*want, obs.frame));
                            self.stats.moves += 1;
                            distance = Some(p.distance);
                            if p.distance > 0 {
                                self.stats.inexact += 1;
                                self.stats.distance_sum += p.distance as u64;
                            }
                        }
                        None => {
                            self.stats.unrealised += 1;
                            outcome = Outcome::Unrealised;
                        }
                    }
                }
            }
            ActionKind::Attack => {
                let matched = self.matcher.pick(me, &obs.enemies, &refs, want);
                target = matched.map(|t| t.target);
                match matched {
                    Some(t)
                        if self.options.steer
                            && !committed
                            && obs.enemy(t.target).is_some_and(|e| steers_to_fire(me, e)) =>
                    {
                        // Move onto the target until the unit faces it; the attack order
                        // then fires at once and the unit runs on.
                        let e = obs.enemy(t.target).expect("checked above");
                        out.push(Command::Move {
                            unit: me.id,
                            x: e.x,
                            y: e.y,
                        });
                        self.stats.steered += 1;
                        distance = Some(t.distance);
                        outcome = Outcome::Steered;
                    }
                    Some(t)
                        if me.order == Order::AttackUnit && me.order_target == Some(t.target) =>
                    {
                        if self.options.nudge && stalled_shot(me, obs) {
                            out.push(Command::Attack {
                                unit: me.id,
                                target: t.target,
                            });
                            self.stats.nudged += 1;
                            nudged = true;
                            distance = Some(t.distance);
                            outcome = Outcome::Attacked;
                        } else {
                            self.stats.kept += 1;
                        }
                    }
                    Some(_) if committed => {
                        self.stats.guarded += 1;
                        outcome = Outcome::Guarded;
                    }
                    Some(t) => {
                        out.push(Command::Attack {
                            unit: me.id,
                            target: t.target,
                        });
                        self.stats.attacks += 1;
                        outcome = Outcome::Attacked;
                        distance = Some(t.distance);
                        if t.distance > 0 {
                            self.stats.inexact += 1;
                            self.stats.distance_sum += t.distance as u64;
                        }
                    }
                    None => {
                        self.stats.unrealised += 1;
                        outcome = Outcome::Unrealised;
                    }
                }
            }
        }
        if out.len() > before && !nudged {
            if me.attacking {
                self.stats.cancelled_shots += 1;
            } else if pending {
                self.stats.interrupted_shots += 1;
            }
        }
        if self.explaining {
            let d = self.explain(obs.frame, me, &refs, want, outcome, sampled, picked);
            self.decisions.push(Decision {
                target,
                distance,
                ..d
            });
        }
        distance
    }

    /// The explanation of a decision on `want` for unit `me` (frame references `refs`):
    /// the geometry of the spec's sectors and rings around the unit, the prediction, and,
    /// when a move point was `sampled`, the sampler's candidates.
    #[allow(clippy::too_many_arguments)]
    fn explain(
        &self,
        frame: u32,
        me: &UnitState,
        refs: &FrameRefs,
        want: &ActionQsr,
        outcome: Outcome,
        sampled: bool,
        picked: Option<Position>,
    ) -> Decision {
        let spec = self.spec();
        let axis = refs.axis(spec.frame);
        let (width, count, measure) = match want.kind {
            ActionKind::Idle => (0, 0, ""),
            ActionKind::Attack => (spec.attack_ring_width, spec.attack_rings, "box"),
            ActionKind::Move | ActionKind::AttackMove => {
                (spec.move_ring_width, spec.move_rings, "centre")
            }
        };
        let candidates = if sampled {
            let (points, nearest) = self.sampler.last_candidates();
            points
                .iter()
                .map(|p| Candidate {
                    x: p.x,
                    y: p.y,
                    nearest: nearest.contains(p),
                })
                .collect()
        } else {
            Vec::new()
        };
        Decision {
            frame,
            unit: me.id,
            x: me.x,
            y: me.y,
            reference: spec.frame.name().to_string(),
            axis_degrees: axis.degrees(),
            reflected: axis.is_reflected(),
            sectors: spec.sectors,
            rings: (1..count as u32).map(|k| k * width).collect(),
            ring_measure: measure.to_string(),
            action: spec.short_name(want),
            words: spec.describe(want),
            kind: match want.kind {
                ActionKind::Idle => "idle",
                ActionKind::Move => "move",
                ActionKind::AttackMove => "attack_move",
                ActionKind::Attack => "attack",
            }
            .to_string(),
            sector: want.sector,
            ring: want.ring,
            confidence: 1.0,
            outcome,
            candidates,
            picked,
            target: None,
            distance: None,
        }
    }

    /// Parses one `key=value` realisation option of an agent spec; `Ok(false)` when the
    /// key is not a realisation option.
    pub fn set_option(&mut self, key: &str, value: &str) -> Result<bool, String> {
        let flag = |v: &str| match v {
            "1" | "true" | "on" => Ok(true),
            "0" | "false" | "off" => Ok(false),
            _ => Err(format!("{key} = `{v}`: expected 0 or 1")),
        };
        match key {
            "select" => self.sampler.selection = value.parse()?,
            "n" => {
                let n: usize = value
                    .parse()
                    .map_err(|_| format!("n = `{value}`: expected a number of candidate points"))?;
                self.sampler.candidates = n.max(1);
            }
            "guard" => self.options.guard = flag(value)?,
            "commit" => self.options.commit = flag(value)?,
            "path" => self.options.path = flag(value)?,
            "nudge" => self.options.nudge = flag(value)?,
            "steer" => self.options.steer = flag(value)?,
            "hold" => {
                self.options.hold = value
                    .parse()
                    .map_err(|_| format!("hold = `{value}`: expected a number of frames"))?
            }
            "raw" => {
                if flag(value)? {
                    self.options = RealiseOptions::RAW;
                    self.sampler.selection = Selection::Closest;
                }
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// The realisation options an agent spec knows (for error messages).
pub const REALISE_KEYS: &str =
    "select=…, n=…, guard=0|1, commit=0|1, nudge=0|1, steer=0|1, hold=FRAMES, path=0|1, raw=1";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, Position, UnitType};
    use std::sync::Arc;

    /// Frame `frame` of an open 1024 × 1024 arena holding `me` and `enemies`.
    fn obs(frame: u32, me: &UnitState, enemies: &[UnitState]) -> Observation {
        Observation {
            frame,
            player: 0,
            map: Arc::new(MapInfo::open("arena", 1024, 1024)),
            own: vec![me.clone()],
            enemies: enemies.to_vec(),
            score: Default::default(),
        }
    }

    /// Own Dragoon 1 at (400, 500), standing idle.
    fn dragoon() -> UnitState {
        UnitState::new(1, UnitType::ProtossDragoon, 0, 400, 500)
    }

    /// Hydralisk 10 east of the Dragoon inside its 128 px range, Hydralisk 11 out of it.
    fn hydralisks() -> [UnitState; 2] {
        [
            UnitState::new(10, UnitType::ZergHydralisk, 1, 500, 500),
            UnitState::new(11, UnitType::ZergHydralisk, 1, 520, 700),
        ]
    }

    /// The Dragoon ordered to attack Hydralisk 10, weapon ready, not yet firing: a
    /// pending shot.
    fn aiming() -> UnitState {
        let mut d = dragoon();
        d.order = Order::AttackUnit;
        d.order_target = Some(10);
        d.cooldown = 0;
        d
    }

    fn realiser(opts: &[(&str, &str)]) -> Realiser {
        let mut r = Realiser::new(&ActionSpec::default());
        for (k, v) in opts {
            assert_eq!(r.set_option(k, v), Ok(true), "{k}={v}");
        }
        r.start_episode(3);
        r
    }

    /// One decision of `r` for the Dragoon `me` wanting `want` (built from the frame's
    /// observation); the commands it gave.
    fn decide(
        r: &mut Realiser,
        frame: u32,
        me: &UnitState,
        want: impl Fn(&Observation) -> ActionQsr,
    ) -> Vec<Command> {
        let o = obs(frame, me, &hydralisks());
        let mut out = Vec::new();
        r.realise(&o, me, &want(&o), &mut out);
        r.end_frame(frame);
        out
    }

    /// A retreat west, 150 px.
    fn retreat(o: &Observation) -> ActionQsr {
        let me = &o.own[0];
        ActionSpec::default().point_label(o, me, me.x - 150, me.y)
    }

    #[test]
    fn a_pending_shot_is_kept_for_commit_frames_then_released() {
        let me = aiming();
        let o = obs(0, &me, &hydralisks());
        assert!(shot_pending(&me, &o), "the fixture is a pending shot");
        let mut r = realiser(&[]);
        assert!(r.options.commit, "commit is on by default");
        // Frames 0..=24 (commit_frames = 24): the move is not given, the order is kept.
        for f in 0..=r.commit_frames {
            assert_eq!(decide(&mut r, f, &me, retreat), vec![], "frame {f}");
        }
        assert_eq!(r.stats().guarded, 25);
        assert_eq!(r.stats().moves, 0);
        // Frame 25: the shot has had its time; the move goes through and interrupts it.
        let out = decide(&mut r, 25, &me, retreat);
        assert!(
            matches!(out[..], [Command::Move { unit: 1, .. }]),
            "{out:?}"
        );
        assert_eq!(r.stats().interrupted_shots, 1);

        // Nor is the unit switched to another target while its shot is pending.
        let other =
            |o: &Observation| ActionSpec::default().target_label(o, &o.own[0], &o.enemies[1]);
        let mut r = realiser(&[]);
        assert_eq!(decide(&mut r, 0, &me, other), vec![]);
        // commit=0: the same decisions are commands at once.
        let mut r = realiser(&[("commit", "0")]);
        let out = decide(&mut r, 0, &me, retreat);
        assert!(
            matches!(out[..], [Command::Move { unit: 1, .. }]),
            "{out:?}"
        );
        assert_eq!(
            decide(&mut r, 1, &me, other),
            vec![Command::Attack {
                unit: 1,
                target: 11
            }]
        );
        assert_eq!(r.stats().interrupted_shots, 2);
        // No pending shot (weapon cooling down): the move is given at once with commit on.
        let mut cooling = aiming();
        cooling.cooldown = 10;
        let mut r = realiser(&[]);
        let out = decide(&mut r, 0, &cooling, retreat);
        assert!(
            matches!(out[..], [Command::Move { unit: 1, .. }]),
            "{out:?}"
        );
    }

    #[test]
    fn no_command_is_given_inside_an_attack_animation() {
        // The Dragoon is firing (its weapon just went on cooldown): any order now cancels
        // the shot.
        let mut firing = aiming();
        firing.attacking = true;
        firing.cooldown = 20;
        let mut r = realiser(&[]);
        assert!(r.options.guard, "guard is on by default");
        for f in 0..5 {
            assert_eq!(decide(&mut r, f, &firing, retreat), vec![], "frame {f}");
            assert_eq!(decide(&mut r, f, &firing, |_| ActionQsr::IDLE), vec![]);
        }
        assert_eq!(r.stats().cancelled_shots, 0);
        assert_eq!(r.stats().guarded, 10);
        // guard=0: the move is given and counted as a cancelled shot.
        let mut r = realiser(&[("guard", "0")]);
        let out = decide(&mut r, 0, &firing, retreat);
        assert!(
            matches!(out[..], [Command::Move { unit: 1, .. }]),
            "{out:?}"
        );
        assert_eq!(r.stats().cancelled_shots, 1);
    }

    #[test]
    fn hold_keeps_a_move_point_while_the_predicted_qsr_is_unchanged() {
        let spec = ActionSpec::default();
        let mut walking = dragoon();
        let mut r = realiser(&[("hold", "10")]);
        let first = decide(&mut r, 0, &walking, retreat);
        let Some(Command::Move { x, y, .. }) = first.first().copied() else {
            panic!("a fresh move point on frame 0: {first:?}");
        };
        let o = obs(0, &walking, &hydralisks());
        assert_eq!(spec.point_label(&o, &walking, x, y), retreat(&o));
        // The unit walks to a point that no longer matches the QSR (east of it): within
        // `hold` frames of the fresh point the order is kept, not re-sampled.
        walking.order = Order::Move;
        walking.order_position = Some(Position::new(600, 500));
        let o = obs(1, &walking, &hydralisks());
        assert_ne!(spec.point_label(&o, &walking, 600, 500), retreat(&o));
        for f in 1..10 {
            assert_eq!(decide(&mut r, f, &walking, retreat), vec![], "frame {f}");
        }
        assert_eq!(r.stats().guarded, 9);
        // Frame 10: the hold has run out; a fresh point.
        let out = decide(&mut r, 10, &walking, retreat);
        assert!(
            matches!(out[..], [Command::Move { unit: 1, .. }]),
            "{out:?}"
        );
        // hold=0 (the default): the mismatching order is re-commanded on frame 1.
        let mut r = realiser(&[]);
        let mut fresh = dragoon();
        assert_eq!(decide(&mut r, 0, &fresh, retreat).len(), 1);
        fresh.order = Order::Move;
        fresh.order_position = Some(Position::new(600, 500));
        assert_eq!(decide(&mut r, 1, &fresh, retreat).len(), 1);
    }

    #[test]
    fn matching_orders_are_kept_and_idle_stops_only_a_walk() {
        // Even with every guard off, an order that already realises the QSR is kept.
        let me = aiming();
        let mut r = realiser(&[("raw", "1")]);
        let same =
            |o: &Observation| ActionSpec::default().target_label(o, &o.own[0], &o.enemies[0]);
        assert_eq!(decide(&mut r, 0, &me, same), vec![]);
        assert_eq!(r.stats().kept, 1);
        // Idle stops a walking unit, and leaves a standing (or attacking) one alone.
        let mut walking = dragoon();
        walking.order = Order::Move;
        walking.order_position = Some(Position::new(100, 500));
        assert_eq!(
            decide(&mut r, 1, &walking, |_| ActionQsr::IDLE),
            vec![Command::Stop { unit: 1 }]
        );
        assert_eq!(decide(&mut r, 2, &dragoon(), |_| ActionQsr::IDLE), vec![]);
        assert_eq!(decide(&mut r, 3, &me, |_| ActionQsr::IDLE), vec![]);
        assert_eq!(r.stats().stops, 1);
    }

    #[test]
    fn an_attack_on_the_current_target_is_reissued_to_a_unit_still_walking_into_its_shot() {
        let same =
            |o: &Observation| ActionSpec::default().target_label(o, &o.own[0], &o.enemies[0]);
        // Ordered to attack Hydralisk 10 (in range), weapon ready, but still moving: BW
        // would stop it and fire only at its next order frame; a new order runs now.
        let mut walking = aiming();
        walking.vx = 2.0;
        let o = obs(0, &walking, &hydralisks());
        assert!(stalled_shot(&walking, &o));
        let mut r = realiser(&[]);
        assert!(r.options.nudge, "nudge is on by default");
        let attack = vec![Command::Attack {
            unit: 1,
            target: 10,
        }];
        assert_eq!(decide(&mut r, 0, &walking, same), attack);
        assert_eq!(r.stats().nudged, 1);
        assert_eq!(
            r.stats().interrupted_shots,
            0,
            "the same order does not interrupt"
        );
        // Standing (it fires on its own), cooling down, or the target out of range: kept.
        let standing = aiming();
        let mut cooling = walking.clone();
        cooling.cooldown = 5;
        let mut far = walking.clone();
        far.order_target = Some(11);
        let far_label =
            |o: &Observation| ActionSpec::default().target_label(o, &o.own[0], &o.enemies[1]);
        assert_eq!(decide(&mut r, 1, &standing, same), vec![]);
        assert_eq!(decide(&mut r, 2, &cooling, same), vec![]);
        assert_eq!(decide(&mut r, 3, &far, far_label), vec![]);
        assert_eq!(r.stats().nudged, 1);
        // nudge=0: the walking unit's order is kept as it is.
        let mut r = realiser(&[("nudge", "0")]);
        assert_eq!(decide(&mut r, 0, &walking, same), vec![]);
        assert_eq!(r.stats().kept, 1);
    }

    #[test]
    fn a_running_vulture_is_steered_onto_a_target_it_does_not_face() {
        // A Vulture running east at 6 px/frame, a Zergling 100 px behind it (west).
        let mut v = UnitState::new(1, UnitType::TerranVulture, 0, 400, 500);
        (v.vx, v.angle) = (6.0, 0.0);
        v.order = Order::Move;
        v.order_position = Some(Position::new(700, 500));
        let behind = UnitState::new(10, UnitType::ZergZergling, 1, 300, 500);
        let ahead = UnitState::new(11, UnitType::ZergZergling, 1, 520, 510);
        let decide_on = |r: &mut Realiser, me: &UnitState, e: &UnitState| {
            let o = obs(0, me, std::slice::from_ref(e));
            let want = ActionSpec::default().target_label(&o, me, e);
            let mut out = Vec::new();
            r.realise(&o, me, &want, &mut out);
            out
        };
        let mut r = realiser(&[]);
        assert!(r.options.steer, "steer is on by default");
        assert!(steers_to_fire(&v, &behind));
        assert_eq!(
            decide_on(&mut r, &v, &behind),
            vec![Command::Move {
                unit: 1,
                x: 300,
                y: 500
            }],
            "moved onto the Zergling it does not face"
        );
        assert_eq!(r.stats().steered, 1);
        // One it faces within BW's attack angle (22.5°), or a Vulture standing still (it
        // turns at rest without a slide), is attacked at once.
        let attack = |t| vec![Command::Attack { unit: 1, target: t }];
        assert!(!steers_to_fire(&v, &ahead));
        assert_eq!(decide_on(&mut r, &v, &ahead), attack(11));
        let mut standing = v.clone();
        standing.vx = 0.0;
        assert_eq!(decide_on(&mut r, &standing, &behind), attack(10));
        // A Dragoon stops to fire anyway: never steered.
        let mut d = dragoon();
        d.vx = 4.0;
        assert!(!steers_to_fire(&d, &behind));
        // steer=0: the attack order goes out.
        let mut r = realiser(&[("steer", "0")]);
        assert_eq!(decide_on(&mut r, &v, &behind), attack(10));
    }

    #[test]
    fn bad_options_are_refused_naming_the_option_and_the_value() {
        let mut r = Realiser::new(&ActionSpec::default());
        for (key, value, says) in [
            ("select", "nearest", "unknown selection `nearest`"),
            ("raw", "yes", "raw = `yes`: expected 0 or 1"),
            ("guard", "2", "guard = `2`: expected 0 or 1"),
            ("commit", "", "commit = ``: expected 0 or 1"),
            ("path", "maybe", "path = `maybe`: expected 0 or 1"),
            ("nudge", "yes", "nudge = `yes`: expected 0 or 1"),
            ("steer", "2", "steer = `2`: expected 0 or 1"),
            ("hold", "-1", "hold = `-1`: expected a number of frames"),
            (
                "n",
                "many",
                "n = `many`: expected a number of candidate points",
            ),
        ] {
            let e = r
                .set_option(key, value)
                .expect_err(&format!("{key}={value}"));
            assert!(e.contains(says), "{key}={value}: {e}");
        }
        // Refused values change nothing.
        assert_eq!(r.options, RealiseOptions::default());
        assert_eq!(r.sampler.selection, Selection::Centre);
        // A key that is not a realisation option is not claimed (the agent reports it).
        assert_eq!(r.set_option("speed", "1"), Ok(false));
        // Good values are applied: `raw=1` is the first shipped realisation.
        assert_eq!(r.set_option("n", "0"), Ok(true));
        assert_eq!(r.sampler.candidates, 1, "at least one candidate");
        assert_eq!(r.set_option("raw", "1"), Ok(true));
        assert_eq!(r.options, RealiseOptions::RAW);
        assert_eq!(r.sampler.selection, Selection::Closest);
    }
}
