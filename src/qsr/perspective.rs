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

use super::clearance::{self, ClearanceConfig, RayClearances};
use super::config::{Config, ConfigError};
use super::danger::DangerConfig;
use super::frame::{Axis, Frame, FrameRefs};
use super::health_cmp::{self, HealthCmpConfig};
use super::neighbourhood::{Neighbourhood, TupleMetric};
use super::qtc::{self, QtcVariant};
use super::rcc::Rcc5;
use super::reach::{self, ReachConfig};
use super::timing::TimingConfig;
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

/// Values of the enemy-count feature: 0, 1, 2, 3, 4 or more.
const COUNT_VALUES: usize = 5;

/// Per-slot metric feature names.
const SLOT_METRIC: [&str; 7] = ["present", "dx", "dy", "dist", "health", "dvx", "dvy"];

impl Layout {
    /// The layout for `cfg` on a map with these named regions.
    pub fn new(cfg: &Config, regions: &[Region]) -> Layout {
        let mut l = Layout {
            names: Vec::new(),
            cards: Vec::new(),
            neighbourhoods: Vec::new(),
            value_names: Vec::new(),
            metric_names: Vec::new(),
        };
        let empty = |mut v: Vec<String>| {
            v.push("empty".to_string());
            v
        };
        let signs = || vec!["-".to_string(), "0".to_string(), "+".to_string()];
        let star_names: Vec<String> = (0..cfg.star.cardinality() as u8)
            .map(|r| cfg.star.relation_name(r))
            .collect();
        let ring_names: Vec<String> = (0..cfg.ring.count).map(|r| format!("ring{r}")).collect();
        let health_names: Vec<String> = (0..cfg.health.cardinality() as u8)
            .map(|h| cfg.health.name(h))
            .collect();
        let c = &cfg.calculi;
        let comp = qtc::component_neighbourhood().with_empty();
        let slots = (0..cfg.k_enemies)
            .map(|i| (format!("enemy{i}"), true))
            .chain((0..cfg.k_allies).map(|i| (format!("ally{i}"), false)));
        for (slot, is_enemy) in slots {
            if c.star {
                let n = cfg.star.neighbourhood().with_empty();
                l.push(&slot, "star", n, empty(star_names.clone()));
            }
            if c.ring {
                let n = cfg.ring.neighbourhood().with_empty();
                l.push(&slot, "ring", n, empty(ring_names.clone()));
            }
            if c.qtc {
                l.push(&slot, "qtc_q1", comp.clone(), empty(signs()));
                l.push(&slot, "qtc_q2", comp.clone(), empty(signs()));
                if cfg.qtc.speed {
                    l.push(&slot, "qtc_q3", comp.clone(), empty(signs()));
                }
                match cfg.qtc.variant {
                    QtcVariant::B => {}
                    QtcVariant::C => {
                        l.push(&slot, "qtc_q4", comp.clone(), empty(signs()));
                        l.push(&slot, "qtc_q5", comp.clone(), empty(signs()));
                    }
                    QtcVariant::Bc => {
                        // −, 0, +, "far" (no left/right beyond the BC distance), empty.
                        let far =
                            Neighbourhood::from_edges(4, &[(0, 1), (1, 2), (0, 3), (1, 3), (2, 3)])
                                .with_empty();
                        let names = || {
                            let mut v = signs();
                            v.push("far".to_string());
                            empty(v)
                        };
                        l.push(&slot, "qtc_q4", far.clone(), names());
                        l.push(&slot, "qtc_q5", far, names());
                    }
                }
            }
            if c.health {
                let n = cfg.health.neighbourhood().with_empty();
                l.push(&slot, "health", n, empty(health_names.clone()));
            }
            if c.reach && is_enemy {
                let n = ReachConfig::neighbourhood().with_empty();
                l.push(&slot, "my_reach", n.clone(), empty(ReachConfig::names()));
                l.push(&slot, "its_reach", n, empty(ReachConfig::names()));
            }
            if c.health_cmp && !is_enemy {
                let n = HealthCmpConfig::neighbourhood().with_empty();
                l.push(&slot, "health_cmp", n, empty(HealthCmpConfig::names()));
            }
            if c.threat && is_enemy {
                let n = super::threat_class::neighbourhood().with_empty();
                l.push(&slot, "threat", n, empty(super::threat_class::names()));
            }
            if c.aim && is_enemy {
                let n = super::aim::neighbourhood().with_empty();
                l.push(&slot, "aim", n, empty(super::aim::names()));
            }
            for m in SLOT_METRIC {
                l.metric_names.push(format!("{slot}.{m}"));
            }
        }
        if c.own_health {
            l.push("own", "health", cfg.health.neighbourhood(), health_names);
        }
        if c.weapon {
            let names = vec!["ready".to_string(), "cooling".to_string()];
            l.push("own", "weapon", Neighbourhood::path(2), names);
        }
        if c.timing {
            l.push(
                "own",
                "timing",
                TimingConfig::neighbourhood(),
                TimingConfig::names(),
            );
        }
        if c.shields {
            let n = cfg.shields.neighbourhood();
            l.push("own", "shields", n.clone(), cfg.shields.names());
            l.push("team", "shields", n, cfg.shields.names());
        }
        if c.regions || c.landmarks {
            let names: Vec<String> = Rcc5::ALL.iter().map(|r| r.label().to_string()).collect();
            let lm_rings: Vec<String> = (0..cfg.landmark.ring.count)
                .map(|r| format!("ring{r}"))
                .collect();
            for r in regions {
                let prefix = format!("region.{}", r.name);
                if c.regions {
                    l.push(&prefix, "rcc5", Rcc5::neighbourhood(), names.clone());
                }
                if c.landmarks {
                    l.push(
                        &prefix,
                        "star",
                        cfg.star.neighbourhood(),
                        star_names.clone(),
                    );
                    l.push(
                        &prefix,
                        "ring",
                        cfg.landmark.ring.neighbourhood(),
                        lm_rings.clone(),
                    );
                }
            }
        }
        if c.count {
            let names = ["0", "1", "2", "3", "4+"].map(String::from).to_vec();
            l.push("own", "enemies", Neighbourhood::path(COUNT_VALUES), names);
        }
        if c.motion {
            l.push(
                "own",
                "motion",
                cfg.star.neighbourhood(),
                star_names.clone(),
            );
        }
        if c.clearance {
            for s in 0..cfg.star.sectors() {
                let n = ClearanceConfig::neighbourhood();
                l.push("clear", &format!("s{s}"), n, ClearanceConfig::names());
            }
        }
        if c.danger {
            for s in 0..cfg.star.sectors().min(super::danger::MAX_SECTORS) {
                let n = DangerConfig::neighbourhood();
                l.push("danger", &format!("s{s}"), n, DangerConfig::names());
            }
        }
        for m in ["health", "cooldown", "vx", "vy"] {
            l.metric_names.push(format!("own.{m}"));
        }
        for r in regions {
            for m in ["dx", "dy", "inside"] {
                l.metric_names.push(format!("region.{}.{m}", r.name));
            }
        }
        if c.count {
            l.metric_names.push("own.enemies".to_string());
        }
        l
    }

