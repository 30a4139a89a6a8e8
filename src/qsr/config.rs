//! `qsr::Config`: the granularity of a QSR representation (star sectors, ring width and
//! count, QTC variant and threshold, health bins, reach margin, cooldown bins, landmark
//! rings, how many enemy and ally slots, which calculi are on). It goes into model files (serde) and describes its own search domain
//! so the learner can sample and perturb it.

use super::calculi::{self, Calculi, Search};
use super::clearance::ClearanceConfig;
use super::danger::DangerConfig;
use super::frame::Frame;
use super::health::HealthBins;
use super::health_cmp::HealthCmpConfig;
use super::landmark::LandmarkConfig;
use super::perspective::Layout;
use super::qtc::QtcVariant;
use super::reach::ReachConfig;
use super::ring::RingConfig;
use super::shields::ShieldBins;
use super::star::StarConfig;
use super::timing::TimingConfig;
use crate::game::Region;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A configuration value out of its domain; the message names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("qsr config: {0}")]
pub struct ConfigError(pub String);

/// QTC parameters of the perspective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct QtcConfig {
    pub variant: QtcVariant,
    /// Quantisation threshold, pixels per frame: a movement component counts only above it.
    pub threshold: f64,
    /// Whether to add q3, faster/slower from the two units' type speeds.
    pub speed: bool,
    /// For QTC_BC: box distance (pixels) up to which left/right (q4, q5) are given.
    pub bc_distance: u32,
}

impl Default for QtcConfig {
    fn default() -> Self {
        QtcConfig {
            variant: QtcVariant::B,
            threshold: 0.0,
            speed: false,
            bc_distance: 128,
        }
    }
}

/// The granularity of a QSR representation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Config {
    pub star: StarConfig,
    pub ring: RingConfig,
    pub qtc: QtcConfig,
    pub health: HealthBins,
    /// The `near` margin of the reach calculus.
    pub reach: ReachConfig,
    /// The `soon` threshold of the timing calculus.
    pub timing: TimingConfig,
    /// The rings of the landmark calculus.
    pub landmark: LandmarkConfig,
    /// The bins of the shields calculus.
    pub shields: ShieldBins,
    /// The tolerance of the health comparison.
    pub health_cmp: HealthCmpConfig,
    /// Number of enemy slots (nearest visible enemies), 0..=16.
    pub k_enemies: u8,
    /// Number of ally slots (nearest own units other than the unit itself), 0..=16.
    pub k_allies: u8,
    pub calculi: Calculi,
    /// The reference frame of the star relations ([`super::frame`]); the map's frame in
    /// model files written before frames existed (and not written when it is the map's).
    #[serde(default, skip_serializing_if = "Frame::is_map")]
    pub frame: Frame,
    /// The thresholds of the clearance calculus (not written when the default).
    #[serde(default, skip_serializing_if = "ClearanceConfig::is_default")]
    pub clearance: ClearanceConfig,
    /// The step and horizon of the danger calculus (not written when the default).
    #[serde(default, skip_serializing_if = "DangerConfig::is_default")]
    pub danger: DangerConfig,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            star: StarConfig::default(),
            ring: RingConfig::default(),
            qtc: QtcConfig::default(),
            health: HealthBins::default(),
            reach: ReachConfig::default(),
            timing: TimingConfig::default(),
            landmark: LandmarkConfig::default(),
            shields: ShieldBins::default(),
            health_cmp: HealthCmpConfig::default(),
            k_enemies: 2,
            k_allies: 1,
            calculi: Calculi::default(),
            frame: Frame::Map,
            clearance: ClearanceConfig::default(),
            danger: DangerConfig::default(),
        }
    }
}

