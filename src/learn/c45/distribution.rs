//! Class counts per branch ("bags") of a split, and C4.5's entropy-based split criteria
//! (information gain and gain ratio, in bits), with Weka's tolerance rules.

use crate::learn::dataset::Dataset;

use super::Inst;

/// Weka's tolerance for comparing weighted counts (`Utils.SMALL`).
pub const SMALL: f64 = 1e-6;

#[inline]
pub fn eq(a: f64, b: f64) -> bool {
    a == b || ((a - b < SMALL) && (b - a < SMALL))
}
#[inline]
pub fn gr(a: f64, b: f64) -> bool {
    a - b > SMALL
}
#[inline]
pub fn sm(a: f64, b: f64) -> bool {
    b - a > SMALL
}
#[inline]
pub fn gr_or_eq(a: f64, b: f64) -> bool {
    (b - a < SMALL) || (a >= b)
}
#[inline]
pub fn sm_or_eq(a: f64, b: f64) -> bool {
    (a - b < SMALL) || (a <= b)
}

/// Weighted class counts per bag (branch), with per-bag and per-class totals. In files the
/// counts are sparse ([`CompactDistribution`]): most classes of a node are 0, and dense
/// counts made models of many classes tens of MB.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "CompactDistribution", try_from = "CompactDistribution")]
pub struct Distribution {
    k: usize,
    bags: usize,
    /// One allocation per distribution (a tree has one per node): `bags × k` counts
    /// (`bag * k + class`), then the `bags` per-bag totals, then the `k` per-class totals.
    v: Vec<f64>,
    total: f64,
}

/// A [`Distribution`] as stored: the non-zero `(bag × k + class, count)` entries and the
/// non-zero per-class totals, with the per-bag totals and the total as they were (so a
/// tree read back predicts bit for bit as before).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CompactDistribution {
    k: usize,
    per_bag: Vec<f64>,
    nz: Vec<(u32, f64)>,
    per_class: Vec<(u32, f64)>,
    total: f64,
}

fn sparse(v: &[f64]) -> Vec<(u32, f64)> {
    v.iter()
        .enumerate()
        .filter(|(_, x)| **x != 0.0)
        .map(|(i, &x)| (i as u32, x))
        .collect()
}

impl From<Distribution> for CompactDistribution {
    fn from(d: Distribution) -> Self {
        CompactDistribution {
            k: d.k,
            nz: sparse(d.pcb()),
            per_class: sparse(d.per_class_slice()),
            per_bag: d.per_bag_slice().to_vec(),
            total: d.total,
        }
    }
}

impl TryFrom<CompactDistribution> for Distribution {
    type Error = String;

    fn try_from(c: CompactDistribution) -> Result<Self, String> {
        let bags = c.per_bag.len();
        if c.k == 0 || c.k > 65_535 || bags > 65_535 {
            return Err(format!("distribution of {bags} bags × {} classes", c.k));
        }
        let mut d = Distribution::new(bags, c.k);
        let n = bags * c.k;
        for (i, x) in c.nz {
            if i as usize >= n {
                return Err(format!(
                    "count index {i} beyond {bags} bags × {} classes",
                    c.k
                ));
            }
            d.v[i as usize] = x;
        }
        let pc = d.pc();
        for (i, x) in c.per_class {
            if i as usize >= c.k {
                return Err(format!("class {i} beyond {} classes", c.k));
            }
            d.v[pc + i as usize] = x;
        }
        let pb = d.pb();
        d.v[pb..pb + bags].copy_from_slice(&c.per_bag);
        d.total = c.total;
        Ok(d)
    }
}

impl Distribution {
    pub fn new(bags: usize, k: usize) -> Self {
        Self {
            k,
            bags,
            v: vec![0.0; bags * k + bags + k],
            total: 0.0,
        }
    }

    /// Offset of the per-bag totals in `v`.
    #[inline]
    fn pb(&self) -> usize {
        self.bags * self.k
    }

    /// Offset of the per-class totals in `v`.
    #[inline]
    fn pc(&self) -> usize {
        self.bags * (self.k + 1)
    }

    /// The per-bag-per-class counts, `bag * k + class`.
    #[inline]
    fn pcb(&self) -> &[f64] {
        &self.v[..self.pb()]
    }

    #[inline]
    fn per_bag_slice(&self) -> &[f64] {
        &self.v[self.pb()..self.pc()]
    }

    #[inline]
    fn per_class_slice(&self) -> &[f64] {
        &self.v[self.pc()..]
    }