    fn push(&mut self, prefix: &str, name: &str, n: Neighbourhood, values: Vec<String>) {
        debug_assert_eq!(n.len(), values.len(), "{prefix}.{name}");
        self.names.push(format!("{prefix}.{name}"));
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
    /// Scratch: (box distance, id, index) of candidate slot units.
    near: Vec<(i32, UnitId, u32)>,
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
            .clearance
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
        let k = cfg.k_enemies as usize;
        slots(cfg, &axis, me, &my_box, enemies, buf, k, true);
        // Danger per sector from the enemy slot units (pushed after the clearance).
        let mut danger = [0u8; super::danger::MAX_SECTORS];
        let sectors = cfg.star.sectors().min(danger.len());
        if cfg.calculi.danger {
            let threats = || {
                buf.near
                    .iter()
                    .take(k)
                    .map(|&(_, _, i)| &enemies[i as usize])
            };
            for (s, d) in danger.iter_mut().enumerate().take(sectors) {
                *d = cfg.danger.of(me, threats(), &cfg.star, &axis, s);
            }
        }
        nearest(
            &mut buf.near,
            &my_box,
            allies,
            |a| a.id != me.id && a.hp > 0,
            cfg.k_allies as usize,
        );
        let k = cfg.k_allies as usize;
        slots(cfg, &axis, me, &my_box, allies, buf, k, false);

        let c = &cfg.calculi;
        let max = me.unit_type.data().max_health();
        if c.own_health {
            buf.qsr.push(cfg.health.of(me.health(), max));
        }
        if c.weapon {
            buf.qsr.push(if me.weapon_ready() { 0 } else { 1 });
        }
        if c.timing {
            buf.qsr.push(cfg.timing.of(me.cooldown));
        }
        if c.shields {
            let max = me.unit_type.data().shields as i64;
            buf.qsr.push(cfg.shields.of(me.shields as i64, max));
            // The team: the whole team when the caller knows it (a learner's view keeps
            // only the nearest allies), else this unit and the other living allies given
            // (all of them from an observation).
            let (now, max) = buf
                .team_shields
                .unwrap_or_else(|| super::shields::team_shields(me, allies));
            buf.qsr.push(cfg.shields.of(now, max));
        }
        if c.regions || c.landmarks {
            for r in regions {
                if c.regions {
                    buf.qsr.push(Rcc5::between_rects(&my_box, &r.rect) as u8);
                }
                if c.landmarks {
                    let (px, py) = r.rect.centre();
                    let (s, g) = cfg.landmark.of(&cfg.star, &axis, me.x, me.y, px, py);
                    buf.qsr.push(s);
                    buf.qsr.push(g);
                }
            }
        }
        if c.count {
            buf.qsr.push(enemy_count.min(COUNT_VALUES - 1) as u8);
        }
        if c.motion {
            let moving = me.vx.hypot(me.vy) > cfg.qtc.threshold.max(1e-9);
            buf.qsr.push(if moving {
                axis.star_f64(&cfg.star, me.vx, me.vy)
            } else {
                cfg.star.same()
            });
        }
        if c.clearance {
            for s in 0..cfg.star.sectors() {
                buf.qsr.push(match open {
                    Some(p) => cfg.clearance.of(p, &cfg.star, &axis, s),
                    None => (clearance::VALUES - 1) as u8,
                });
            }
        }
        if c.danger {
            buf.qsr.extend_from_slice(&danger[..sectors]);
        }
        buf.metric.extend_from_slice(&[
            me.health_fraction() as f32,
            me.cooldown as f32,
            me.vx as f32,
            me.vy as f32,
        ]);
        for r in regions {
            let (cx, cy) = r.rect.centre();
            buf.metric.extend_from_slice(&[
                (cx - me.x) as f32,
                (cy - me.y) as f32,
                if r.rect.contains(me.x, me.y) {
                    1.0
                } else {
                    0.0
                },
            ]);
        }
        if c.count {
            buf.metric.push(enemy_count as f32);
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

/// Pushes the k slots' features for the units listed in `buf.near`, then empty slots.
#[allow(clippy::too_many_arguments)]
fn slots(
    cfg: &Config,
    axis: &Axis,
    me: &UnitState,
    my_box: &Rect,
    pool: &[UnitState],
    buf: &mut PerspectiveBuf,
    k: usize,
    is_enemy: bool,
) {
    for s in 0..k {
        match buf.near.get(s) {
            Some(&(_, _, i)) => pair_features(
                cfg,
                axis,
                me,
                my_box,
                &pool[i as usize],
                is_enemy,
                &mut buf.qsr,
                &mut buf.metric,
            ),
            None => empty_slot(cfg, is_enemy, &mut buf.qsr, &mut buf.metric),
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
    is_enemy: bool,
    qsr: &mut Vec<u8>,
    metric: &mut Vec<f32>,
) {
    let c = &cfg.calculi;
    let (dx, dy) = (o.x - me.x, o.y - me.y);
    let o_box = o.bbox();
    let dist = box_distance(my_box, &o_box);
    if c.star {
        qsr.push(axis.star(&cfg.star, dx, dy));
    }
    if c.ring {
        qsr.push(cfg.ring.of_distance(dist));
    }
    if c.qtc {
        // Previous positions from this frame's velocities; y negated (screen → y up).
        let k1 = [me.x as f64, -(me.y as f64)];
        let k0 = [k1[0] - me.vx, k1[1] + me.vy];
        let l1 = [o.x as f64, -(o.y as f64)];
        let l0 = [l1[0] - o.vx, l1[1] + o.vy];
        let q = cfg.qtc.threshold;
        let s = qtc::qtc_c(k0, k1, l0, l1, q);
        qsr.push((s[0] + 1) as u8);
        qsr.push((s[1] + 1) as u8);
        if cfg.qtc.speed {
            let moves = |u: &UnitState| {
                let v = u.vx.hypot(u.vy);
                v > q && v > 0.0
            };
            let q3 = qtc::speed_component(
                moves(me),
                moves(o),
                me.unit_type.data().top_speed(),
                o.unit_type.data().top_speed(),
            );
            qsr.push((q3 + 1) as u8);
        }
        // Left and right swap in a reflected frame, as its sectors do.
        let side = |q: i8| (if axis.is_reflected() { -q } else { q } + 1) as u8;
        match cfg.qtc.variant {
            QtcVariant::B => {}
            QtcVariant::C => {
                qsr.push(side(s[2]));
                qsr.push(side(s[3]));
            }
            QtcVariant::Bc => {
                if dist as i64 <= cfg.qtc.bc_distance as i64 {
                    qsr.push(side(s[2]));
                    qsr.push(side(s[3]));
                } else {
                    qsr.push(3);
                    qsr.push(3);
                }
            }
        }
    }
    if c.health {
        qsr.push(cfg.health.of(o.health(), o.unit_type.data().max_health()));
    }
    if c.reach && is_enemy {
        qsr.push(cfg.reach.of(dist, weapon_range(me.unit_type, o.unit_type)));
        qsr.push(cfg.reach.of(dist, weapon_range(o.unit_type, me.unit_type)));
    }
    if c.health_cmp && !is_enemy {
        qsr.push(cfg.health_cmp.of(
            me.health(),
            me.unit_type.data().max_health(),
            o.health(),
            o.unit_type.data().max_health(),
        ));
    }
    if c.threat && is_enemy {
        qsr.push(super::threat_class::of(me.unit_type, o.unit_type));
    }
    if c.aim && is_enemy {
        qsr.push(super::aim::of(me.id, o));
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

/// An empty slot: every feature's last value; metric all zero.
fn empty_slot(cfg: &Config, is_enemy: bool, qsr: &mut Vec<u8>, metric: &mut Vec<f32>) {
    let c = &cfg.calculi;
    if c.star {
        qsr.push(cfg.star.cardinality() as u8);
    }
    if c.ring {
        qsr.push(cfg.ring.cardinality() as u8);
    }
    if c.qtc {
        qsr.push(3);
        qsr.push(3);
        if cfg.qtc.speed {
            qsr.push(3);
        }
        match cfg.qtc.variant {
            QtcVariant::B => {}
            QtcVariant::C => {
                qsr.push(3);
                qsr.push(3);
            }
            QtcVariant::Bc => {
                qsr.push(4);
                qsr.push(4);
            }
        }
    }
    if c.health {
        qsr.push(cfg.health.cardinality() as u8);
    }
    if c.reach && is_enemy {
        qsr.push(reach::VALUES as u8);
        qsr.push(reach::VALUES as u8);
    }
    if c.health_cmp && !is_enemy {
        qsr.push(health_cmp::VALUES as u8);
    }
    if c.threat && is_enemy {
        qsr.push(super::threat_class::VALUES as u8);
    }
    if c.aim && is_enemy {
        qsr.push(super::aim::VALUES as u8);
    }
    metric.extend_from_slice(&[0.0; SLOT_METRIC.len()]);
}
