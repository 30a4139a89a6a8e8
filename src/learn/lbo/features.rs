//! The state of one own unit in one frame, as features for the learners.
//!
//! Two steps, so that the representation search can try a thousand representations
//! without re-reading a trace: [`UnitView::from_obs`] extracts, once per unit and frame,
//! the raw geometry a representation can need (offsets, box distances, health, closing
//! speed of the nearest enemies and allies); [`StateSpec`] then encodes such a view as QSR
//! codes (star sector, ring, QTC_B, qualitative health) or as metric numbers. A temporal
//! window concatenates the encodings of the unit's previous frames.
//!
//! The QSR calculi follow `qsr::` conventions: star sector 0 starts at east and sectors
//! grow clockwise on screen (y down), the extra relation "same point" is numbered m; rings
//! are uniform, the last open-ended, measured between unit boxes (BW's box distance) for
//! units and from the centre for points.

use crate::game::{Observation, UnitState, approx_distance, box_distance};
use crate::qsr::{RingConfig, StarConfig};
use serde::{Deserialize, Serialize};

/// Most enemies a view keeps (the nearest by box distance).
pub const MAX_ENEMIES: usize = 4;
/// Most allies a view keeps (the nearest by box distance).
pub const MAX_ALLIES: usize = 2;
/// Longest temporal window (previous states concatenated).
pub const MAX_WINDOW: usize = 5;
/// Box distance (pixels) written for an absent unit in metric features.
pub const ABSENT_DISTANCE: f32 = 4096.0;

/// Another unit seen from the observing unit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Other {
    pub present: bool,
    /// Offset of its centre from ours, pixels (y down).
    pub dx: i32,
    pub dy: i32,
    /// BW box distance, pixels.
    pub dist: i32,
    /// Hit points plus shields as a fraction of their maximum, 0..=1.
    pub health: f32,
    /// Rate at which the distance between the centres shrinks, pixels per frame (> 0:
    /// approaching), from both units' velocities: QTC_B's first relation.
    pub closing: f32,
}

/// The raw geometry of one own unit in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitView {
    /// Own hit points plus shields as a fraction of the maximum, 0..=1.
    pub health: f32,
    /// Frames until the ground weapon is ready (0 = ready).
    pub cooldown: i32,
    /// Visible enemies.
    pub enemy_count: u16,
    /// The nearest visible enemies, nearest first.
    pub enemies: [Other; MAX_ENEMIES],
    /// The nearest other own units, nearest first.
    pub allies: [Other; MAX_ALLIES],
}

fn other(me: &UnitState, u: &UnitState) -> Other {
    let dx = u.x - me.x;
    let dy = u.y - me.y;
    let len = ((dx as f64).powi(2) + (dy as f64).powi(2)).sqrt();
    let closing = if len > 0.0 {
        // d|p|/dt = (p · v_rel) / |p|; shrinking distance means approaching.
        -((dx as f64) * (u.vx - me.vx) + (dy as f64) * (u.vy - me.vy)) / len
    } else {
        0.0
    };
    Other {
        present: true,
        dx,
        dy,
        dist: box_distance(&me.bbox(), &u.bbox()),
        health: u.health_fraction() as f32,
        closing: closing as f32,
    }
}

/// Keeps the `N` nearest of `units` (by box distance, then id, so ties are stable).
fn nearest<const N: usize>(me: &UnitState, units: &[UnitState], skip_self: bool) -> [Other; N] {
    let mut best: [(i32, u32, Other); N] = [(i32::MAX, u32::MAX, Other::default()); N];
    for u in units {
        if (skip_self && u.id == me.id) || !u.visible || u.hp <= 0 {
            continue;
        }
        let o = other(me, u);
        let key = (o.dist, u.id);
        if key >= (best[N - 1].0, best[N - 1].1) {
            continue;
        }
        let mut i = N - 1;
        while i > 0 && key < (best[i - 1].0, best[i - 1].1) {
            best[i] = best[i - 1];
            i -= 1;
        }
        best[i] = (o.dist, u.id, o);
    }
    best.map(|b| b.2)
}

impl UnitView {
    /// The view of own unit `me` in observation `obs` (no allocation).
    pub fn from_obs(obs: &Observation, me: &UnitState) -> Self {
        UnitView {
            health: me.health_fraction() as f32,
            cooldown: me.cooldown.max(0),
            enemy_count: obs
                .enemies
                .iter()
                .filter(|u| u.visible && u.hp > 0)
                .count()
                .min(u16::MAX as usize) as u16,
            enemies: nearest::<MAX_ENEMIES>(me, &obs.enemies, false),
            allies: nearest::<MAX_ALLIES>(me, &obs.own, true),
        }
    }
}