    /// One bag holding all of `insts`.
    pub fn of_insts(data: &Dataset, insts: &[Inst]) -> Self {
        let mut d = Self::new(1, data.num_classes());
        let labels = data.labels();
        for i in insts {
            d.add(0, labels[i.row as usize] as usize, i.w);
        }
        d
    }

    /// Builds a distribution from raw per-bag-per-class counts; totals are summed from them.
    pub fn from_counts(bags: usize, k: usize, pcb: Vec<f64>) -> Self {
        let mut v = pcb;
        debug_assert_eq!(v.len(), bags * k);
        v.resize(bags * k + bags + k, 0.0);
        let (counts, totals) = v.split_at_mut(bags * k);
        let (per_bag, per_class) = totals.split_at_mut(bags);
        for b in 0..bags {
            for c in 0..k {
                per_bag[b] += counts[b * k + c];
                per_class[c] += counts[b * k + c];
            }
        }
        let total = per_class.iter().sum();
        Self { k, bags, v, total }
    }

    #[inline]
    pub fn add(&mut self, bag: usize, class: usize, w: f64) {
        let (pb, pc) = (self.pb(), self.pc());
        self.v[bag * self.k + class] += w;
        self.v[pb + bag] += w;
        self.v[pc + class] += w;
        self.total += w;
    }

    /// Moves weight `w` of `class` from bag `from` to bag `to`.
    #[inline]
    pub fn shift(&mut self, from: usize, to: usize, class: usize, w: f64) {
        let pb = self.pb();
        self.v[from * self.k + class] -= w;
        self.v[to * self.k + class] += w;
        self.v[pb + from] -= w;
        self.v[pb + to] += w;
    }

    /// Spreads rows whose split attribute is missing over all bags in proportion to the bags'
    /// known weights (evenly when there are none), so the model keeps the node's full counts.
    pub fn add_missing(&mut self, missing: &[(usize, f64)]) {
        if missing.is_empty() {
            return;
        }
        let nb = self.bags;
        let probs: Vec<f64> = if eq(self.total, 0.0) {
            vec![1.0 / nb as f64; nb]
        } else {
            self.per_bag_slice()
                .iter()
                .map(|&b| b / self.total)
                .collect()
        };
        let (pb, pc) = (self.pb(), self.pc());
        for &(class, w) in missing {
            self.v[pc + class] += w;
            self.total += w;
            for (j, p) in probs.iter().enumerate() {
                let nw = p * w;
                self.v[j * self.k + class] += nw;
                self.v[pb + j] += nw;
            }
        }
    }

    pub fn num_bags(&self) -> usize {
        self.bags
    }
    pub fn num_classes(&self) -> usize {
        self.k
    }
    pub fn total(&self) -> f64 {
        self.total
    }
    pub fn per_bag(&self, b: usize) -> f64 {
        self.per_bag_slice()[b]
    }
    pub fn per_class(&self, c: usize) -> f64 {
        self.per_class_slice()[c]
    }
    pub fn per_class_per_bag(&self, b: usize, c: usize) -> f64 {
        self.pcb()[b * self.k + c]
    }

    /// Class with the largest weight (first one within tolerance order, as Weka).
    pub fn max_class(&self) -> usize {
        let (mut best, mut max) = (0, 0.0);
        for (c, &w) in self.per_class_slice().iter().enumerate() {
            if gr(w, max) {
                max = w;
                best = c;
            }
        }
        best
    }

    /// Majority class in bag `b`; the overall one when the bag is empty.
    pub fn max_class_in_bag(&self, b: usize) -> usize {
        if !gr(self.per_bag(b), 0.0) {
            return self.max_class();
        }
        let (mut best, mut max) = (0, 0.0);
        for c in 0..self.k {
            let w = self.v[b * self.k + c];
            if gr(w, max) {
                max = w;
                best = c;
            }
        }
        best
    }

    /// Bag with the largest weight (the last one among equals, as Weka's `maxBag`).
    pub fn max_bag(&self) -> usize {
        let (mut best, mut max) = (usize::MAX, 0.0);
        for (b, &w) in self.per_bag_slice().iter().enumerate() {
            if gr_or_eq(w, max) {
                max = w;
                best = b;
            }
        }
        best
    }

    /// Weight not of the majority class.
    pub fn num_incorrect(&self) -> f64 {
        self.total - self.per_class(self.max_class())
    }

    /// Weight in bag `b` not of that bag's majority class.
    pub fn num_incorrect_in_bag(&self, b: usize) -> f64 {
        self.per_bag(b) - self.v[b * self.k + self.max_class_in_bag(b)]
    }