/// The search domain the learner samples from.
pub mod domain {
    /// Star sector counts sampled (the calculus accepts any 2..=64).
    pub const STAR_SECTORS: [u8; 11] = [2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64];
    /// Ring width range, pixels, in steps of [`RING_WIDTH_STEP`].
    pub const RING_WIDTH: (u32, u32) = (8, 256);
    pub const RING_WIDTH_STEP: u32 = 8;
    /// Ring count range.
    pub const RING_COUNT: (u8, u8) = (2, 12);
    /// QTC threshold range, pixels per frame, in steps of 0.05.
    pub const QTC_THRESHOLD: (f64, f64) = (0.0, 2.0);
    /// QTC_BC distance range, pixels.
    pub const QTC_BC_DISTANCE: (u32, u32) = (16, 320);
    /// Health thresholds: 1..=6 of them, multiples of 5 in 5..=95 %.
    pub const HEALTH_THRESHOLDS: (usize, usize) = (1, 6);
    /// Enemy slots range.
    pub const K_ENEMIES: (u8, u8) = (1, 4);
    /// Ally slots range.
    pub const K_ALLIES: (u8, u8) = (0, 3);
    /// Reach margin range, pixels, in steps of [`REACH_MARGIN_STEP`].
    pub const REACH_MARGIN: (u32, u32) = (0, 128);
    pub const REACH_MARGIN_STEP: u32 = 8;
    /// Timing `soon` threshold range, frames.
    pub const TIMING_SOON: (u32, u32) = (1, 24);
    /// Landmark ring width range, pixels, in steps of [`LANDMARK_WIDTH_STEP`].
    pub const LANDMARK_WIDTH: (u32, u32) = (32, 384);
    pub const LANDMARK_WIDTH_STEP: u32 = 32;
    /// Health comparison tolerance range, percentage points, in steps of 5.
    pub const HEALTH_CMP_TOLERANCE: (u8, u8) = (0, 50);
    /// Landmark ring count range.
    pub const LANDMARK_COUNT: (u8, u8) = (2, 8);
    /// Clearance `near` and `far` thresholds, pixels, in steps of [`CLEARANCE_STEP`]
    /// (disjoint ranges, so near < far always).
    pub const CLEARANCE_NEAR: (u32, u32) = (16, 96);
    pub const CLEARANCE_FAR: (u32, u32) = (112, 256);
    pub const CLEARANCE_STEP: u32 = 16;
}

