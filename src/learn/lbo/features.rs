//! The state of one own unit in one frame, as features for the learners: `qsr::Perspective`
//! under a `qsr::Config` (QSR codes) or its metric vector, with a temporal window.
//!
//! Two steps, so that the representation search can try a thousand representations
//! without re-reading a trace: [`UnitView::from_obs`] keeps, once per unit and frame, what
//! any perspective of the search domain can read — the unit itself, its nearest visible
//! enemies and nearest allies (at least as many as a `Config` can ask for), the number of
//! visible enemies; [`StateSpec`] then encodes such a view with `Perspective::compute_parts`
//! (the same function that encodes a live observation, so a view gives exactly the
//! perspective of its frame). A temporal window concatenates the encodings of the unit's
//! previous frames.

use crate::game::{MapInfo, Observation, Region, Turn, UnitId, UnitState, UnitType, box_distance};
use crate::qsr::clearance::{self, RayClearances};
use crate::qsr::config::domain;
use crate::qsr::{Config, Layout, Perspective, PerspectiveBuf, StarConfig};
use serde::{Deserialize, Serialize};

/// Most enemies a view keeps (the nearest by box distance): the largest enemy slot count
/// of the search domain.
pub const MAX_ENEMIES: usize = domain::K_ENEMIES.1 as usize;
/// Most allies a view keeps (the nearest by box distance): the largest ally slot count.
pub const MAX_ALLIES: usize = domain::K_ALLIES.1 as usize;
/// Longest temporal window (previous states concatenated).
pub const MAX_WINDOW: usize = 5;

/// A unit as a perspective reads it (position, velocity, health, cooldown), compact and
/// `Copy`, with its offset and box distance from the viewing unit (for hand-made policies).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Whether this slot holds a unit.
    pub present: bool,
    /// Offset of its centre from the viewer's, pixels (y down).
    pub dx: i32,
    pub dy: i32,
    /// BW box distance from the viewer, pixels.
    pub dist: i32,
    pub id: UnitId,
    pub unit_type: UnitType,
    pub player: u8,
    /// Centre, pixels.
    pub x: i32,
    pub y: i32,
    /// Velocity, pixels per frame.
    pub vx: f64,
    pub vy: f64,
    /// Facing, radians (the facing frame's axis).
    pub angle: f64,
    pub hp: i32,
    pub shields: i32,
    /// Frames until the ground weapon is ready (0 = ready).
    pub cooldown: i32,
    /// The unit its order is aimed at, if any (the `aim` calculus).
    pub order_target: Option<UnitId>,
}

impl Default for Body {
    fn default() -> Self {
        let u = UnitState::new(0, UnitType::TerranMarine, 0, 0, 0);
        Body {
            present: false,
            ..Body::seen_from(&u, &u)
        }
    }
}

impl Body {
    /// Unit `u` as seen from `viewer`.
    pub fn seen_from(viewer: &UnitState, u: &UnitState) -> Self {
        Body {
            present: true,
            dx: u.x - viewer.x,
            dy: u.y - viewer.y,
            dist: box_distance(&viewer.bbox(), &u.bbox()),
            id: u.id,
            unit_type: u.unit_type,
            player: u.player,
            x: u.x,
            y: u.y,
            vx: u.vx,
            vy: u.vy,
            angle: u.angle,
            hp: u.hp,
            shields: u.shields,
            cooldown: u.cooldown,
            order_target: u.order_target,
        }
    }

    /// The unit state again (visible, idle with its order target; what a perspective does
    /// not read is default).
    pub fn state(&self) -> UnitState {
        let mut u = UnitState::new(self.id, self.unit_type, self.player, self.x, self.y);
        u.vx = self.vx;
        u.vy = self.vy;
        u.angle = self.angle;
        u.hp = self.hp;
        u.shields = self.shields;
        u.cooldown = self.cooldown;
        u.order_target = self.order_target;
        u
    }

