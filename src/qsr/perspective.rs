//! `Perspective`: the QSR state of one unit in one frame — its relations with the k
//! nearest visible enemies and the k nearest allies, its own health and weapon readiness,
//! and its RCC5 relation to each named map region — as a fixed-length vector of small
//! categorical values (`u8`), plus the metric equivalent (`f32`) for the metric baseline.
//!
//! Layout, for each enemy slot `enemy<i>` then each ally slot `ally<i>` (slots ordered by
//! BW box distance, ties by unit id; a slot without a unit holds each feature's last
//! value, "empty"):
//! `star`, `ring`, `qtc_q1`, `qtc_q2`, [`qtc_q3` faster/slower], [`qtc_q4`, `qtc_q5`],
//! `health`, and for enemy slots only `my_reach` (my weapon against it) and `its_reach`
//! (its weapon against me; in / near / out, [`super::reach`], with `reach`) and `threat`
//! (chaser / kiteable / fast_gunner / gunner / harmless, [`super::threat_class`], with
//! `threat`) and `aim` (its order target is me / nobody / another unit, [`super::aim`],
//! with `aim`), for ally
//! slots only `health_cmp` (weaker / similar / healthier than me; with `health_cmp`) — each only
//! when its calculus is on; then `own.health`, `own.weapon` (0 ready, 1 cooling),
//! `own.timing` (ready / soon / cooling; with `timing`), `own.shields` and `team.shields`
//! (own and whole-team shields, [`super::shields`]; with `shields`), per named region
//! `region.<name>.rcc5` and, with `landmarks`, `region.<name>.star` / `region.<name>.ring`
//! (direction and distance of its centre), `own.enemies` (visible enemies 0, 1, 2, 3, 4+;
//! only with the `count` calculus), `own.motion` (star sector of the unit's velocity, "same"
//! when not faster than the QTC threshold; only with `motion`), `clear.s<k>` for each star
//! sector k (open ground near / mid / far along it, [`super::clearance`]; with `clearance`),
//! `danger.s<k>` for each star sector k (a step along it clear of or within reach of an
//! enemy slot unit, [`super::danger`]; with `danger`).
//!
//! The calculi are declared once ([`super::calculi`]); the layout and the computation
//! walk their list, so this order is the list's order within each scope.
//!
//! QTC velocities: `UnitState.vx/vy` (px/frame) are taken as the step from the previous
//! frame to this one, so the previous position is (x − vx, y − vy) and a single frame
//! suffices. y is negated before QTC so left/right are as seen on screen.
//!
//! Reference frame ([`Config::frame`], [`super::frame`]): every star relation — of the
//! slot units, the landmarks and the own motion — is taken in it: the map's (sector 0 =
//! east, the default), the nearest enemy's (sector 0 towards `enemy0`) or the unit's own
//! heading's. The metric features stay in the map's frame.
//!
//! Metric features, per slot: `present` (0/1), `dx`, `dy` (px, other − self, y down),
//! `dist` (BW box distance, px), `health` (fraction 0..1), `dvx`, `dvy` (other's velocity
//! − own, px/frame); own: `health`, `cooldown` (frames), `vx`, `vy`; per region: `dx`,
//! `dy` (px to the region's centre), `inside` (0/1, centre in the region); `own.enemies`
//! (visible enemies; only with the `count` calculus).

use super::calculi::{EmptyValues, Features, Own, Pair, Scope};
use super::clearance::{self, RayClearances};
use super::config::{Config, ConfigError};
use super::frame::{Axis, Frame, FrameRefs};
use super::neighbourhood::{Neighbourhood, TupleMetric};
use crate::game::Turn;
use crate::game::{Observation, Rect, Region, UnitId, UnitState, UnitType, box_distance};

