//! `human:PROFILE` — a demonstrator that plays like a person: the expert's decisions,
//! given through a person's limits ([`Profile`]), so the human study can run before
//! many people have played, and on as many episodes as it needs.
//!
//! What a person cannot do that the expert does, each frame:
//! * **See at once.** The expert decides on the enemy as seen `reaction` frames ago
//!   (drawn around the profile's reaction time, redrawn every second of play), carried
//!   on to now; its own units it sees as they are (see [`predict`]).
//! * **Act on every unit every frame.** Orders cost actions, budgeted at the profile's
//!   actions per minute; a move the unit is already making is not given again, and a
//!   shot decided on is clicked before later moves of its unit.
//! * **Look everywhere.** Orders go to the unit or group attended to; attending to
//!   another (a box around the units that want the same order, at most 12, as BW selects)
//!   costs an action and the profile's switch time.
//! * **Click exactly.** A point lands scattered around its aim; an attack click misses
//!   its target now and then and becomes a move to where it was.
//! * **Play their best from the start.** Every limit is worse on the first episodes and
//!   approaches the profile's with practice ([`Profile::practice_factor`], over
//!   [`EpisodeInfo::index`]).

pub mod profile;

pub use profile::{Limits, Profile};

use super::expert::Expert;
use super::{Agent, EpisodeInfo};
use crate::game::{Command, MapInfo, Observation, UnitId};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use std::collections::VecDeque;

/// Most actions a person can bank while idle (a quick burst after a pause).
pub const BURST_ACTIONS: f64 = 3.0;
/// Frames between redraws of the reaction delay (about one second at Fastest).
pub const REDRAW_FRAMES: u32 = 24;
/// Two move points closer than this are the same order (pixels): a person does not
/// re-click a destination they have just given.
pub const SAME_POINT_PX: i32 = 24;
/// Units whose wanted orders go to points within this of each other are boxed together
/// (pixels).
pub const GROUP_POINT_PX: i32 = 64;
/// How far from the first unit of a box another can be and be boxed with it (pixels:
/// about half a screen).
pub const BOX_REACH_PX: i32 = 240;
/// Frames a wanted shot stays ahead of later wanted moves of its unit (half a second).
pub const SHOT_HOLD_FRAMES: u32 = 12;
/// Most units a selection holds (BW's limit).
pub const MAX_SELECTION: usize = 12;

/// The expert's decisions through a person's limits.
pub struct Human {
    profile: Profile,
    expert: Expert,
    limits: Limits,
    rng: Pcg32,
    /// Observations not yet perceived, oldest first.
    seen: VecDeque<Observation>,
    /// Perception delay now, frames, and the frame it is redrawn.
    delay: u32,
    redraw_at: u32,
    /// Orders wanted and not yet given: (order, frame it was wanted).
    wants: Vec<(Command, u32)>,
    /// The last order given to each unit.
    given: Vec<Command>,
    /// The units attended to (the current selection).
    focus: Vec<UnitId>,
    /// No action before this frame (attention is moving).
    busy_until: u32,
    /// Actions that can be spent now.
    budget: f64,
    expert_out: Vec<Command>,
    actions: u64,
    switches: u64,
    misclicks: u64,
}

impl Human {
    pub fn new(profile: Profile) -> Self {
        let limits = profile.at_episode(0);
        Human {
            profile,
            expert: Expert::new(),
            limits,
            rng: Pcg32::seed_from_u64(0),
            seen: VecDeque::new(),
            delay: 0,
            redraw_at: 0,
            wants: Vec::new(),
            given: Vec::new(),
            focus: Vec::new(),
            busy_until: 0,
            budget: 0.0,
            expert_out: Vec::new(),
            actions: 0,
            switches: 0,
            misclicks: 0,
        }
    }

    /// The profile played.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// This episode's limits (the profile at the episode's practice).
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    fn draw_delay(&mut self) -> u32 {
        // A normal draw held within half and twice the mean.
        let l = self.limits;
        let d = (l.reaction_frames + self.gauss(l.reaction_sd_frames))
            .clamp(l.reaction_frames / 2.0, l.reaction_frames * 2.0);
        d.round().max(1.0) as u32
    }