    /// Hit points plus shields as a fraction of the maximum, 0..=1.
    pub fn health_fraction(&self) -> f32 {
        let max = self.unit_type.data().max_health();
        if max <= 0 {
            0.0
        } else {
            ((self.hp + self.shields) as f32 / max as f32).clamp(0.0, 1.0)
        }
    }
}

/// What one own unit sees in one frame, as far as any representation of the search needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitView {
    pub me: Body,
    /// Own hit points plus shields as a fraction of the maximum, 0..=1.
    pub health: f32,
    /// Own frames until the ground weapon is ready (0 = ready).
    pub cooldown: i32,
    /// The nearest visible living enemies by (box distance, id), nearest first.
    pub enemies: [Body; MAX_ENEMIES],
    pub n_enemies: u8,
    /// The nearest living other own units by (box distance, id), nearest first.
    pub allies: [Body; MAX_ALLIES],
    pub n_allies: u8,
    /// Visible living enemies in all.
    pub enemy_count: u16,
    /// Shields of the whole team (every living own unit, this one included) and their
    /// maximum, shield points: the `shields` calculus's team, which the nearest allies
    /// alone miss once a team has more units than a view keeps.
    pub team_shields: i32,
    pub team_shields_max: i32,
    /// The unit's clearance profile on the map's walk grid (`qsr::clearance`).
    pub clearance: RayClearances,
    /// Offset (pixels) to where the unit heads for on its way to its goal region
    /// (`MapInfo::goal_heading`), `None` on a map without one: the enemy frame's axis
    /// while no enemy is in sight.
    pub goal: Option<(i32, i32)>,
    /// The side the unit's route to its goal turns to next (`MapInfo::goal_turn`): where
    /// the handed frame reflects.
    pub turn: Turn,
}

/// Keeps the `N` units of `units` passing `keep` nearest to `me` by (box distance, id).
fn nearest<const N: usize>(
    me: &UnitState,
    units: &[UnitState],
    keep: impl Fn(&UnitState) -> bool,
) -> ([Body; N], u8) {
    let my_box = me.bbox();
    let mut best: [(i32, u32, usize); N] = [(i32::MAX, u32::MAX, usize::MAX); N];
    let mut n = 0;
    for (i, u) in units.iter().enumerate() {
        if !keep(u) {
            continue;
        }
        let key = (box_distance(&my_box, &u.bbox()), u.id);
        if n == N && key >= (best[N - 1].0, best[N - 1].1) {
            continue;
        }
        let mut j = n.min(N - 1);
        n = (n + 1).min(N);
        while j > 0 && key < (best[j - 1].0, best[j - 1].1) {
            best[j] = best[j - 1];
            j -= 1;
        }
        best[j] = (key.0, key.1, i);
    }
    let mut out = [Body::default(); N];
    for (o, b) in out.iter_mut().zip(&best[..n]) {
        *o = Body::seen_from(me, &units[b.2]);
    }
    (out, n as u8)
}

impl UnitView {
    /// The view of own unit `me` in observation `obs` (no allocation).
    pub fn from_obs(obs: &Observation, me: &UnitState) -> Self {
        Self::from_obs_on(&obs.map, obs, me)
    }

    /// The view of own unit `me` in observation `obs` on `map` (a trace's observations
    /// carry no map: its header does).
    pub fn from_obs_on(map: &MapInfo, obs: &Observation, me: &UnitState) -> Self {
        let (enemies, n_enemies) =
            nearest::<MAX_ENEMIES>(me, &obs.enemies, |e| e.visible && e.hp > 0);
        let (allies, n_allies) = nearest::<MAX_ALLIES>(me, &obs.own, |a| a.id != me.id && a.hp > 0);
        let team = crate::qsr::shields::team_shields(me, &obs.own);
        UnitView {
            me: Body::seen_from(me, me),
            health: me.health_fraction() as f32,
            cooldown: me.cooldown.max(0),
            enemies,
            n_enemies,
            allies,
            n_allies,
            enemy_count: obs
                .enemies
                .iter()
                .filter(|u| u.visible && u.hp > 0)
                .count()
                .min(u16::MAX as usize) as u16,
            team_shields: team.0 as i32,
            team_shields_max: team.1 as i32,
            clearance: clearance::profile(&map.walk, me.x, me.y),
            goal: map.goal_heading(me),
            turn: map.goal_turn(me),
        }
    }