/// Why a perspective cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PerspectiveError {
    #[error("unit {0} is not one of the observing player's units in this frame")]
    UnknownUnit(UnitId),
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Names, cardinalities and neighbourhoods of a perspective's features.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Categorical feature names.
    pub names: Vec<String>,
    /// Number of values of each categorical feature.
    pub cards: Vec<u8>,
    /// Neighbourhood of each categorical feature (for the CN distance).
    pub neighbourhoods: Vec<Neighbourhood>,
    /// Human-readable name of each value of each categorical feature (`s3`, `ring2`,
    /// `-`, `medium`, `pp`, `empty`…), for printing learned models.
    pub value_names: Vec<Vec<String>>,
    /// Metric feature names.
    pub metric_names: Vec<String>,
}

/// Per-slot metric feature names.
const SLOT_METRIC: [&str; 7] = ["present", "dx", "dy", "dist", "health", "dvx", "dvy"];

impl Layout {
    /// The layout for `cfg` on a map with these named regions: the features of the
    /// calculi that are on, in the order of [`calculi::ALL`] within each scope.
    pub fn new(cfg: &Config, regions: &[Region]) -> Layout {
        let mut l = Layout {
            names: Vec::new(),
            cards: Vec::new(),
            neighbourhoods: Vec::new(),
            value_names: Vec::new(),
            metric_names: Vec::new(),
        };
        let on = cfg.calculi;
        let slots = (0..cfg.k_enemies)
            .map(|i| (format!("enemy{i}"), true))
            .chain((0..cfg.k_allies).map(|i| (format!("ally{i}"), false)));
        for (slot, enemy) in slots {
            for c in on.slot(enemy) {
                c.features(cfg, &mut Columns::slot(&mut l, &slot));
            }
            for m in SLOT_METRIC {
                l.metric_names.push(format!("{slot}.{m}"));
            }
        }
        for c in on.of_scope(Scope::Unit) {
            c.features(cfg, &mut Columns::whole(&mut l));
        }
        for r in regions {
            let prefix = format!("region.{}", r.name);
            for c in on.of_scope(Scope::Region) {
                c.features(cfg, &mut Columns::within(&mut l, &prefix));
            }
        }
        for c in on.of_scope(Scope::Around) {
            c.features(cfg, &mut Columns::whole(&mut l));
        }
        for m in ["health", "cooldown", "vx", "vy"] {
            l.metric_names.push(format!("own.{m}"));
        }
        for r in regions {
            for m in ["dx", "dy", "inside"] {
                l.metric_names.push(format!("region.{}.{m}", r.name));
            }
        }
        for c in on.iter() {
            c.metric_names(&mut l.metric_names);
        }
        l
    }

    fn push(&mut self, name: String, n: Neighbourhood, values: Vec<String>) {
        debug_assert_eq!(n.len(), values.len(), "{name}");
        self.names.push(name);
        self.cards.push(n.len() as u8);
        self.neighbourhoods.push(n);
        self.value_names.push(values);
    }

    /// Number of categorical features.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no categorical features.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// A perspective as `name=value` pairs (`enemy0.star=s3 enemy0.ring=ring1 …`), for
    /// logs and for reading learned models; values out of range print as numbers.
    pub fn describe(&self, qsr: &[u8]) -> String {
        let mut out = String::new();
        for (i, &v) in qsr.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            let name = self.names.get(i).map_or("?", String::as_str);
            match self.value_names.get(i).and_then(|n| n.get(v as usize)) {
                Some(value) => out.push_str(&format!("{name}={value}")),
                None => out.push_str(&format!("{name}={v}")),
            }
        }
        out
    }

    /// The CN distance over perspectives with this layout.
    pub fn metric(&self) -> TupleMetric {
        TupleMetric::new(&self.neighbourhoods)
    }
}

/// A [`Features`] that adds each feature to a layout: a slot's with the slot's name in
/// front and one more value, `empty`; a region's with the region's name in front.
struct Columns<'a> {
    layout: &'a mut Layout,
    prefix: Option<&'a str>,
    empty: bool,
}

impl<'a> Columns<'a> {
    fn slot(layout: &'a mut Layout, slot: &'a str) -> Self {
        Columns {
            layout,
            prefix: Some(slot),
            empty: true,
        }
    }

