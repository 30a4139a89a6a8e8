//! Scores of a classifier on labelled rows: confusion matrix, accuracy, Gorodkin's multi-class
//! Matthews correlation R_K, per-class precision and recall.

/// A K×K confusion matrix: `counts[true][predicted]` (weighted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Confusion {
    k: usize,
    counts: Vec<f64>,
}

impl Confusion {
    pub fn new(k: usize) -> Self {
        Self {
            k,
            counts: vec![0.0; k * k],
        }
    }

    /// From parallel slices of true and predicted class indices, each row weight 1.
    pub fn from_labels(k: usize, truth: &[usize], predicted: &[usize]) -> Self {
        let mut m = Self::new(k);
        for (&t, &p) in truth.iter().zip(predicted) {
            m.add(t, p, 1.0);
        }
        m
    }

    /// From a matrix given row by row (`rows[true][predicted]`).
    pub fn from_matrix(rows: &[Vec<f64>]) -> Self {
        let k = rows.len();
        let mut m = Self::new(k);
        for (t, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), k, "confusion matrix must be square");
            for (p, &c) in r.iter().enumerate() {
                m.counts[t * k + p] = c;
            }
        }
        m
    }

    pub fn add(&mut self, truth: usize, predicted: usize, w: f64) {
        self.counts[truth * self.k + predicted] += w;
    }

    /// Adds another matrix of the same size (e.g. pooling cross-validation folds).
    pub fn merge(&mut self, other: &Confusion) {
        assert_eq!(self.k, other.k);
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
    }

    pub fn num_classes(&self) -> usize {
        self.k
    }

    pub fn get(&self, truth: usize, predicted: usize) -> f64 {
        self.counts[truth * self.k + predicted]
    }

    pub fn total(&self) -> f64 {
        self.counts.iter().sum()
    }

    pub fn correct(&self) -> f64 {
        (0..self.k).map(|i| self.get(i, i)).sum()
    }

    /// Fraction of rows predicted correctly (0 for an empty matrix).
    pub fn accuracy(&self) -> f64 {
        let s = self.total();
        if s == 0.0 { 0.0 } else { self.correct() / s }
    }

    /// How often class `c` truly occurs (row sum).
    pub fn true_count(&self, c: usize) -> f64 {
        (0..self.k).map(|l| self.get(c, l)).sum()
    }

    /// How often class `c` is predicted (column sum).
    pub fn predicted_count(&self, c: usize) -> f64 {
        (0..self.k).map(|l| self.get(l, c)).sum()
    }

    /// Gorodkin's R_K (2004):
    /// `(c·s − Σ p_k t_k) / sqrt((s² − Σ p_k²)(s² − Σ t_k²))`, 0 when the denominator is 0.
    /// For K = 2 it is the ordinary Matthews correlation coefficient.
    pub fn r_k(&self) -> f64 {
        let s = self.total();
        let c = self.correct();
        let (mut pt, mut pp, mut tt) = (0.0, 0.0, 0.0);
        for k in 0..self.k {
            let (t, p) = (self.true_count(k), self.predicted_count(k));
            pt += p * t;
            pp += p * p;
            tt += t * t;
        }
        let denom = ((s * s - pp) * (s * s - tt)).sqrt();
        if denom == 0.0 {
            0.0
        } else {
            (c * s - pt) / denom
        }
    }

    /// Matthews correlation of class `c` against the rest (one-vs-rest), 0 when undefined:
    /// how well the classifier tells `c` apart, the search's per-action-class score.
    pub fn mcc(&self, c: usize) -> f64 {
        let n = self.total();
        let tp = self.get(c, c);
        let fp = self.predicted_count(c) - tp;
        let fn_ = self.true_count(c) - tp;
        let tn = n - tp - fp - fn_;
        let den = ((tp + fp) * (tp + fn_) * (tn + fp) * (tn + fn_)).sqrt();
        if den > 0.0 {
            (tp * tn - fp * fn_) / den
        } else {
            0.0
        }
    }

    /// Precision of class `c`: correct among rows predicted `c` (0 when never predicted).
    pub fn precision(&self, c: usize) -> f64 {
        let p = self.predicted_count(c);
        if p == 0.0 { 0.0 } else { self.get(c, c) / p }
    }

    /// Recall of class `c`: correct among rows truly `c` (0 when it never occurs).
    pub fn recall(&self, c: usize) -> f64 {
        let t = self.true_count(c);
        if t == 0.0 { 0.0 } else { self.get(c, c) / t }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_vs_rest_mcc_by_hand() {
        // Class 1: tp 40, fn 10, fp 5, tn 45.
        let c = Confusion::from_matrix(&[vec![45.0, 5.0], vec![10.0, 40.0]]);
        let mcc = (40.0 * 45.0 - 5.0 * 10.0) / (45.0f64 * 50.0 * 50.0 * 55.0).sqrt();
        assert!((c.mcc(1) - mcc).abs() < 1e-12);
        // For two classes R_K equals the MCC.
        assert!((c.r_k() - mcc).abs() < 1e-12);
        // A class never predicted nor present: undefined, 0.
        assert_eq!(
            Confusion::from_matrix(&[vec![3.0, 0.0], vec![0.0, 0.0]]).mcc(1),
            0.0
        );
    }
}