    /// At least two bags hold `min` weight or more (J48's `-M` rule).
    pub fn check(&self, min: f64) -> bool {
        self.per_bag_slice()
            .iter()
            .filter(|&&w| gr_or_eq(w, min))
            .count()
            > 1
    }

    /// Probability of `class` over all bags (0 when empty).
    pub fn prob(&self, class: usize) -> f64 {
        if !eq(self.total, 0.0) {
            self.per_class(class) / self.total
        } else {
            0.0
        }
    }

    /// Probability of `class` in bag `b`, falling back to the overall one when the bag is empty.
    pub fn prob_in_bag(&self, class: usize, b: usize) -> f64 {
        let pb = self.per_bag(b);
        if gr(pb, 0.0) {
            self.v[b * self.k + class] / pb
        } else {
            self.prob(class)
        }
    }

    /// Fraction of the weight in each bag: how a row with a missing value is split.
    pub fn bag_weights(&self) -> Vec<f64> {
        self.per_bag_slice()
            .iter()
            .map(|&b| b / self.total)
            .collect()
    }
}

/// `x·log2(x)`, 0 below Weka's 1e-6 cut-off.
#[inline]
pub fn log_func(x: f64) -> f64 {
    if x < 1e-6 {
        0.0
    } else {
        x * x.ln() / std::f64::consts::LN_2
    }
}

/// Entropy of the class counts before the split, times the known weight.
pub fn old_ent(d: &Distribution) -> f64 {
    let mut s = 0.0;
    for &w in d.per_class_slice() {
        s += log_func(w);
    }
    log_func(d.total) - s
}

/// Weighted entropy of the class counts after the split, times the known weight.
pub fn new_ent(d: &Distribution) -> f64 {
    let mut s = 0.0;
    let (pcb, per_bag) = (d.pcb(), d.per_bag_slice());
    for b in 0..d.bags {
        for &w in &pcb[b * d.k..(b + 1) * d.k] {
            s += log_func(w);
        }
        s -= log_func(per_bag[b]);
    }
    -s
}

/// Information gain per row, scaled by the known fraction (C4.5's treatment of missing values).
/// `old` is the entropy before the split; `total_weight` includes rows with a missing value.
pub fn info_gain(d: &Distribution, total_weight: f64, old: f64) -> f64 {
    let mut numerator = old - new_ent(d);
    if eq(numerator, 0.0) {
        return 0.0;
    }
    let unknown_rate = (total_weight - d.total) / total_weight;
    numerator *= 1.0 - unknown_rate;
    numerator / d.total
}

/// Split information, with the rows of missing value as a bag of their own.
fn split_ent(d: &Distribution, total_weight: f64) -> f64 {
    let mut s = 0.0;
    let unknown = total_weight - d.total;
    if gr(d.total, 0.0) {
        for &b in d.per_bag_slice() {
            s -= log_func(b);
        }
        s -= log_func(unknown);
        s += log_func(total_weight);
    }
    s
}

/// Gain ratio of a split with information gain `gain` (0 for a trivial split).
pub fn gain_ratio(d: &Distribution, total_weight: f64, gain: f64) -> f64 {
    let denom = split_ent(d, total_weight);
    if eq(denom, 0.0) {
        return 0.0;
    }
    gain / (denom / total_weight)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_bag_takes_the_last_of_equals_and_max_class_the_first() {
        let d = Distribution::from_counts(3, 2, vec![2.0, 1.0, 1.0, 2.0, 0.0, 0.0]);
        assert_eq!(d.max_bag(), 1);
        assert_eq!(d.max_class(), 0);
        assert_eq!(d.max_class_in_bag(1), 1);
        assert_eq!(d.max_class_in_bag(2), 0);
        assert_eq!(d.num_incorrect_in_bag(0), 1.0);
        assert!(d.check(3.0));
        assert!(!d.check(3.5));
    }

    #[test]
    fn gain_of_a_perfect_binary_split_is_one_bit() {
        let d = Distribution::from_counts(2, 2, vec![4.0, 0.0, 0.0, 4.0]);
        let g = info_gain(&d, 8.0, old_ent(&d));
        assert!((g - 1.0).abs() < 1e-12);
        assert!((gain_ratio(&d, 8.0, g) - 1.0).abs() < 1e-12);
        // A quarter of the weight unknown scales the gain by 3/4.
        let g = info_gain(&d, 32.0 / 3.0, old_ent(&d));
        assert!((g - 0.75).abs() < 1e-12);
    }
}
