//! A person's limits as numbers: how late they see, how fast and how precisely they click,
//! what it costs them to look elsewhere, and how much of that they lose with practice.
//!
//! Sources (rounded; where a figure is a judgement, it says so):
//! * Reaction: a simple visual reaction takes about 200–250 ms, a choice between several
//!   responses 300 ms and more (Hick's law; e.g. Jensen, *Clocking the Mind*, 2006).
//!   Frames at BW's Fastest: 23.81 frames/s, so 42 ms a frame.
//! * Actions per minute: Brood War ladder statistics and replay analyses put novices at
//!   tens of APM over a game, practised club players near 100–150 and professionals at 300
//!   and more; in a fight players click several times faster than their game average. The
//!   cap here is of orders during a fight of one or two units, and it is calibrated, not
//!   measured: the expert's hit-and-run re-steers a Vulture every few frames, so on the
//!   emulator a cap below about 300 orders a minute left every profile with no kill on
//!   kiting and no win on 2 Dragoons vs 3 Hydralisks (a person who cannot keep up kites
//!   less finely but still shoots); the caps below put the profiles' practised scores
//!   between a third of the expert's and a little above it on kiting, as the thesis's
//!   five people spread around its expert (docs/experiments/human-study.md).
//! * Click scatter: aimed pointing ends with an error that grows with speed and target
//!   distance (Fitts's law; MacKenzie, *Human–Computer Interaction*, 1992, ch. 3). The
//!   standard deviations below (pixels of the 640 × 480 game screen, one game pixel each)
//!   are estimates for fast play.
//! * Switching attention (looking at another unit, selecting it): a saccade and a
//!   selection click, 150–500 ms by skill (estimate).
//! * Misclicks: an attack click that lands beside its target becomes a move there; the
//!   rates are estimates.
//! * Learning: the thesis's subjects improved over their first ~20 episodes per map
//!   (Young 2015, Figures 6.23–6.24): the limits start [`Profile::first_episode`] times
//!   worse and approach the profile's with an e-folding of [`Profile::learn_episodes`].

use crate::game::{FRAMES_PER_SECOND, splitmix64};
use serde::{Deserialize, Serialize};

/// One person's limits, at their practised level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub name: String,
    /// Mean delay from seeing a state to acting on it, milliseconds.
    pub reaction_ms: f64,
    /// Its spread between decisions (standard deviation), milliseconds.
    pub reaction_sd_ms: f64,
    /// Most effective actions per minute (a selection or an order is one action).
    pub apm: f64,
    /// Standard deviation of where a click lands around where it was aimed, pixels.
    pub scatter_px: f64,
    /// Time lost when attention moves to another unit or group, milliseconds.
    pub switch_ms: f64,
    /// Probability that an attack click misses its target and becomes a move there.
    pub misclick: f64,
    /// How much worse every limit is on the first episode (1 = no learning).
    pub first_episode: f64,
    /// Episodes over which the excess over the practised level falls by a factor e.
    pub learn_episodes: f64,
    /// A move wanted within this angle of the one given, seen from the unit, is not
    /// clicked again, degrees (a person steers by direction, not by the pixel).
    #[serde(default)]
    pub same_heading_deg: f64,
}

impl Profile {
    /// A beginner: slow, imprecise, few actions, learning a lot.
    pub fn novice() -> Profile {
        Profile {
            name: "novice".into(),
            reaction_ms: 320.0,
            reaction_sd_ms: 80.0,
            apm: 650.0,
            scatter_px: 14.0,
            switch_ms: 500.0,
            misclick: 0.05,
            first_episode: 1.8,
            learn_episodes: 8.0,
            same_heading_deg: 0.0,
        }
    }

    /// A practised club player.
    pub fn average() -> Profile {
        Profile {
            name: "average".into(),
            reaction_ms: 260.0,
            reaction_sd_ms: 60.0,
            apm: 700.0,
            scatter_px: 8.0,
            switch_ms: 330.0,
            misclick: 0.02,
            first_episode: 1.5,
            learn_episodes: 7.0,
            same_heading_deg: 0.0,
        }
    }