impl Config {
    /// Checks every field against the calculi's limits; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.star.validate().map_err(ConfigError)?;
        self.ring.validate().map_err(ConfigError)?;
        self.health.validate().map_err(ConfigError)?;
        self.reach.validate().map_err(ConfigError)?;
        self.timing.validate().map_err(ConfigError)?;
        self.landmark.validate().map_err(ConfigError)?;
        self.shields.validate().map_err(ConfigError)?;
        self.health_cmp.validate().map_err(ConfigError)?;
        self.clearance.validate().map_err(ConfigError)?;
        self.danger.validate().map_err(ConfigError)?;
        if !self.qtc.threshold.is_finite() || self.qtc.threshold < 0.0 {
            return Err(ConfigError(format!(
                "qtc threshold = {}: must be a finite number ≥ 0 px/frame",
                self.qtc.threshold
            )));
        }
        if self.k_enemies > 16 {
            return Err(ConfigError(format!(
                "k_enemies = {}: at most 16",
                self.k_enemies
            )));
        }
        if self.k_allies > 16 {
            return Err(ConfigError(format!(
                "k_allies = {}: at most 16",
                self.k_allies
            )));
        }
        Ok(())
    }

    /// The perspective's feature layout on a map with these named regions.
    pub fn layout(&self, regions: &[Region]) -> Layout {
        Layout::new(self, regions)
    }

    /// Names of the categorical features (see [`Layout`]).
    pub fn feature_names(&self, regions: &[Region]) -> Vec<String> {
        self.layout(regions).names
    }

    /// Number of values of each categorical feature (empty-slot value included).
    pub fn cardinalities(&self, regions: &[Region]) -> Vec<u8> {
        self.layout(regions).cards
    }

    /// Number of possible perspective states: the product of the cardinalities (as f64:
    /// it can exceed 2⁶⁴).
    pub fn state_count(&self, regions: &[Region]) -> f64 {
        self.cardinalities(regions)
            .iter()
            .map(|&c| c as f64)
            .product()
    }

    /// Complexity for the learner's penalty: the number of relation values over all
    /// features, Σ cardinality (the width of a one-hot encoding).
    pub fn complexity(&self, regions: &[Region]) -> f64 {
        self.cardinalities(regions).iter().map(|&c| c as f64).sum()
    }

    /// A configuration drawn uniformly from the search domain ([`domain`]).
    pub fn sample<R: Rng + ?Sized>(rng: &mut R) -> Config {
        use domain::*;
        let star = StarConfig::Sectors(STAR_SECTORS[rng.random_range(0..STAR_SECTORS.len())]);
        let steps = (RING_WIDTH.1 - RING_WIDTH.0) / RING_WIDTH_STEP;
        let ring = RingConfig {
            width: RING_WIDTH.0 + RING_WIDTH_STEP * rng.random_range(0..=steps),
            count: rng.random_range(RING_COUNT.0..=RING_COUNT.1),
        };
        let variant = [QtcVariant::B, QtcVariant::C, QtcVariant::Bc][rng.random_range(0..3)];
        let qtc = QtcConfig {
            variant,
            threshold: round_to(rng.random_range(QTC_THRESHOLD.0..=QTC_THRESHOLD.1), 0.05),
            speed: rng.random_bool(0.5),
            bc_distance: rng.random_range(QTC_BC_DISTANCE.0..=QTC_BC_DISTANCE.1),
        };
        let n = rng.random_range(HEALTH_THRESHOLDS.0..=HEALTH_THRESHOLDS.1);
        let mut pool: Vec<u8> = (1..=19).map(|i| i * 5).collect();
        let mut thresholds = Vec::with_capacity(n);
        for _ in 0..n {
            let i = rng.random_range(0..pool.len());
            thresholds.push(pool.swap_remove(i));
        }
        thresholds.sort_unstable();
        // The switches of the calculi drawn with the others, in list order.
        let mut calculi = Calculi::none();
        for (i, c) in calculi::ALL.iter().enumerate() {
            if let Search::Drawn(p) = c.search() {
                calculi.set_at(i, rng.random_bool(p));
            }
        }
        let health_cmp = HealthCmpConfig {
            tolerance: 5 * rng.random_range(0..=HEALTH_CMP_TOLERANCE.1 / 5),
        };
        // Shield thresholds: 1..=3 distinct multiples of 5 in 5..=95 %.
        let n = rng.random_range(1..=3usize);
        let mut pool: Vec<u8> = (1..=19).map(|i| i * 5).collect();
        let mut shield_thresholds = Vec::with_capacity(n);
        for _ in 0..n {
            let i = rng.random_range(0..pool.len());
            shield_thresholds.push(pool.swap_remove(i));
        }
        shield_thresholds.sort_unstable();
        let margin_steps = (REACH_MARGIN.1 - REACH_MARGIN.0) / REACH_MARGIN_STEP;
        let reach = ReachConfig {
            margin: REACH_MARGIN.0 + REACH_MARGIN_STEP * rng.random_range(0..=margin_steps),
        };
        let timing = TimingConfig {
            soon: rng.random_range(TIMING_SOON.0..=TIMING_SOON.1),
        };
        let width_steps = (LANDMARK_WIDTH.1 - LANDMARK_WIDTH.0) / LANDMARK_WIDTH_STEP;
        let landmark = LandmarkConfig {
            ring: RingConfig {
                width: LANDMARK_WIDTH.0 + LANDMARK_WIDTH_STEP * rng.random_range(0..=width_steps),
                count: rng.random_range(LANDMARK_COUNT.0..=LANDMARK_COUNT.1),
            },
        };
        if !calculi.is_on("star") && !calculi.is_on("ring") {
            // A representation must locate the enemies somehow.
            calculi.set("star", true);
        }
        Config {
            star,
            ring,
            qtc,
            health: HealthBins { thresholds },
            reach,
            timing,
            landmark,
            shields: ShieldBins {
                thresholds: shield_thresholds,
            },
            health_cmp,
            k_enemies: rng.random_range(K_ENEMIES.0..=K_ENEMIES.1),
            k_allies: rng.random_range(K_ALLIES.0..=K_ALLIES.1),
            calculi,
            // Drawn last, so the other fields are drawn as before frames existed.
            frame: Frame::DRAWN[rng.random_range(0..Frame::DRAWN.len())],
            clearance: ClearanceConfig::default(),
            danger: DangerConfig::default(),
        }
        .with_sampled_last(rng)
    }

    /// A neighbour of this configuration in the search domain: every numeric parameter
    /// moves by a normal step of `sigma` × its range (rounded, clamped), each switch flips
    /// with probability sigma / 4 (and the frame is redrawn with that probability). sigma = 0 returns a copy; explicit star angles are
    /// kept as they are.
    pub fn perturb<R: Rng + ?Sized>(&self, rng: &mut R, sigma: f64) -> Config {
        use domain::*;
        let sigma = sigma.clamp(0.0, 1.0);
        let mut c = self.clone();
        if sigma == 0.0 {
            return c;
        }
        if let StarConfig::Sectors(m) = c.star {
            let i = STAR_SECTORS.iter().position(|&s| s >= m).unwrap_or(0) as f64;
            let j = (i + normal(rng) * sigma * STAR_SECTORS.len() as f64).round();
            c.star = StarConfig::Sectors(
                STAR_SECTORS[j.clamp(0.0, (STAR_SECTORS.len() - 1) as f64) as usize],
            );
        }
        c.ring.width = jitter(rng, c.ring.width, sigma, RING_WIDTH, RING_WIDTH_STEP);
        c.ring.count = jitter(rng, c.ring.count, sigma, RING_COUNT, 1);
        let t = c.qtc.threshold + normal(rng) * sigma * (QTC_THRESHOLD.1 - QTC_THRESHOLD.0);
        c.qtc.threshold = round_to(t.clamp(QTC_THRESHOLD.0, QTC_THRESHOLD.1), 0.05);
        c.qtc.bc_distance = jitter(rng, c.qtc.bc_distance, sigma, QTC_BC_DISTANCE, 1);
        if rng.random_bool(sigma / 4.0) {
            c.qtc.variant = [QtcVariant::B, QtcVariant::C, QtcVariant::Bc][rng.random_range(0..3)];
        }
        if rng.random_bool(sigma / 4.0) {
            c.qtc.speed = !c.qtc.speed;
        }
        // Health thresholds: jitter each, then keep distinct multiples of 5 in 5..=95.
        let mut th = jitter_percents(rng, &c.health.thresholds, sigma);
        if rng.random_bool(sigma / 4.0) && th.len() < HEALTH_THRESHOLDS.1 {
            th.push(rng.random_range(1..=19u8) * 5);
        } else if rng.random_bool(sigma / 4.0) && th.len() > HEALTH_THRESHOLDS.0 {
            let i = rng.random_range(0..th.len());
            th.remove(i);
        }
        th.sort_unstable();
        th.dedup();
        c.health.thresholds = th;
        c.k_enemies = jitter(rng, c.k_enemies, sigma, K_ENEMIES, 1);
        c.k_allies = jitter(rng, c.k_allies, sigma, K_ALLIES, 1);
        c.reach.margin = jitter(rng, c.reach.margin, sigma, REACH_MARGIN, REACH_MARGIN_STEP);
        c.timing.soon = jitter(rng, c.timing.soon, sigma, TIMING_SOON, 1);
        c.landmark.ring.width = jitter(
            rng,
            c.landmark.ring.width,
            sigma,
            LANDMARK_WIDTH,
            LANDMARK_WIDTH_STEP,
        );
        c.landmark.ring.count = jitter(rng, c.landmark.ring.count, sigma, LANDMARK_COUNT, 1);
        let mut th = jitter_percents(rng, &c.shields.thresholds, sigma);
        th.sort_unstable();
        th.dedup();
        c.shields.thresholds = th;
        c.health_cmp.tolerance =
            jitter(rng, c.health_cmp.tolerance, sigma, HEALTH_CMP_TOLERANCE, 5);
        let p = sigma / 4.0;
        for (i, k) in calculi::ALL.iter().enumerate() {
            if matches!(k.search(), Search::Drawn(_)) && rng.random_bool(p) {
                c.calculi.set_at(i, !c.calculi.on_at(i));
            }
        }
        if !c.calculi.is_on("star") && !c.calculi.is_on("ring") {
            c.calculi.set("star", true);
        }
        // The frame and the calculi drawn last after them, so the other steps are drawn
        // as before.
        if rng.random_bool(p) {
            c.frame = Frame::DRAWN[rng.random_range(0..Frame::DRAWN.len())];
        }
        let mut r = &mut *rng;
        for (i, k) in calculi::ALL.iter().enumerate() {
            if k.search() == Search::Last {
                if r.random_bool(p) {
                    c.calculi.set_at(i, !c.calculi.on_at(i));
                }
                k.perturb_params(&mut c, &mut r, sigma);
            }
        }
        c
    }

    /// The switches and parameters of the calculi drawn last ([`Search::Last`]), in list
    /// order.
    fn with_sampled_last<R: Rng + ?Sized>(mut self, rng: &mut R) -> Config {
        let mut r = &mut *rng;
        for (i, k) in calculi::ALL.iter().enumerate() {
            if k.search() == Search::Last {
                self.calculi.set_at(i, r.random_bool(0.5));
                k.sample_params(&mut self, &mut r);
            }
        }
        self
    }
}

