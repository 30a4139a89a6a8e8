//! Choosing the split at a node as J48's `C45ModelSelection` and `C45Split` do: multi-way
//! splits on nominal attributes, binary threshold splits on numeric ones (MDL-corrected),
//! the best gain ratio among splits whose information gain is at least the average.

use rayon::prelude::*;

use crate::learn::dataset::{Column, Dataset, MISSING_U8, MISSING_U16};

use super::Inst;
use super::distribution::{
    Distribution, eq, gain_ratio, gr, gr_or_eq, info_gain, old_ent, sm, sm_or_eq,
};

/// The test at an inner node.
#[derive(Debug, Clone, PartialEq)]
pub enum Test {
    /// One branch per declared value of nominal attribute `att`.
    Nominal { att: usize },
    /// Branch 0 for `value <= threshold`, branch 1 for `value > threshold`.
    Numeric { att: usize, threshold: f64 },
}

impl Test {
    pub fn attribute(&self) -> usize {
        match *self {
            Test::Nominal { att } | Test::Numeric { att, .. } => att,
        }
    }

    /// The branch `row` of `data` takes; `None` when its value is missing.
    #[inline]
    pub fn branch(&self, data: &Dataset, row: usize) -> Option<usize> {
        match *self {
            Test::Nominal { att } => data.nominal(att, row),
            Test::Numeric { att, threshold } => {
                data.numeric(att, row).map(|v| usize::from(v > threshold))
            }
        }
    }
}

/// A candidate split of one attribute at a node.
struct Candidate {
    test: Test,
    /// Known-value class counts per branch.
    dist: Distribution,
    info_gain: f64,
    gain_ratio: f64,
}

/// Nodes with fewer rows × attributes than this are evaluated on one thread.
const PARALLEL_WORK: usize = 1 << 17;

/// Split selection for one training set (J48's `C45ModelSelection`).
pub struct Selector<'a> {
    data: &'a Dataset,
    min_obj: f64,
    /// Every attribute is nominal with many values (≥ 0.3 × training rows): J48 then averages
    /// the gain over all attributes; otherwise only over numeric ones and nominal ones with fewer.
    multi_val: bool,
    n_train: f64,
    /// Per numeric attribute, its distinct known training values in ascending order (for
    /// moving a threshold onto the largest training value ≤ the midpoint).
    train_values: Vec<Vec<f64>>,
}

impl<'a> Selector<'a> {
    pub fn new(data: &'a Dataset, rows: &[u32], min_obj: f64) -> Self {
        let n_train = rows.len() as f64;
        let multi_val = data
            .attributes()
            .iter()
            .all(|a| !a.is_numeric() && !sm(a.cardinality() as f64, 0.3 * n_train));
        let train_values = (0..data.num_attributes())
            .map(|a| match data.column(a) {
                Column::Numeric(col) => {
                    let mut v: Vec<f64> = rows
                        .iter()
                        .map(|&r| col[r as usize])
                        .filter(|x| !x.is_nan())
                        .collect();
                    v.sort_by(f64::total_cmp);
                    v.dedup();
                    v
                }
                _ => Vec::new(),
            })
            .collect();
        Self {
            data,
            min_obj,
            multi_val,
            n_train,
            train_values,
        }
    }