    /// The perspective of this view under `cfg` (with the map's `regions`) into `buf`.
    pub fn perspective(&self, cfg: &Config, regions: &[Region], buf: &mut PerspectiveBuf) {
        let me = self.me.state();
        let enemies: [UnitState; MAX_ENEMIES] = std::array::from_fn(|i| self.enemies[i].state());
        let allies: [UnitState; MAX_ALLIES] = std::array::from_fn(|i| self.allies[i].state());
        buf.team_shields = Some((self.team_shields as i64, self.team_shields_max as i64));
        // The config is validated with the model or the candidate; a bad one gives no features.
        if Perspective::compute_parts(
            cfg,
            &me,
            &enemies[..self.n_enemies as usize],
            &allies[..self.n_allies as usize],
            self.enemy_count as usize,
            regions,
            self.goal,
            self.turn,
            Some(&self.clearance),
            buf,
        )
        .is_err()
        {
            buf.qsr.clear();
            buf.metric.clear();
        }
    }
}

/// Star sector of offset (dx, dy): m equal sectors, sector 0 starting at east, growing
/// clockwise on screen (y down); (0, 0) is "same point" = m. (`qsr::StarConfig`'s.)
#[inline]
pub fn star_sector(m: u8, dx: i32, dy: i32) -> u8 {
    StarConfig::Sectors(m).relation(dx, dy)
}

/// How the state is represented: the parameters the representation search explores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// QSR (the perspective's categorical codes) or metric (its numbers).
    pub kind: ReprKind,
    /// The QSR granularity and the slots; a metric representation reads only the slot
    /// counts and whether the enemy count is on.
    pub qsr: Config,
    /// Previous states concatenated (0..=5).
    pub window: u8,
    /// The map's named regions (RCC5 and region offsets), from the traces.
    #[serde(default)]
    pub regions: Vec<Region>,
}

/// QSR or metric features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReprKind {
    Qsr,
    Metric,
}

impl std::fmt::Display for ReprKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ReprKind::Qsr => "qsr",
            ReprKind::Metric => "metric",
        })
    }
}

/// One feature: its name and its number of values (0 = numeric).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Feature {
    pub name: String,
    pub card: u16,
}

impl Default for StateSpec {
    /// `qsr::Config::default()` (star 8, rings 64 px × 5, QTC_B, five health bins, 2 enemy
    /// and 1 ally slots, every calculus but the enemy count) with the own-motion calculus on
    /// (it lifts kiting C4.5 R_K from 0.45 to 0.63, docs/experiments/qsr-vs-metric.md), no window, no regions.
    fn default() -> Self {
        let mut qsr = Config::default();
        qsr.calculi.set("motion", true);
        StateSpec {
            kind: ReprKind::Qsr,
            qsr,
            window: 0,
            regions: Vec::new(),
        }
    }
}

impl StateSpec {
    /// The default metric representation.
    pub fn metric() -> Self {
        StateSpec {
            kind: ReprKind::Metric,
            ..StateSpec::default()
        }
    }

    /// Checks the parameters; the error names the offending one.
    pub fn validate(&self) -> Result<(), String> {
        self.qsr.validate().map_err(|e| e.to_string())?;
        if self.qsr.k_enemies as usize > MAX_ENEMIES {
            return Err(format!(
                "state k_enemies = {}: at most {MAX_ENEMIES}",
                self.qsr.k_enemies
            ));
        }
        if self.qsr.k_allies as usize > MAX_ALLIES {
            return Err(format!(
                "state k_allies = {}: at most {MAX_ALLIES}",
                self.qsr.k_allies
            ));
        }
        if self.window as usize > MAX_WINDOW {
            return Err(format!("state window = {}: must be 0..=5", self.window));
        }
        Ok(())
    }