/// An integer parameter `v` moved by a normal draw of standard deviation `sigma` × the
/// width of its `range`, rounded to a multiple of `step` and kept in `range` (one step
/// of [`Config::perturb`]).
pub(super) fn jitter<T, R>(rng: &mut R, v: T, sigma: f64, range: (T, T), step: u32) -> T
where
    T: Copy + Into<i64> + TryFrom<i64>,
    R: Rng + ?Sized,
{
    let (lo, hi): (i64, i64) = (range.0.into(), range.1.into());
    let x = v.into() as f64 + normal(rng) * sigma * (hi - lo) as f64;
    let k = (round_to(x, step as f64) as i64).clamp(lo, hi);
    T::try_from(k).unwrap_or(range.0)
}

/// Percentage thresholds each moved by a normal draw of standard deviation `sigma` × 45
/// points, rounded to multiples of 5 in 5..=95 (not yet sorted or deduplicated).
fn jitter_percents<R: Rng + ?Sized>(rng: &mut R, thresholds: &[u8], sigma: f64) -> Vec<u8> {
    thresholds
        .iter()
        .map(|&t| {
            let x = t as f64 + normal(rng) * sigma * 45.0;
            (round_to(x, 5.0) as i64).clamp(5, 95) as u8
        })
        .collect()
}