    fn within(layout: &'a mut Layout, prefix: &'a str) -> Self {
        Columns {
            layout,
            prefix: Some(prefix),
            empty: false,
        }
    }

    fn whole(layout: &'a mut Layout) -> Self {
        Columns {
            layout,
            prefix: None,
            empty: false,
        }
    }
}

impl Features for Columns<'_> {
    fn feature(
        &mut self,
        name: std::fmt::Arguments<'_>,
        values: usize,
        describe: &dyn Fn() -> (Neighbourhood, Vec<String>),
    ) {
        let (mut n, mut names) = describe();
        debug_assert_eq!(n.len(), values, "{name}");
        if self.empty {
            n = n.with_empty();
            names.push("empty".to_string());
        }
        let name = match self.prefix {
            Some(p) => format!("{p}.{name}"),
            None => name.to_string(),
        };
        self.layout.push(name, n, names);
    }
}

/// A reusable buffer for perspectives: computing one per unit per frame into the same
/// buffer does not allocate once its vectors have grown.
#[derive(Clone, Debug, Default)]
pub struct PerspectiveBuf {
    /// The unit whose perspective this is.
    pub unit: UnitId,
    /// Categorical features, in [`Layout`] order.
    pub qsr: Vec<u8>,
    /// Metric features, in [`Layout::metric_names`] order.
    pub metric: Vec<f32>,
    /// Scratch: (box distance, id, index) of the enemy slot units and the nearest enemy.
    near: Vec<(i32, UnitId, u32)>,
    /// Scratch: the same of the ally slot units.
    near_allies: Vec<(i32, UnitId, u32)>,
    /// The whole team's shields and their maximum (shield points, every living own unit,
    /// this one included) for the `shields` calculus, when the allies given to
    /// [`Perspective::compute_parts`] are only the nearest few (a learner's view); `None`:
    /// the team is this unit and the allies given.
    pub team_shields: Option<(i64, i64)>,
}

impl PerspectiveBuf {
    /// A buffer with room for `qsr` categorical and `metric` metric features and `units`
    /// candidate slot units, so that even its first use does not allocate.
    pub fn with_capacity(qsr: usize, metric: usize, units: usize) -> Self {
        PerspectiveBuf {
            unit: 0,
            qsr: Vec::with_capacity(qsr),
            metric: Vec::with_capacity(metric),
            near: Vec::with_capacity(units),
            near_allies: Vec::with_capacity(units),
            team_shields: None,
        }
    }
}

/// The QSR state of one unit; see the module documentation for the layout.
pub struct Perspective;

impl Perspective {
    /// The perspective of own unit `unit` in `obs`, written into `buf`.
    ///
    /// `cfg` is checked ([`Config::validate`], a few comparisons); enemies count when
    /// visible and alive (hp > 0), allies when alive.
    pub fn compute_into(
        cfg: &Config,
        obs: &Observation,
        unit: UnitId,
        buf: &mut PerspectiveBuf,
    ) -> Result<(), PerspectiveError> {
        let me = obs
            .own_unit(unit)
            .ok_or(PerspectiveError::UnknownUnit(unit))?;
        let enemies = obs.enemies.iter().filter(|e| e.visible && e.hp > 0).count();
        let open = cfg
            .calculi
            .is_on("clearance")
            .then(|| clearance::profile(&obs.map.walk, me.x, me.y));
        Self::compute_parts(
            cfg,
            me,
            &obs.enemies,
            &obs.own,
            enemies,
            &obs.map.regions,
            // Only the enemy and handed frames read them (and the first call computes the
            // map's routes).
            cfg.frame
                .follows_enemy()
                .then(|| obs.map.goal_heading(me))
                .flatten(),
            if cfg.frame == Frame::Handed {
                obs.map.goal_turn(me)
            } else {
                Turn::Straight
            },
            open.as_ref(),
            buf,
        )
    }