    /// The perspective's layout (names, cardinalities, value names) for one frame.
    pub fn layout(&self) -> Layout {
        self.qsr.layout(&self.regions)
    }

    /// The features of one frame (before the window).
    pub fn frame_features(&self) -> Vec<Feature> {
        let l = self.layout();
        match self.kind {
            ReprKind::Qsr => l
                .names
                .into_iter()
                .zip(l.cards)
                .map(|(name, card)| Feature {
                    name,
                    card: card as u16,
                })
                .collect(),
            ReprKind::Metric => l
                .metric_names
                .into_iter()
                .map(|name| Feature { name, card: 0 })
                .collect(),
        }
    }

    /// All features, the window's previous frames after the current one (`t-1_…`).
    pub fn features(&self) -> Vec<Feature> {
        let frame = self.frame_features();
        let mut v = Vec::with_capacity(frame.len() * (self.window as usize + 1));
        for w in 0..=self.window {
            for f in &frame {
                let name = if w == 0 {
                    f.name.clone()
                } else {
                    format!("t-{w}_{}", f.name)
                };
                v.push(Feature { name, card: f.card });
            }
        }
        v
    }

    /// Number of features of one frame.
    pub fn frame_width(&self) -> usize {
        let l = self.layout();
        match self.kind {
            ReprKind::Qsr => l.names.len(),
            ReprKind::Metric => l.metric_names.len(),
        }
    }

    /// Number of features including the window.
    pub fn width(&self) -> usize {
        self.frame_width() * (self.window as usize + 1)
    }

    /// Representation complexity in bits: log2 of the number of possible states (QSR),
    /// or 8 bits per number (metric) — what the search's L2 penalty is applied to.
    pub fn complexity_bits(&self) -> f64 {
        self.features()
            .iter()
            .map(|f| {
                if f.card == 0 {
                    8.0
                } else {
                    (f.card as f64).log2()
                }
            })
            .sum()
    }

    /// A perspective buffer large enough for this representation (its first use does not
    /// allocate).
    pub fn buffer(&self) -> PerspectiveBuf {
        let l = self.layout();
        PerspectiveBuf::with_capacity(
            l.names.len(),
            l.metric_names.len(),
            MAX_ENEMIES.max(MAX_ALLIES),
        )
    }

    /// Encodes a unit's state with its window into `out` (length [`width`](Self::width)),
    /// through `buf`: `history[0]` is the current frame, `history[w]` w frames earlier; a
    /// missing earlier frame repeats the earliest one known. No allocation once `buf` has
    /// grown (see [`buffer`](Self::buffer)).
    pub fn encode_with(&self, history: &[&UnitView], buf: &mut PerspectiveBuf, out: &mut [f32]) {
        self.encode_on(history, &self.regions, buf, out);
    }

    /// [`encode_with`](Self::encode_with) against `regions` instead of the spec's own: the
    /// learned agent on another map passes that map's regions bound by name
    /// ([`bind_regions`](Self::bind_regions)). `regions` must be as many as the spec's.
    pub fn encode_on(
        &self,
        history: &[&UnitView],
        regions: &[Region],
        buf: &mut PerspectiveBuf,
        out: &mut [f32],
    ) {
        debug_assert_eq!(regions.len(), self.regions.len());
        let fw = out.len() / (self.window as usize + 1);
        for w in 0..=self.window as usize {
            let v = history[w.min(history.len() - 1)];
            v.perspective(&self.qsr, regions, buf);
            let dst = &mut out[w * fw..(w + 1) * fw];
            match self.kind {
                ReprKind::Qsr => {
                    for (d, &q) in dst.iter_mut().zip(&buf.qsr) {
                        *d = q as f32;
                    }
                }
                ReprKind::Metric => dst.copy_from_slice(&buf.metric[..fw]),
            }
        }
    }