    /// A strong player: quick, precise, many actions, little left to learn.
    pub fn skilled() -> Profile {
        Profile {
            name: "skilled".into(),
            reaction_ms: 210.0,
            reaction_sd_ms: 40.0,
            apm: 800.0,
            scatter_px: 4.0,
            switch_ms: 180.0,
            misclick: 0.005,
            first_episode: 1.25,
            learn_episodes: 6.0,
            same_heading_deg: 0.0,
        }
    }

    /// The named profiles `human:` knows, and the five subjects.
    pub const NAMES: &'static str =
        "novice, average, skilled, subject1, subject2, subject3, subject4, subject5";

    /// A profile by name: `novice`, `average`, `skilled`, or `subject1`…`subject5`.
    pub fn by_name(name: &str) -> Option<Profile> {
        match name {
            "novice" => Some(Profile::novice()),
            "average" => Some(Profile::average()),
            "skilled" => Some(Profile::skilled()),
            _ => name
                .strip_prefix("subject")
                .and_then(|k| k.parse::<u32>().ok())
                .filter(|k| (1..=SUBJECTS).contains(k))
                .map(Profile::subject),
        }
    }

    /// Subject `k` (1..=5), as the thesis had five people: a base profile (two novices,
    /// two average players, one skilled) with every limit moved by a fixed draw of up to
    /// ±20 %, so no two subjects play alike. The draw is a function of `k` alone.
    pub fn subject(k: u32) -> Profile {
        let base = match k {
            1 | 4 => Profile::novice(),
            2 | 5 => Profile::average(),
            _ => Profile::skilled(),
        };
        let mut z = 0x5EED_0000_u64 + k as u64;
        let mut jitter = || {
            z = splitmix64(z);
            // Uniform in [0.8, 1.2).
            0.8 + 0.4 * ((z >> 11) as f64 / (1u64 << 53) as f64)
        };
        Profile {
            name: format!("subject{k}"),
            reaction_ms: base.reaction_ms * jitter(),
            reaction_sd_ms: base.reaction_sd_ms * jitter(),
            apm: base.apm * jitter(),
            scatter_px: base.scatter_px * jitter(),
            switch_ms: base.switch_ms * jitter(),
            misclick: base.misclick * jitter(),
            first_episode: 1.0 + (base.first_episode - 1.0) * jitter(),
            learn_episodes: base.learn_episodes * jitter(),
            same_heading_deg: base.same_heading_deg * jitter(),
        }
    }

    /// How much worse than practised the limits are on episode `index` (0-based): 1 +
    /// (first − 1)·e^(−index / learn_episodes).
    pub fn practice_factor(&self, index: u32) -> f64 {
        let excess = (self.first_episode - 1.0).max(0.0);
        1.0 + excess * (-(index as f64) / self.learn_episodes.max(1e-9)).exp()
    }

    /// The limits on episode `index`, in frames where they are times.
    pub fn at_episode(&self, index: u32) -> Limits {
        let f = self.practice_factor(index);
        let frames = |ms: f64| ms / 1000.0 * FRAMES_PER_SECOND;
        Limits {
            reaction_frames: frames(self.reaction_ms * f),
            reaction_sd_frames: frames(self.reaction_sd_ms * f),
            actions_per_frame: self.apm / f / 60.0 / FRAMES_PER_SECOND,
            scatter_px: self.scatter_px * f,
            switch_frames: frames(self.switch_ms * f),
            misclick: (self.misclick * f).min(1.0),
            same_heading_rad: (self.same_heading_deg * f).to_radians(),
        }
    }

    /// Sets the figure named `field` (a field of the profile other than its name).
    pub fn set(&mut self, field: &str, v: f64) -> Result<(), String> {
        let slot = match field {
            "reaction_ms" => &mut self.reaction_ms,
            "reaction_sd_ms" => &mut self.reaction_sd_ms,
            "apm" => &mut self.apm,
            "scatter_px" => &mut self.scatter_px,
            "switch_ms" => &mut self.switch_ms,
            "misclick" => &mut self.misclick,
            "first_episode" => &mut self.first_episode,
            "learn_episodes" => &mut self.learn_episodes,
            "same_heading_deg" => &mut self.same_heading_deg,
            _ => {
                return Err(format!(
                    "unknown field `{field}` (known: reaction_ms, reaction_sd_ms, apm, scatter_px, switch_ms, misclick, first_episode, learn_episodes, same_heading_deg)"
                ));
            }
        };
        *slot = v;
        Ok(())
    }