    pub fn data(&self) -> &'a Dataset {
        self.data
    }

    /// The split for a node holding `insts`, with its full distribution (rows of missing
    /// value spread over the branches), or `None` for a leaf.
    pub fn select(&self, insts: &[Inst]) -> Option<(Test, Distribution)> {
        let data = self.data;
        let check = Distribution::of_insts(data, insts);
        if sm(check.total(), 2.0 * self.min_obj)
            || eq(check.total(), check.per_class(check.max_class()))
        {
            return None;
        }
        let total_weight = check.total();
        let labels: Vec<u16> = insts
            .iter()
            .map(|i| data.labels()[i.row as usize])
            .collect();
        let unit = insts.iter().all(|i| i.w == 1.0);
        let eval = |a: usize| self.evaluate(a, insts, &labels, unit, total_weight);
        let cands: Vec<Option<Candidate>> = if insts.len() * data.num_attributes() >= PARALLEL_WORK
        {
            (0..data.num_attributes())
                .into_par_iter()
                .map(eval)
                .collect()
        } else {
            (0..data.num_attributes()).map(eval).collect()
        };

        let mut sum_gain = 0.0;
        let mut counted = 0usize;
        for (a, c) in cands.iter().enumerate() {
            if let Some(c) = c {
                let attr = data.attribute(a);
                if attr.is_numeric()
                    || self.multi_val
                    || sm(attr.cardinality() as f64, 0.3 * self.n_train)
                {
                    sum_gain += c.info_gain;
                    counted += 1;
                }
            }
        }
        if counted == 0 {
            return None;
        }
        let average = sum_gain / counted as f64;
        let mut best: Option<&Candidate> = None;
        let mut best_ratio = 0.0;
        for c in cands.iter().flatten() {
            // J48 allows 1e-3 below the average, to stay close to Quinlan's C4.5.
            if c.info_gain >= average - 1e-3 && gr(c.gain_ratio, best_ratio) {
                best = Some(c);
                best_ratio = c.gain_ratio;
            }
        }
        if eq(best_ratio, 0.0) {
            return None;
        }
        let best = best?;
        let mut dist = best.dist.clone();
        let att = best.test.attribute();
        let missing: Vec<(usize, f64)> = insts
            .iter()
            .zip(&labels)
            .filter(|(i, _)| best.test.branch(data, i.row as usize).is_none())
            .map(|(i, &l)| (l as usize, i.w))
            .collect();
        dist.add_missing(&missing);
        let test = match best.test.clone() {
            Test::Numeric { threshold, .. } => {
                // Move the threshold onto the largest training value <= it (whole training set).
                // The comparison is exact: a midpoint of 48.769999… does not move up to 48.77.
                let vals = &self.train_values[att];
                let k = vals.partition_point(|&v| v <= threshold);
                let threshold = if k == 0 { -f64::MAX } else { vals[k - 1] };
                Test::Numeric { att, threshold }
            }
            t => t,
        };
        Some((test, dist))
    }

    fn evaluate(
        &self,
        a: usize,
        insts: &[Inst],
        labels: &[u16],
        unit: bool,
        total_weight: f64,
    ) -> Option<Candidate> {
        let k = self.data.num_classes();
        match self.data.column(a) {
            Column::Numeric(col) => self.evaluate_numeric(a, col, insts, labels, total_weight),
            col => {
                let card = self.data.attribute(a).cardinality();
                let dist = if unit {
                    // Unit weights: count per value and class, totals are exact integer sums.
                    let mut counts = vec![0.0f64; (card + 1) * k];
                    match col {
                        Column::U8(c) => {
                            for (i, &l) in insts.iter().zip(labels) {
                                let v = c[i.row as usize];
                                let b = if v == MISSING_U8 { card } else { v as usize };
                                counts[b * k + l as usize] += 1.0;
                            }
                        }
                        Column::U16(c) => {
                            for (i, &l) in insts.iter().zip(labels) {
                                let v = c[i.row as usize];
                                let b = if v == MISSING_U16 { card } else { v as usize };
                                counts[b * k + l as usize] += 1.0;
                            }
                        }
                        Column::Numeric(_) => unreachable!(),
                    }
                    counts.truncate(card * k);
                    Distribution::from_counts(card, k, counts)
                } else {
                    let mut d = Distribution::new(card, k);
                    for (i, &l) in insts.iter().zip(labels) {
                        if let Some(v) = self.data.nominal(a, i.row as usize) {
                            d.add(v, l as usize, i.w);
                        }
                    }
                    d
                };
                if !dist.check(self.min_obj) {
                    return None;
                }
                let gain = info_gain(&dist, total_weight, old_ent(&dist));
                let ratio = gain_ratio(&dist, total_weight, gain);
                Some(Candidate {
                    test: Test::Nominal { att: a },
                    dist,
                    info_gain: gain,
                    gain_ratio: ratio,
                })
            }
        }
    }

    fn evaluate_numeric(
        &self,
        a: usize,
        col: &[f64],
        insts: &[Inst],
        labels: &[u16],
        total_weight: f64,
    ) -> Option<Candidate> {
        let k = self.data.num_classes();
        let mut known: Vec<(f64, u16, f64)> = insts
            .iter()
            .zip(labels)
            .filter_map(|(i, &l)| {
                let v = col[i.row as usize];
                (!v.is_nan()).then_some((v, l, i.w))
            })
            .collect();
        known.sort_by(|x, y| x.0.total_cmp(&y.0));
        let first_miss = known.len();
        let mut dist = Distribution::new(2, k);
        for &(_, l, w) in &known {
            dist.add(1, l as usize, w);
        }
        // Minimum weight per side: 10% of the known weight per class, within [M, 25].
        let mut min_split = 0.1 * dist.total() / k as f64;
        if sm_or_eq(min_split, self.min_obj) {
            min_split = self.min_obj;
        } else if gr(min_split, 25.0) {
            min_split = 25.0;
        }
        if sm(first_miss as f64, 2.0 * min_split) {
            return None;
        }
        let default_ent = old_ent(&dist);
        let mut best_gain = 0.0;
        let mut split_index: Option<usize> = None;
        let mut candidates = 0usize;
        let mut last = 0;
        for next in 1..first_miss {
            if known[next - 1].0 + 1e-5 < known[next].0 {
                for &(_, l, w) in &known[last..next] {
                    dist.shift(1, 0, l as usize, w);
                }
                if gr_or_eq(dist.per_bag(0), min_split) && gr_or_eq(dist.per_bag(1), min_split) {
                    let g = info_gain(&dist, total_weight, default_ent);
                    if gr(g, best_gain) {
                        best_gain = g;
                        split_index = Some(next - 1);
                    }
                    candidates += 1;
                }
                last = next;
            }
        }
        if candidates == 0 {
            return None;
        }
        // MDL correction: the choice among `candidates` thresholds costs log2(candidates) bits.
        let gain = best_gain - (candidates as f64).ln() / 2f64.ln() / total_weight;
        if sm_or_eq(gain, 0.0) {
            return None;
        }
        let si = split_index?;
        let (lo, hi) = (known[si].0, known[si + 1].0);
        let mut threshold = (hi + lo) / 2.0;
        if threshold == hi {
            threshold = lo;
        }
        let mut dist = Distribution::new(2, k);
        for (j, &(_, l, w)) in known.iter().enumerate() {
            dist.add(usize::from(j > si), l as usize, w);
        }
        let ratio = gain_ratio(&dist, total_weight, gain);
        Some(Candidate {
            test: Test::Numeric { att: a, threshold },
            dist,
            info_gain: gain,
            gain_ratio: ratio,
        })
    }
}