    /// The spec's regions as found on map `live` by name, in the spec's order: a model's
    /// RCC5 and landmark features name map annotations ("in `p0_start`", "toward
    /// `corridor_2`"), so on a variant of its training map (rotated, mirrored, resized) they
    /// mean that map's rectangles of the same name. A region the live map lacks keeps the
    /// training map's rectangle (what the model saw). On the training map itself the result
    /// equals [`regions`](Self::regions).
    pub fn bind_regions(&self, live: &[Region]) -> Vec<Region> {
        self.regions
            .iter()
            .map(|r| live.iter().find(|l| l.name == r.name).unwrap_or(r).clone())
            .collect()
    }

    /// [`encode_with`](Self::encode_with) through a fresh buffer.
    pub fn encode(&self, history: &[&UnitView], out: &mut [f32]) {
        self.encode_with(history, &mut self.buffer(), out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, Observation, Rect, UnitType};
    use std::sync::Arc;

    fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
        UnitState::new(id, t, player, x, y)
    }

    #[test]
    fn star_sectors_follow_screen_conventions() {
        assert_eq!(star_sector(8, 10, 0), 0); // east
        assert_eq!(star_sector(8, 0, 10), 2); // south (y down): clockwise
        assert_eq!(star_sector(8, 0, 0), 8);
    }

    /// On a variant map a spec's regions are that map's rectangles of the same name: the
    /// encoding equals the perspective computed on the variant; a name the variant lacks
    /// keeps the training rectangle.
    #[test]
    fn regions_bind_to_the_live_map_by_name() {
        let region = |name: &str, left, top, right, bottom| Region {
            name: name.into(),
            rect: Rect {
                left,
                top,
                right,
                bottom,
            },
        };
        let trained = vec![
            region("safe", 0, 0, 511, 511),
            region("goal", 900, 900, 1000, 1000),
        ];
        let live = vec![
            region("other", 0, 0, 10, 10),
            region("safe", 600, 600, 1000, 1000),
        ];
        let mut cfg = Config::default();
        cfg.calculi.set("regions", true);
        cfg.calculi.set("landmarks", true);
        let spec = StateSpec {
            kind: ReprKind::Qsr,
            qsr: cfg.clone(),
            window: 0,
            regions: trained.clone(),
        };
        let bound = spec.bind_regions(&live);
        assert_eq!(bound, vec![live[1].clone(), trained[1].clone()]);
        assert_eq!(
            spec.bind_regions(&trained),
            trained,
            "the training map: unchanged"
        );

        let me = unit(1, UnitType::ProtossDragoon, 0, 300, 300);
        let mut map = MapInfo::open("variant", 1024, 1024);
        map.regions = bound.clone();
        let obs = Observation {
            frame: 0,
            player: 0,
            map: Arc::new(map),
            own: vec![me.clone()],
            enemies: vec![unit(9, UnitType::ZergHydralisk, 1, 700, 300)],
            score: Default::default(),
        };
        let v = UnitView::from_obs(&obs, &me);
        let want: Vec<f32> = Perspective::compute(&cfg, &obs, me.id)
            .unwrap()
            .qsr
            .iter()
            .map(|&q| q as f32)
            .collect();
        let (mut on, mut own) = (vec![0.0; spec.width()], vec![0.0; spec.width()]);
        spec.encode_on(&[&v], &bound, &mut spec.buffer(), &mut on);
        spec.encode(&[&v], &mut own);
        assert_eq!(on, want);
        assert_ne!(own, want, "the training rectangles describe another place");
    }