    /// The perspective of `me` from its candidate slot units: `enemies` (those visible and
    /// alive count), `allies` (those alive other than `me` count; `me` may be among them),
    /// `enemy_count` visible enemies in all (for the `count` calculus), the map's named
    /// `regions`, the offset `goal` (pixels) to where the unit heads for on its way to its
    /// goal (`MapInfo::goal_heading`: the enemy frame's axis with no enemy in sight), the
    /// side its route turns to next (`MapInfo::goal_turn`: where the handed frame reflects) and
    /// the unit's clearance profile `open` (for the `clearance` calculus,
    /// [`clearance::profile`] on the map's walk grid; without one every sector is `far`).
    /// What [`compute_into`](Self::compute_into) computes from a whole observation; a
    /// learner that kept only the nearest units of each frame gets the same result as
    /// long as it kept at least `k` of each.
    #[allow(clippy::too_many_arguments)]
    pub fn compute_parts(
        cfg: &Config,
        me: &UnitState,
        enemies: &[UnitState],
        allies: &[UnitState],
        enemy_count: usize,
        regions: &[Region],
        goal: Option<(i32, i32)>,
        turn: Turn,
        open: Option<&RayClearances>,
        buf: &mut PerspectiveBuf,
    ) -> Result<(), PerspectiveError> {
        cfg.validate()?;
        buf.unit = me.id;
        buf.qsr.clear();
        buf.metric.clear();
        let my_box = me.bbox();

        // The enemy frame needs the nearest enemy even without enemy slots.
        let need = (cfg.k_enemies as usize).max(cfg.frame.follows_enemy() as usize);
        nearest(
            &mut buf.near,
            &my_box,
            enemies,
            |e| e.visible && e.hp > 0,
            need,
        );
        // The frame of this unit in this frame, from the first enemy slot's unit (the
        // same nearest enemy and goal as `FrameRefs::of`).
        let axis = FrameRefs {
            enemy: buf.near.first().map(|&(_, _, i)| {
                let e = &enemies[i as usize];
                (e.x - me.x, e.y - me.y)
            }),
            facing: me.angle,
            goal: if cfg.frame.follows_enemy() {
                goal
            } else {
                None
            },
            turn,
        }
        .axis(cfg.frame);
        let k = (cfg.k_enemies as usize).min(buf.near.len());
        let (enemy_slots, qsr, metric) = (&buf.near[..k], &mut buf.qsr, &mut buf.metric);
        slots(
            cfg,
            &axis,
            me,
            &my_box,
            enemies,
            enemy_slots,
            cfg.k_enemies,
            true,
            qsr,
            metric,
        );
        nearest(
            &mut buf.near_allies,
            &my_box,
            allies,
            |a| a.id != me.id && a.hp > 0,
            cfg.k_allies as usize,
        );
        let near = &buf.near_allies;
        slots(
            cfg,
            &axis,
            me,
            &my_box,
            allies,
            near,
            cfg.k_allies,
            false,
            qsr,
            metric,
        );

        let own = Own {
            axis: &axis,
            me,
            my_box,
            enemies,
            enemy_slots,
            allies,
            enemy_count,
            team_shields: buf.team_shields,
            open,
        };
        let on = cfg.calculi;
        for c in on.of_scope(Scope::Unit) {
            c.own(cfg, &own, qsr);
        }
        for r in regions {
            for c in on.of_scope(Scope::Region) {
                c.region(cfg, &own, r, qsr);
            }
        }
        for c in on.of_scope(Scope::Around) {
            c.own(cfg, &own, qsr);
        }
        metric.extend_from_slice(&[
            me.health_fraction() as f32,
            me.cooldown as f32,
            me.vx as f32,
            me.vy as f32,
        ]);
        for r in regions {
            let (cx, cy) = r.rect.centre();
            metric.extend_from_slice(&[
                (cx - me.x) as f32,
                (cy - me.y) as f32,
                if r.rect.contains(me.x, me.y) {
                    1.0
                } else {
                    0.0
                },
            ]);
        }
        for c in on.iter() {
            c.metric(&own, metric);
        }
        Ok(())
    }