/// Class counts of `insts` at `test`, rows of missing value spread over the branches
/// (Weka's `resetDistribution`).
pub fn distribution_at(test: &Test, bags: usize, data: &Dataset, insts: &[Inst]) -> Distribution {
    let mut d = Distribution::new(bags, data.num_classes());
    let mut missing = Vec::new();
    let labels = data.labels();
    for i in insts {
        let l = labels[i.row as usize] as usize;
        match test.branch(data, i.row as usize) {
            Some(b) => d.add(b, l, i.w),
            None => missing.push((l, i.w)),
        }
    }
    d.add_missing(&missing);
    d
}

/// Sends `insts` down `test`: a row of missing value goes down every branch of non-zero
/// weight with its weight scaled by that branch's share of `dist`.
pub fn split_insts(
    test: &Test,
    dist: &Distribution,
    data: &Dataset,
    insts: &[Inst],
) -> Vec<Vec<Inst>> {
    let nb = dist.num_bags();
    let mut parts: Vec<Vec<Inst>> = vec![Vec::new(); nb];
    let mut shares: Option<Vec<f64>> = None;
    for &i in insts {
        match test.branch(data, i.row as usize) {
            Some(b) => parts[b].push(i),
            None => {
                let s = shares.get_or_insert_with(|| dist.bag_weights());
                for (b, &f) in s.iter().enumerate() {
                    if gr(f, 0.0) {
                        parts[b].push(Inst {
                            row: i.row,
                            w: f * i.w,
                        });
                    }
                }
            }
        }
    }
    parts
}