    /// A view keeps enough of its frame that every representation of the search domain
    /// encodes it exactly as the whole observation's perspective.
    #[test]
    fn a_view_encodes_as_the_whole_observations_perspective() {
        let me = unit(1, UnitType::TerranVulture, 0, 500, 500);
        let mut enemies = Vec::new();
        for i in 0..9 {
            let mut e = unit(10 + i, UnitType::ZergZergling, 1, 300 + 60 * i as i32, 420);
            e.vx = -3.0 + i as f64 * 0.5;
            e.hp = 10 + 3 * i as i32;
            e.visible = i != 4;
            // After me, after a friend, or after nobody (the `aim` calculus).
            e.order_target = [Some(1), Some(3), None][i as usize % 3];
            enemies.push(e);
        }
        let mut own = vec![me.clone()];
        for i in 0..5 {
            own.push(unit(
                2 + i,
                UnitType::TerranVulture,
                0,
                400 + 50 * i as i32,
                650,
            ));
        }
        let mut map = MapInfo::open("t", 1024, 1024);
        map.regions = vec![Region {
            name: "safe".into(),
            rect: Rect {
                left: 0,
                top: 0,
                right: 512,
                bottom: 512,
            },
        }];
        let obs = Observation {
            frame: 0,
            player: 0,
            map: Arc::new(map),
            own,
            enemies,
            score: Default::default(),
        };
        let v = UnitView::from_obs(&obs, &me);
        assert_eq!(v.enemy_count, 8);
        let mut rng = <rand_pcg::Pcg64Mcg as rand::SeedableRng>::seed_from_u64(5);
        for k in 0..200 {
            let mut cfg = Config::sample(&mut rng);
            // The calculi `sample` never switches, on in turn.
            cfg.calculi.set("threat", k % 3 == 0);
            cfg.calculi.set("aim", k % 2 == 0);
            cfg.calculi.set("danger", k % 5 < 2);
            cfg.k_enemies = cfg.k_enemies.min(MAX_ENEMIES as u8);
            cfg.k_allies = cfg.k_allies.min(MAX_ALLIES as u8);
            let whole = Perspective::compute(&cfg, &obs, me.id).unwrap();
            for kind in [ReprKind::Qsr, ReprKind::Metric] {
                let spec = StateSpec {
                    kind,
                    qsr: cfg.clone(),
                    window: 1,
                    regions: obs.map.regions.clone(),
                };
                let mut out = vec![-1.0; spec.width()];
                spec.encode(&[&v], &mut out);
                let want: Vec<f32> = match kind {
                    ReprKind::Qsr => whole.qsr.iter().map(|&q| q as f32).collect(),
                    ReprKind::Metric => whole.metric.clone(),
                };
                let fw = spec.frame_width();
                assert_eq!(&out[..fw], &want[..], "{cfg:?}");
                assert_eq!(&out[fw..], &want[..], "window repeats the earliest frame");
                let feats = spec.features();
                assert_eq!(feats.len(), out.len());
                for (x, f) in out.iter().zip(&feats) {
                    assert!(f.card == 0 || (*x as u16) < f.card, "{} = {x}", f.name);
                }
            }
        }
        // Own motion: heading east is sector 0; standing still is "same".
        let cfg = Config {
            calculi: crate::qsr::Calculi::only(&["ring", "motion"]),
            ..Config::default()
        };
        let spec = StateSpec {
            qsr: cfg,
            ..StateSpec::default()
        };
        let mut moving = v;
        moving.me.vx = 4.0;
        let mut out = vec![0.0; spec.width()];
        spec.encode(&[&moving], &mut out);
        assert_eq!(out.last(), Some(&0.0));
        spec.encode(&[&v], &mut out);
        assert_eq!(out.last(), Some(&8.0));
        let bad = StateSpec {
            qsr: Config {
                k_enemies: 9,
                ..Config::default()
            },
            ..StateSpec::default()
        };
        assert!(bad.validate().unwrap_err().contains("k_enemies"));
    }
}