/// Star sector of offset (dx, dy): m equal sectors, sector 0 starting at east, growing
/// clockwise on screen (y down); (0, 0) is "same point" = m. (`qsr::StarConfig`'s.)
#[inline]
pub fn star_sector(m: u8, dx: i32, dy: i32) -> u8 {
    StarConfig::Sectors(m).relation(dx, dy)
}

/// Ring of a distance: uniform rings `width` pixels wide, the last (count − 1) open-ended.
/// (`qsr::RingConfig`'s.)
#[inline]
pub fn ring_of(width: u32, count: u8, d: i32) -> u8 {
    RingConfig { width, count }.of_distance(d)
}

/// Ring of a point around a unit centre (BW's approximate distance).
#[inline]
pub fn ring_to_point(width: u32, count: u8, dx: i32, dy: i32) -> u8 {
    ring_of(width, count, approx_distance(dx, dy))
}

/// Qualitative health: `bins` equal bins of the health fraction, 0 = lowest.
#[inline]
pub fn health_bin(bins: u8, h: f32) -> u8 {
    ((h.clamp(0.0, 1.0) * bins as f32) as u8).min(bins.saturating_sub(1))
}

/// QTC_B's distance relation: 0 approaching, 1 stable, 2 receding (threshold in px/frame).
#[inline]
pub fn qtc_of(threshold: f32, closing: f32) -> u8 {
    if closing > threshold {
        0
    } else if closing < -threshold {
        2
    } else {
        1
    }
}

/// How the state is represented: the parameters the representation search explores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// QSR (categorical codes) or metric (numbers).
    pub kind: ReprKind,
    /// Star calculus: number of equal sectors m (2..=16).
    pub sectors: u8,
    /// Ring width, pixels (≥ 8).
    pub ring_width: u32,
    /// Number of rings (2..=8), the last open-ended.
    pub ring_count: u8,
    /// Qualitative health bins of units (0 = off, else 2..=5).
    pub health_bins: u8,
    /// QTC_B approach/recede relation of enemies (off when `None`), threshold px/frame.
    pub qtc: Option<f32>,
    /// Whether the own weapon being ready is a feature.
    pub weapon: bool,
    /// Nearest enemies described (1..=4).
    pub enemies: u8,
    /// Nearest allies described (0..=2).
    pub allies: u8,
    /// Whether the number of visible enemies (0, 1, 2, 3, 4+) is a feature.
    pub enemy_count: bool,
    /// Previous states concatenated (0..=5).
    pub window: u8,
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

/// What a feature means, for rules in QSR words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeatureRole {
    WeaponReady,
    OwnHealth,
    EnemyCount,
    Sector { ally: bool, slot: u8 },
    Ring { ally: bool, slot: u8 },
    Health { ally: bool, slot: u8 },
    Qtc { slot: u8 },
    Dx { ally: bool, slot: u8 },
    Dy { ally: bool, slot: u8 },
    Distance { ally: bool, slot: u8 },
    Cooldown,
    Closing { slot: u8 },
}

