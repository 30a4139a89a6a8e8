//! Cross-validation by episode and its scores: accuracy, Gorodkin's multi-class
//! Matthews correlation R_K, and each class's one-vs-rest Matthews correlation.

use super::classifiers::LearnerParams;
use super::observed::Table;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// A confusion matrix: `m[true * k + predicted]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Confusion {
    pub classes: usize,
    pub m: Vec<u64>,
}

impl Confusion {
    pub fn new(classes: usize) -> Self {
        Confusion {
            classes,
            m: vec![0; classes * classes],
        }
    }

    pub fn add(&mut self, truth: u16, predicted: u16) {
        self.m[truth as usize * self.classes + predicted as usize] += 1;
    }

    pub fn merge(&mut self, o: &Confusion) {
        for (a, b) in self.m.iter_mut().zip(&o.m) {
            *a += b;
        }
    }

    pub fn total(&self) -> u64 {
        self.m.iter().sum()
    }

    pub fn accuracy(&self) -> f64 {
        let n = self.total();
        if n == 0 {
            return 0.0;
        }
        (0..self.classes)
            .map(|c| self.m[c * self.classes + c])
            .sum::<u64>() as f64
            / n as f64
    }

    fn truth(&self, c: usize) -> f64 {
        self.m[c * self.classes..(c + 1) * self.classes]
            .iter()
            .sum::<u64>() as f64
    }

    fn predicted(&self, c: usize) -> f64 {
        (0..self.classes)
            .map(|t| self.m[t * self.classes + c])
            .sum::<u64>() as f64
    }

    /// Gorodkin's R_K (multi-class MCC), in −1..=1; 0 when undefined.
    pub fn r_k(&self) -> f64 {
        let k = self.classes;
        let n = self.total() as f64;
        let correct: f64 = (0..k).map(|c| self.m[c * k + c] as f64).sum();
        let (mut tp, mut tt, mut pp) = (0.0, 0.0, 0.0);
        for c in 0..k {
            let t = self.truth(c);
            let p = self.predicted(c);
            tp += t * p;
            tt += t * t;
            pp += p * p;
        }
        let den = ((n * n - pp) * (n * n - tt)).sqrt();
        if den > 0.0 {
            (n * correct - tp) / den
        } else {
            0.0
        }
    }

    /// Matthews correlation of class `c` against the rest; 0 when undefined.
    pub fn mcc(&self, c: usize) -> f64 {
        let n = self.total() as f64;
        let tp = self.m[c * self.classes + c] as f64;
        let fp = self.predicted(c) - tp;
        let fn_ = self.truth(c) - tp;
        let tn = n - tp - fp - fn_;
        let den = ((tp + fp) * (tp + fn_) * (tn + fp) * (tn + fn_)).sqrt();
        if den > 0.0 {
            (tp * tn - fp * fn_) / den
        } else {
            0.0
        }
    }

    /// Precision and recall of class `c` (0 when undefined).
    pub fn precision_recall(&self, c: usize) -> (f64, f64) {
        let tp = self.m[c * self.classes + c] as f64;
        let p = self.predicted(c);
        let t = self.truth(c);
        (
            if p > 0.0 { tp / p } else { 0.0 },
            if t > 0.0 { tp / t } else { 0.0 },
        )
    }
}

/// Fold of every row: the episodes (groups) are shuffled with `seed` and dealt round-robin
/// to `k` folds, so no frame of a test episode is in training. With fewer episodes than
/// folds there are as many folds as episodes.
pub fn folds_by_group(groups: &[u32], k: usize, seed: u64) -> (usize, Vec<u8>) {
    let mut ids: Vec<u32> = groups.to_vec();
    ids.sort_unstable();
    ids.dedup();
    let k = k.clamp(1, 255).min(ids.len().max(1));
    ids.shuffle(&mut Pcg64Mcg::seed_from_u64(seed));
    let max = ids.iter().copied().max().unwrap_or(0) as usize;
    let mut fold_of = vec![0u8; max + 1];
    for (i, &g) in ids.iter().enumerate() {
        fold_of[g as usize] = (i % k) as u8;
    }
    (k, groups.iter().map(|&g| fold_of[g as usize]).collect())
}

/// The result of a cross-validation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CvResult {
    pub folds: usize,
    pub accuracy: f64,
    pub r_k: f64,
    pub confusion: Confusion,
}

/// k-fold cross-validation of `learner` on `t`, folds by episode. Folds are fitted one
/// after another (the search parallelises over candidates instead).
pub fn cross_validate(t: &Table, learner: &LearnerParams, k: usize, seed: u64) -> CvResult {
    let (k, fold) = folds_by_group(&t.groups, k, seed);
    let mut conf = Confusion::new(t.classes);
    let mut train = Vec::with_capacity(t.len());
    let mut dist = vec![0.0f32; t.classes];
    for f in 0..k as u8 {
        train.clear();
        train.extend((0..t.len() as u32).filter(|&r| fold[r as usize] != f));
        if k > 1 && train.is_empty() {
            continue;
        }
        let c = learner.fit(t, &train);
        for (r, &fr) in fold.iter().enumerate() {
            if (k > 1 && fr != f) || t.y[r] as usize >= t.classes {
                continue;
            }
            let (p, _) = c.predict(t.row(r), &mut dist);
            conf.add(t.y[r], p);
        }
    }
    CvResult {
        folds: k,
        accuracy: conf.accuracy(),
        r_k: conf.r_k(),
        confusion: conf,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_k_and_mcc_match_hand_computed_values() {
        let mut c = Confusion::new(2);
        // tp 40, fn 10, fp 5, tn 45
        for _ in 0..40 {
            c.add(1, 1);
        }
        for _ in 0..10 {
            c.add(1, 0);
        }
        for _ in 0..5 {
            c.add(0, 1);
        }
        for _ in 0..45 {
            c.add(0, 0);
        }
        let mcc = (40.0 * 45.0 - 5.0 * 10.0) / (45.0f64 * 50.0 * 50.0 * 55.0).sqrt();
        assert!((c.mcc(1) - mcc).abs() < 1e-12);
        // For two classes R_K equals the MCC.
        assert!((c.r_k() - mcc).abs() < 1e-12);
        assert!((c.accuracy() - 0.85).abs() < 1e-12);
        let mut perfect = Confusion::new(3);
        for k in 0..3 {
            perfect.add(k, k);
        }
        assert!((perfect.r_k() - 1.0).abs() < 1e-12);
        let mut constant = Confusion::new(3);
        for k in 0..3 {
            constant.add(k, 0);
        }
        assert_eq!(constant.r_k(), 0.0);
    }

    #[test]
    fn folds_keep_episodes_whole_and_depend_only_on_the_seed() {
        let groups: Vec<u32> = (0..1000).map(|i| i / 37).collect();
        let (k, f) = folds_by_group(&groups, 10, 7);
        assert_eq!(k, 10);
        for w in groups.windows(2).zip(f.windows(2)) {
            if w.0[0] == w.0[1] {
                assert_eq!(w.1[0], w.1[1]);
            }
        }
        assert_eq!(folds_by_group(&groups, 10, 7).1, f);
        assert_ne!(folds_by_group(&groups, 10, 8).1, f);
        assert_eq!(folds_by_group(&[3, 3, 5], 10, 1).0, 2);
    }
}