    /// A normal draw of standard deviation `sd` (Box–Muller).
    fn gauss(&mut self, sd: f64) -> f64 {
        let (u1, u2): (f64, f64) = (self.rng.random(), self.rng.random());
        sd * (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Takes the newest observation old enough to be perceived, with the own units as
    /// they are `now` ([`predict`]); the expert decides on it and its orders replace the
    /// units' earlier wants.
    fn perceive(&mut self, now: &Observation) {
        let frame = now.frame;
        let mut newest = None;
        while self
            .seen
            .front()
            .is_some_and(|o| o.frame + self.delay <= frame)
        {
            newest = self.seen.pop_front();
        }
        let Some(mut obs) = newest else { return };
        predict(&mut obs, now);
        self.expert_out.clear();
        self.expert.act(&obs, &mut self.expert_out);
        for c in self.expert_out.drain(..) {
            let u = c.unit();
            // A shot wanted and not yet clicked is not given up for a move: a person
            // who has decided to fire clicks the target first.
            let shot_pending = self.wants.iter().any(|w| {
                w.0.unit() == u
                    && matches!(w.0, Command::Attack { .. })
                    && obs.frame.saturating_sub(w.1) <= SHOT_HOLD_FRAMES
            });
            if shot_pending && !matches!(c, Command::Attack { .. }) {
                continue;
            }
            self.wants.retain(|w| w.0.unit() != u);
            // Only this unit's last order counts: another unit given the same order has
            // not been given this one.
            let from = obs.own.iter().find(|o| o.id == u).map(|o| (o.x, o.y));
            let heading = self.limits.same_heading_rad;
            let already = self
                .given
                .iter()
                .any(|g| g.unit() == u && same_aim(g, &c, from, heading))
                // The expert repeats an attack only to have a walking unit fire now (BW
                // runs a new order at once): that click is meant.
                && !matches!(c, Command::Attack { .. });
            if !already {
                self.wants.push((c, obs.frame));
            }
        }
    }

    /// Gives what the budget and attention allow of the wanted orders.
    fn give(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        let alive = |id: UnitId| obs.own.iter().any(|u| u.id == id && u.hp > 0);
        self.wants.retain(|w| alive(w.0.unit()));
        while self.budget >= 1.0 && obs.frame >= self.busy_until && !self.wants.is_empty() {
            // The oldest want of a unit attended to, else the oldest of all.
            let pick = |focused: bool| {
                self.wants
                    .iter()
                    .enumerate()
                    .filter(|(_, w)| !focused || self.focus.contains(&w.0.unit()))
                    .min_by_key(|(_, w)| (w.1, w.0.unit()))
                    .map(|(i, _)| i)
            };
            let Some(head) = pick(true).or_else(|| pick(false)) else {
                break;
            };
            let order = self.wants[head].0;
            let group = self.box_for(obs, &order);
            if !group.iter().all(|u| self.focus.contains(u)) {
                // Select the box: one action, and the eyes take the switch time.
                self.focus = group;
                self.budget -= 1.0;
                self.actions += 1;
                self.switches += 1;
                self.busy_until = obs.frame + self.limits.switch_frames.round() as u32;
                continue;
            }
            let aimed = self.click(obs, &order);
            for &u in &group {
                if let Some(c) = aimed.and_then(|c| for_unit(&c, u)) {
                    out.push(c);
                    // What was clicked is what was given: a click scattered by less than
                    // SAME_POINT_PX is not re-aimed, a missed attack is clicked again.
                    self.given.retain(|g| g.unit() != u);
                    self.given.push(c);
                }
                self.wants.retain(|w| w.0.unit() != u);
            }
            self.budget -= 1.0;
            self.actions += 1;
        }
    }

    /// The units a box for `order` selects: its unit, and nearby units that want the
    /// same order (same target, or points within [`GROUP_POINT_PX`]).
    fn box_for(&self, obs: &Observation, order: &Command) -> Vec<UnitId> {
        let me = order.unit();
        let at = obs.own.iter().find(|u| u.id == me).map(|u| (u.x, u.y));
        let mut group = vec![me];
        for w in &self.wants {
            let u = w.0.unit();
            if u == me || group.len() >= MAX_SELECTION || !same_order(&w.0, order, GROUP_POINT_PX) {
                continue;
            }
            let near = match (at, obs.own.iter().find(|o| o.id == u)) {
                (Some((x, y)), Some(o)) => (o.x - x).abs().max((o.y - y).abs()) <= BOX_REACH_PX,
                _ => false,
            };
            if near {
                group.push(u);
            }
        }
        group
    }

    /// Where the click for `order` lands: a point scattered around its aim; an attack
    /// that misses becomes a move to where its target was. `None`: nothing to click on.
    fn click(&mut self, obs: &Observation, order: &Command) -> Option<Command> {
        let l = self.limits;
        match *order {
            Command::Attack { unit, target } => {
                if self.rng.random::<f64>() >= l.misclick {
                    return Some(*order);
                }
                self.misclicks += 1;
                let t = obs.enemy(target)?;
                let (x, y) = self.scatter(&obs.map, t.x, t.y, l.scatter_px);
                Some(Command::Move { unit, x, y })
            }
            _ => match order.point() {
                Some(p) => {
                    let (x, y) = self.scatter(&obs.map, p.x, p.y, l.scatter_px);
                    with_point(order, x, y)
                }
                None => Some(*order),
            },
        }
    }

    /// (x, y) moved by a normal draw of `sd` pixels on each axis, kept on `map`.
    fn scatter(&mut self, map: &MapInfo, x: i32, y: i32, sd: f64) -> (i32, i32) {
        let dx = self.gauss(sd).round() as i32;
        let dy = self.gauss(sd).round() as i32;
        let (w, h) = (map.width as i32, map.height as i32);
        (
            (x + dx).clamp(0, (w - 1).max(0)),
            (y + dy).clamp(0, (h - 1).max(0)),
        )
    }
}

/// What a person makes of a late glimpse of the enemy: the state `now`, guessed by
/// carrying every enemy on at its velocity and counting its weapon's cooldown down
/// (people compensate for their own delay by prediction; what they cannot predict — a
/// unit appearing, turning, dying — they still learn of late). Their own units they see
/// as they are now: people predict the outcome of their own commands with an internal
/// forward model of them (Wolpert, Ghahramani & Jordan, *Science* 269, 1995), and the
/// unit they steer is the one they watch.
fn predict(obs: &mut Observation, now: &Observation) {
    obs.own.clone_from(&now.own);
    let d = now.frame.saturating_sub(obs.frame) as i32;
    obs.frame = now.frame;
    if d == 0 {
        return;
    }
    let (w, h) = (obs.map.width as i32, obs.map.height as i32);
    for u in obs.enemies.iter_mut() {
        u.x = (u.x + (u.vx * d as f64).round() as i32).clamp(0, (w - 1).max(0));
        u.y = (u.y + (u.vy * d as f64).round() as i32).clamp(0, (h - 1).max(0));
        u.cooldown = (u.cooldown - d).max(0);
    }
}

/// Whether two orders are the same order for a person: the same kind, and the same
/// target or points within `px` of each other (Chebyshev distance, pixels).
fn same_order(a: &Command, b: &Command, px: i32) -> bool {
    if std::mem::discriminant(a) != std::mem::discriminant(b) {
        return false;
    }
    match (a, b) {
        (Command::Attack { target: s, .. }, Command::Attack { target: t, .. }) => s == t,
        _ => match (a.point(), b.point()) {
            (Some(p), Some(q)) => (p.x - q.x).abs().max((p.y - q.y).abs()) <= px,
            _ => true,
        },
    }
}

/// Whether a person takes order `b` for the order `a` they already gave: the same order
/// ([`same_order`] within [`SAME_POINT_PX`]), or a move whose point, seen from the unit
/// at `from`, lies within `heading` radians of the given one's, both farther than
/// [`GROUP_POINT_PX`] (they clicked "run that way", not a point).
fn same_aim(a: &Command, b: &Command, from: Option<(i32, i32)>, heading: f64) -> bool {
    if same_order(a, b, SAME_POINT_PX) {
        return true;
    }
    let (Command::Move { x: ax, y: ay, .. }, Command::Move { x: bx, y: by, .. }, Some((ux, uy))) =
        (*a, *b, from)
    else {
        return false;
    };
    let (da, db) = (
        ((ax - ux) as f64, (ay - uy) as f64),
        ((bx - ux) as f64, (by - uy) as f64),
    );
    let (la, lb) = (da.0.hypot(da.1), db.0.hypot(db.1));
    let far = GROUP_POINT_PX as f64;
    if la < far || lb < far {
        return false;
    }
    let cos = (da.0 * db.0 + da.1 * db.1) / (la * lb);
    cos >= heading.cos()
}

/// `c` given to unit `u` instead (`None` for an order this agent does not know how to
/// give to a group).
fn for_unit(c: &Command, u: UnitId) -> Option<Command> {
    Some(match *c {
        Command::Move { x, y, .. } => Command::Move { unit: u, x, y },
        Command::Attack { target, .. } => Command::Attack { unit: u, target },
        Command::Stop { .. } => Command::Stop { unit: u },
        Command::AttackMove { x, y, .. } => Command::AttackMove { unit: u, x, y },
        #[allow(unreachable_patterns)]
        _ => return (c.unit() == u).then_some(*c),
    })
}

/// `c` with its point moved to (x, y) (`None` when it has none this agent can move).
fn with_point(c: &Command, x: i32, y: i32) -> Option<Command> {
    Some(match *c {
        Command::Move { unit, .. } => Command::Move { unit, x, y },
        Command::AttackMove { unit, .. } => Command::AttackMove { unit, x, y },
        _ => return Some(*c),
    })
}

impl Agent for Human {
    fn name(&self) -> String {
        format!("human:{}", self.profile.name)
    }

    fn start_episode(&mut self, info: &EpisodeInfo<'_>) {
        self.limits = self.profile.at_episode(info.index);
        self.rng = Pcg32::seed_from_u64(info.seed ^ (0x4855_4d41 + info.player as u64));
        self.expert.start_episode(info);
        self.seen.clear();
        self.delay = self.draw_delay();
        self.redraw_at = REDRAW_FRAMES;
        self.wants.clear();
        self.given.clear();
        self.focus.clear();
        self.busy_until = 0;
        self.budget = 1.0;
        (self.actions, self.switches, self.misclicks) = (0, 0, 0);
    }

    fn act(&mut self, obs: &Observation, out: &mut Vec<Command>) {
        if obs.frame >= self.redraw_at {
            self.delay = self.draw_delay();
            self.redraw_at = obs.frame + REDRAW_FRAMES;
        }
        self.budget = (self.budget + self.limits.actions_per_frame).min(BURST_ACTIONS);
        self.seen.push_back(obs.clone());
        self.perceive(obs);
        self.give(obs, out);
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("human_actions", self.actions),
            ("human_switches", self.switches),
            ("human_misclicks", self.misclicks),
        ]
    }
}

/// Makes the agent of spec `human:PROFILE[?FIELD=VALUE&…]` (`rest` is what follows
/// `human:`); a field of [`Profile`] given after `?` replaces the profile's figure
/// (`human:average?apm=150&scatter_px=4`).
pub fn from_spec(rest: &str) -> Result<Human, String> {
    let (name, query) = rest.split_once('?').unwrap_or((rest, ""));
    let mut profile = Profile::by_name(name.trim())
        .ok_or_else(|| format!("unknown profile `{name}` (known: {})", Profile::NAMES))?;
    for kv in query.split('&').filter(|s| !s.is_empty()) {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| format!("expected FIELD=VALUE, not `{kv}`"))?;
        let v: f64 = v
            .parse()
            .map_err(|_| format!("`{k}`: expected a number, not `{v}`"))?;
        profile.set(k, v)?;
    }
    profile.check()?;
    if !query.is_empty() {
        // The agent's name says which figures it changed (`human:skilled?apm=150`), so
        // a table of several variants of one profile tells them apart.
        profile.name = format!("{}?{query}", profile.name);
    }
    Ok(Human::new(profile))
}