impl Default for StateSpec {
    fn default() -> Self {
        StateSpec {
            kind: ReprKind::Qsr,
            sectors: 8,
            ring_width: 64,
            ring_count: 4,
            health_bins: 3,
            qtc: Some(0.5),
            weapon: true,
            enemies: 2,
            allies: 0,
            enemy_count: false,
            window: 0,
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
        let bad = |f: &str, v: String, r: &str| Err(format!("state {f} = {v}: must be {r}"));
        if !(2..=16).contains(&self.sectors) {
            return bad("sectors", self.sectors.to_string(), "2..=16");
        }
        if self.ring_width < 8 {
            return bad("ring_width", self.ring_width.to_string(), ">= 8 px");
        }
        if !(2..=8).contains(&self.ring_count) {
            return bad("ring_count", self.ring_count.to_string(), "2..=8");
        }
        if self.health_bins == 1 || self.health_bins > 5 {
            return bad("health_bins", self.health_bins.to_string(), "0 or 2..=5");
        }
        if !(1..=MAX_ENEMIES as u8).contains(&self.enemies) {
            return bad("enemies", self.enemies.to_string(), "1..=4");
        }
        if self.allies > MAX_ALLIES as u8 {
            return bad("allies", self.allies.to_string(), "0..=2");
        }
        if self.window as usize > MAX_WINDOW {
            return bad("window", self.window.to_string(), "0..=5");
        }
        if let Some(t) = self.qtc
            && !(t.is_finite() && t >= 0.0)
        {
            return bad("qtc threshold", t.to_string(), "a number >= 0 px/frame");
        }
        Ok(())
    }

    /// The features of one frame (before the window), with their roles.
    pub fn frame_features(&self) -> Vec<(Feature, FeatureRole)> {
        let mut v = Vec::new();
        let mut push = |name: String, card: u16, role| v.push((Feature { name, card }, role));
        match self.kind {
            ReprKind::Qsr => {
                if self.weapon {
                    push("weapon_ready".into(), 2, FeatureRole::WeaponReady);
                }
                if self.health_bins > 0 {
                    push(
                        "own_health".into(),
                        self.health_bins as u16,
                        FeatureRole::OwnHealth,
                    );
                }
                if self.enemy_count {
                    push("enemy_count".into(), 5, FeatureRole::EnemyCount);
                }
                for (ally, n) in [(false, self.enemies), (true, self.allies)] {
                    let who = if ally { "ally" } else { "enemy" };
                    for slot in 0..n {
                        // One extra value for "no such unit" on every relation.
                        push(
                            format!("{who}{}_sector", slot + 1),
                            self.sectors as u16 + 2,
                            FeatureRole::Sector { ally, slot },
                        );
                        push(
                            format!("{who}{}_ring", slot + 1),
                            self.ring_count as u16 + 1,
                            FeatureRole::Ring { ally, slot },
                        );
                        if self.health_bins > 0 {
                            push(
                                format!("{who}{}_health", slot + 1),
                                self.health_bins as u16 + 1,
                                FeatureRole::Health { ally, slot },
                            );
                        }
                        if !ally && self.qtc.is_some() {
                            push(
                                format!("{who}{}_qtc", slot + 1),
                                4,
                                FeatureRole::Qtc { slot },
                            );
                        }
                    }
                }
            }
            ReprKind::Metric => {
                push("own_health".into(), 0, FeatureRole::OwnHealth);
                push("cooldown".into(), 0, FeatureRole::Cooldown);
                if self.enemy_count {
                    push("enemy_count".into(), 0, FeatureRole::EnemyCount);
                }
                for (ally, n) in [(false, self.enemies), (true, self.allies)] {
                    let who = if ally { "ally" } else { "enemy" };
                    for slot in 0..n {
                        let p = format!("{who}{}", slot + 1);
                        push(format!("{p}_dx"), 0, FeatureRole::Dx { ally, slot });
                        push(format!("{p}_dy"), 0, FeatureRole::Dy { ally, slot });
                        push(
                            format!("{p}_distance"),
                            0,
                            FeatureRole::Distance { ally, slot },
                        );
                        push(format!("{p}_health"), 0, FeatureRole::Health { ally, slot });
                        if !ally {
                            push(format!("{p}_closing"), 0, FeatureRole::Closing { slot });
                        }
                    }
                }
            }
        }
        v
    }

    /// All features, the window's previous frames after the current one (`t-1_…`).
    pub fn features(&self) -> Vec<Feature> {
        let frame = self.frame_features();
        let mut v = Vec::with_capacity(frame.len() * (self.window as usize + 1));
        for w in 0..=self.window {
            for (f, _) in &frame {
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
        let per_other_qsr = |ally: bool| {
            2 + (self.health_bins > 0) as usize + (!ally && self.qtc.is_some()) as usize
        };
        match self.kind {
            ReprKind::Qsr => {
                self.weapon as usize
                    + (self.health_bins > 0) as usize
                    + self.enemy_count as usize
                    + self.enemies as usize * per_other_qsr(false)
                    + self.allies as usize * per_other_qsr(true)
            }
            ReprKind::Metric => {
                2 + self.enemy_count as usize + self.enemies as usize * 5 + self.allies as usize * 4
            }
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

    /// Encodes one frame's view into `out` (length [`frame_width`](Self::frame_width)).
    pub fn encode_frame(&self, v: &UnitView, out: &mut [f32]) {
        let mut i = 0;
        let mut put = |x: f32| {
            out[i] = x;
            i += 1;
        };
        match self.kind {
            ReprKind::Qsr => {
                let hb = self.health_bins;
                if self.weapon {
                    put((v.cooldown <= 0) as u8 as f32);
                }
                if hb > 0 {
                    put(health_bin(hb, v.health) as f32);
                }
                if self.enemy_count {
                    put(v.enemy_count.min(4) as f32);
                }
                for (ally, n) in [(false, self.enemies), (true, self.allies)] {
                    let list: &[Other] = if ally { &v.allies } else { &v.enemies };
                    for o in &list[..n as usize] {
                        if o.present {
                            put(star_sector(self.sectors, o.dx, o.dy) as f32);
                            put(ring_of(self.ring_width, self.ring_count, o.dist) as f32);
                            if hb > 0 {
                                put(health_bin(hb, o.health) as f32);
                            }
                            if let (false, Some(t)) = (ally, self.qtc) {
                                put(qtc_of(t, o.closing) as f32);
                            }
                        } else {
                            put(self.sectors as f32 + 1.0);
                            put(self.ring_count as f32);
                            if hb > 0 {
                                put(hb as f32);
                            }
                            if !ally && self.qtc.is_some() {
                                put(3.0);
                            }
                        }
                    }
                }
            }
            ReprKind::Metric => {
                put(v.health);
                put(v.cooldown as f32);
                if self.enemy_count {
                    put(v.enemy_count as f32);
                }
                for (ally, n) in [(false, self.enemies), (true, self.allies)] {
                    let list: &[Other] = if ally { &v.allies } else { &v.enemies };
                    for o in &list[..n as usize] {
                        if o.present {
                            put(o.dx as f32);
                            put(o.dy as f32);
                            put(o.dist as f32);
                            put(o.health);
                        } else {
                            put(0.0);
                            put(0.0);
                            put(ABSENT_DISTANCE);
                            put(0.0);
                        }
                        if !ally {
                            put(if o.present { o.closing } else { 0.0 });
                        }
                    }
                }
            }
        }
        debug_assert_eq!(i, self.frame_width());
    }

    /// Encodes a unit's state with its window: `history[0]` is the current frame,
    /// `history[w]` w frames earlier; a missing earlier frame repeats the earliest one known.
    pub fn encode(&self, history: &[&UnitView], out: &mut [f32]) {
        let fw = self.frame_width();
        for w in 0..=self.window as usize {
            let v = history[w.min(history.len() - 1)];
            self.encode_frame(v, &mut out[w * fw..(w + 1) * fw]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::{MapInfo, Observation, UnitType};
    use std::sync::Arc;

    fn unit(id: u32, t: UnitType, player: u8, x: i32, y: i32) -> UnitState {
        UnitState::new(id, t, player, x, y)
    }

    #[test]
    fn star_and_rings_follow_screen_conventions() {
        assert_eq!(star_sector(8, 10, 0), 0); // east
        assert_eq!(star_sector(8, 0, 10), 2); // south (y down): clockwise
        assert_eq!(star_sector(8, -10, 0), 4);
        assert_eq!(star_sector(8, 0, -10), 6);
        assert_eq!(star_sector(8, 0, 0), 8);
        assert_eq!(star_sector(4, 10, -1), 3);
        assert_eq!(ring_of(64, 3, 63), 0);
        assert_eq!(ring_of(64, 3, 64), 1);
        assert_eq!(ring_of(64, 3, 10_000), 2);
        assert_eq!(health_bin(3, 1.0), 2);
        assert_eq!(health_bin(3, 0.0), 0);
        assert_eq!(qtc_of(0.5, 2.0), 0);
        assert_eq!(qtc_of(0.5, -2.0), 2);
        assert_eq!(qtc_of(0.5, 0.1), 1);
    }

    #[test]
    fn view_keeps_nearest_enemies_and_encodes_absent_slots() {
        let me = unit(1, UnitType::TerranVulture, 0, 500, 500);
        let mut far = unit(10, UnitType::ZergZergling, 1, 800, 500);
        far.vx = -3.0; // running at us
        let near = unit(11, UnitType::ZergZergling, 1, 500, 400);
        let obs = Observation {
            frame: 0,
            player: 0,
            map: Arc::new(MapInfo::open("t", 1024, 1024)),
            own: vec![me.clone()],
            enemies: vec![far, near],
            score: Default::default(),
        };
        let v = UnitView::from_obs(&obs, &me);
        assert_eq!(v.enemy_count, 2);
        assert!(v.enemies[0].present && v.enemies[0].dy == -100);
        assert!(v.enemies[1].present && v.enemies[1].dx == 300);
        assert!(v.enemies[1].closing > 2.9);
        assert!(!v.enemies[2].present && !v.allies[0].present);
        let spec = StateSpec {
            enemies: 3,
            ..StateSpec::default()
        };
        let feats = spec.features();
        assert_eq!(feats.len(), spec.width());
        let mut out = vec![-1.0; spec.width()];
        spec.encode(&[&v], &mut out);
        // weapon ready, own health high, enemy 1 north (sector 6), ring 1 (box gap < 128)
        assert_eq!(&out[..4], &[1.0, 2.0, 6.0, 1.0]);
        // enemy 2 approaching
        assert_eq!(out[2 + 4 + 3], 0.0);
        // enemy 3 absent: the extra value of each relation
        assert_eq!(&out[10..14], &[9.0, 4.0, 3.0, 3.0]);
        for (x, f) in out.iter().zip(&feats) {
            assert!(*x >= 0.0 && (*x as u16) < f.card, "{} = {x}", f.name);
        }
        let m = StateSpec {
            window: 2,
            ..StateSpec::metric()
        };
        let mut out = vec![0.0; m.width()];
        m.encode(&[&v], &mut out);
        assert_eq!(m.features().len(), out.len());
        assert_eq!(
            out[..m.frame_width()],
            out[m.frame_width()..2 * m.frame_width()]
        );
    }
}