/// x rounded to the nearest multiple of `step`.
fn round_to(x: f64, step: f64) -> f64 {
    (x / step).round() * step
}

/// A standard normal draw (Box–Muller), deterministic for a seeded stream.
pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn samples_and_perturbations_stay_in_the_domain_and_are_seeded() {
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        for _ in 0..500 {
            let c = Config::sample(&mut rng);
            c.validate().unwrap();
            assert!(c.calculi.is_on("star") || c.calculi.is_on("ring"));
            let p = c.perturb(&mut rng, 0.3);
            p.validate().unwrap();
            assert_eq!(c.perturb(&mut rng, 0.0), c);
        }
        // The search can reach every frame and the clearance switch.
        let mut frames = std::collections::HashSet::new();
        let mut clear = false;
        let mut c = Config::default();
        for _ in 0..400 {
            c = c.perturb(&mut rng, 0.5);
            c.validate().unwrap();
            frames.insert(c.frame);
            clear |= c.calculi.is_on("clearance");
        }
        assert_eq!(frames.len(), 3);
        assert!(clear);
        let a = Config::sample(&mut Pcg64Mcg::seed_from_u64(3));
        let b = Config::sample(&mut Pcg64Mcg::seed_from_u64(3));
        assert_eq!(a, b);
    }

    #[test]
    fn serde_round_trip_and_defaults() {
        let c = Config::sample(&mut Pcg64Mcg::seed_from_u64(11));
        let j = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<Config>(&j).unwrap(), c);
        let partial: Config = serde_json::from_str(r#"{"star": {"sectors": 16}}"#).unwrap();
        assert_eq!(partial.star, StarConfig::Sectors(16));
        assert_eq!(partial.ring, RingConfig::default());
        // The map frame and clearance off are not written, and files without them load so.
        let d = serde_json::to_string(&Config::default()).unwrap();
        assert!(!d.contains("frame") && !d.contains("clearance"), "{d}");
        assert_eq!(partial.frame, Frame::Map);
        assert!(!partial.calculi.is_on("clearance"));
        let e: Config = serde_json::from_str(r#"{"frame": "enemy"}"#).unwrap();
        assert_eq!(e.frame, Frame::Enemy);
        assert!(serde_json::from_str::<Config>(r#"{"frame": "ego"}"#).is_err());
        let bad: Config = serde_json::from_str(r#"{"ring": {"width": 0, "count": 3}}"#).unwrap();
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ring width"), "{e}");
    }

    #[test]
    fn state_count_is_the_product_of_cardinalities() {
        let c = Config {
            star: StarConfig::Sectors(4),
            ring: RingConfig {
                width: 32,
                count: 3,
            },
            k_enemies: 1,
            k_allies: 0,
            calculi: ["star", "ring", "own_health", "weapon"].iter().fold(
                Calculi::none(),
                |mut c, n| {
                    c.set(n, true);
                    c
                },
            ),
            ..Config::default()
        };
        // enemy0: star 4 + same + empty = 6, ring 3 + empty = 4; own health 5; weapon 2.
        assert_eq!(c.cardinalities(&[]), vec![6, 4, 5, 2]);
        assert_eq!(c.state_count(&[]), 240.0);
        assert_eq!(c.complexity(&[]), 17.0);
    }
}