    /// The first problem with the figures, if any (a field name and why).
    pub fn check(&self) -> Result<(), String> {
        let fields = [
            ("reaction_ms", self.reaction_ms),
            ("reaction_sd_ms", self.reaction_sd_ms),
            ("apm", self.apm),
            ("scatter_px", self.scatter_px),
            ("switch_ms", self.switch_ms),
            ("misclick", self.misclick),
            ("first_episode", self.first_episode),
            ("learn_episodes", self.learn_episodes),
            ("same_heading_deg", self.same_heading_deg),
        ];
        for (name, v) in fields {
            if !v.is_finite() || v < 0.0 {
                return Err(format!("{name} must be a finite number ≥ 0, not {v}"));
            }
        }
        if self.apm <= 0.0 {
            return Err("apm must be above 0".into());
        }
        if self.misclick > 1.0 {
            return Err(format!("misclick is a probability, not {}", self.misclick));
        }
        if self.first_episode < 1.0 {
            return Err(format!(
                "first_episode must be ≥ 1, not {}",
                self.first_episode
            ));
        }
        Ok(())
    }
}

/// How many subjects there are.
pub const SUBJECTS: u32 = 5;

/// A profile's limits on one episode, in the units the agent counts in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub reaction_frames: f64,
    pub reaction_sd_frames: f64,
    pub actions_per_frame: f64,
    pub scatter_px: f64,
    pub switch_frames: f64,
    pub misclick: f64,
    /// [`Profile::same_heading_deg`] in radians.
    pub same_heading_rad: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_are_ordered_by_skill_and_valid() {
        let (n, a, s) = (Profile::novice(), Profile::average(), Profile::skilled());
        for p in [&n, &a, &s] {
            p.check().unwrap();
        }
        assert!(n.reaction_ms > a.reaction_ms && a.reaction_ms > s.reaction_ms);
        assert!(n.apm < a.apm && a.apm < s.apm);
        assert!(n.scatter_px > a.scatter_px && a.scatter_px > s.scatter_px);
        assert!(n.misclick > a.misclick && a.misclick > s.misclick);
    }

    #[test]
    fn practice_makes_the_limits_approach_the_profile() {
        let p = Profile::average();
        assert!((p.practice_factor(0) - p.first_episode).abs() < 1e-12);
        let later: Vec<f64> = (0..40).map(|i| p.practice_factor(i)).collect();
        assert!(later.windows(2).all(|w| w[1] < w[0]), "{later:?}");
        // After 20 episodes, within 10 % of the excess (the thesis's ~20-episode curve).
        assert!(p.practice_factor(20) - 1.0 < 0.1 * (p.first_episode - 1.0));
        let (first, practised) = (p.at_episode(0), p.at_episode(100));
        assert!(first.reaction_frames > practised.reaction_frames);
        assert!(first.actions_per_frame < practised.actions_per_frame);
        // 260 ms at 23.81 frames/s is 6.2 frames.
        assert!((practised.reaction_frames - 6.19).abs() < 0.05);
    }

    #[test]
    fn subjects_differ_are_reproducible_and_named() {
        let all: Vec<Profile> = (1..=SUBJECTS).map(Profile::subject).collect();
        for (i, p) in all.iter().enumerate() {
            p.check().unwrap();
            assert_eq!(
                Profile::by_name(&format!("subject{}", i + 1)).as_ref(),
                Some(p)
            );
            for q in &all[i + 1..] {
                assert_ne!(p.reaction_ms, q.reaction_ms);
            }
        }
        assert!(Profile::by_name("subject6").is_none());
        assert!(Profile::by_name("subject0").is_none());
        assert!(Profile::by_name("expert").is_none());
    }

    #[test]
    fn bad_figures_name_their_field() {
        let mut p = Profile::novice();
        p.misclick = 1.5;
        assert!(p.check().unwrap_err().contains("misclick"));
        p = Profile::novice();
        p.reaction_ms = f64::NAN;
        assert!(p.check().unwrap_err().contains("reaction_ms"));
    }
}