    /// The perspective in a fresh buffer.
    pub fn compute(
        cfg: &Config,
        obs: &Observation,
        unit: UnitId,
    ) -> Result<PerspectiveBuf, PerspectiveError> {
        let mut b = PerspectiveBuf::default();
        Self::compute_into(cfg, obs, unit, &mut b)?;
        Ok(b)
    }
}

/// Leaves in `near` the (up to) k units of `pool` passing `keep` nearest to `my_box`,
/// ordered by (box distance, id), with their index in `pool`.
fn nearest(
    near: &mut Vec<(i32, UnitId, u32)>,
    my_box: &Rect,
    pool: &[UnitState],
    keep: impl Fn(&UnitState) -> bool,
    k: usize,
) {
    near.clear();
    if k == 0 {
        return;
    }
    for (i, u) in pool.iter().enumerate() {
        if keep(u) {
            near.push((box_distance(my_box, &u.bbox()), u.id, i as u32));
        }
    }
    if near.len() > k {
        near.select_nth_unstable_by_key(k - 1, |&(d, id, _)| (d, id));
        near.truncate(k);
    }
    near.sort_unstable_by_key(|&(d, id, _)| (d, id));
}

/// Pushes the k slots' features for the units listed in `near` (indices into `pool`),
/// then empty slots.
#[allow(clippy::too_many_arguments)]
fn slots(
    cfg: &Config,
    axis: &Axis,
    me: &UnitState,
    my_box: &Rect,
    pool: &[UnitState],
    near: &[(i32, UnitId, u32)],
    k: u8,
    enemy: bool,
    qsr: &mut Vec<u8>,
    metric: &mut Vec<f32>,
) {
    for s in 0..k as usize {
        match near.get(s) {
            Some(&(_, _, i)) => {
                pair_features(cfg, axis, me, my_box, &pool[i as usize], enemy, qsr, metric)
            }
            None => empty_slot(cfg, enemy, qsr, metric),
        }
    }
}

/// The (minimum, maximum) range in pixels between boxes of `attacker`'s weapon against a
/// unit of type `target`, `None` if it has none that hits it (no weapon, or a ground-only
/// weapon against a flyer). Simplification: the base range, no range upgrades (the
/// benchmark maps give none).
pub fn weapon_range(attacker: UnitType, target: UnitType) -> Option<(i32, i32)> {
    let w = attacker.data().weapon_against(target.data())?;
    Some((w.min_range, w.max_range))
}

/// The relations of `o` from `me`'s point of view (directions in the frame `axis`).
#[allow(clippy::too_many_arguments)]
fn pair_features(
    cfg: &Config,
    axis: &Axis,
    me: &UnitState,
    my_box: &Rect,
    o: &UnitState,
    enemy: bool,
    qsr: &mut Vec<u8>,
    metric: &mut Vec<f32>,
) {
    let (dx, dy) = (o.x - me.x, o.y - me.y);
    let dist = box_distance(my_box, &o.bbox());
    let p = Pair {
        axis,
        me,
        other: o,
        enemy,
        dx,
        dy,
        dist,
    };
    for c in cfg.calculi.slot(enemy) {
        c.pair(cfg, &p, qsr);
    }
    metric.extend_from_slice(&[
        1.0,
        dx as f32,
        dy as f32,
        dist as f32,
        o.health_fraction() as f32,
        (o.vx - me.vx) as f32,
        (o.vy - me.vy) as f32,
    ]);
}

/// An empty slot: every feature's last value (its number of relation values); metric all
/// zero.
fn empty_slot(cfg: &Config, enemy: bool, qsr: &mut Vec<u8>, metric: &mut Vec<f32>) {
    for c in cfg.calculi.slot(enemy) {
        c.features(cfg, &mut EmptyValues(qsr));
    }
    metric.extend_from_slice(&[0.0; SLOT_METRIC.len()]);
}
