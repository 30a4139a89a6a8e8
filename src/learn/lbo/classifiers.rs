//! The learners the representation search fits thousands of times, and that a behaviour
//! model stores: a C4.5 decision tree, naive Bayes and k-nearest-neighbour, all on
//! [`Table`] rows, all serialisable, all predicting a class distribution without
//! allocating.
//!
//! The tree is C4.5 (Quinlan 1993) as the search needs it: gain ratio among the attributes
//! of at least average gain, multi-way splits on categorical attributes, binary threshold
//! splits on numeric ones (with C4.5's log2(thresholds)/N gain correction), minimum
//! objects per leaf, pessimistic-error pruning by subtree replacement with confidence
//! factor CF. Simplification: no subtree raising and no fractional cases for missing
//! values (our features are never missing) — the J48-parity tree is `learn::c45`.

use super::observed::Table;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Hyper-parameters of a learner (what the search samples besides the representation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "learner", rename_all = "snake_case")]
pub enum LearnerParams {
    C45 {
        /// Pruning confidence factor (0 < CF ≤ 0.5; Weka's default 0.25).
        cf: f32,
        /// Minimum cases per leaf (Weka's default 2).
        min_obj: u32,
    },
    Nb {
        /// Laplace (additive) smoothing of categorical counts.
        alpha: f32,
    },
    Knn {
        /// Neighbours voting.
        k: u8,
        /// Whether features are weighted by their information gain on the class.
        weighted: bool,
    },
}

impl LearnerParams {
    /// The learner's name: `c45`, `nb`, `knn`.
    pub fn name(&self) -> &'static str {
        match self {
            LearnerParams::C45 { .. } => "c45",
            LearnerParams::Nb { .. } => "nb",
            LearnerParams::Knn { .. } => "knn",
        }
    }

    /// The default hyper-parameters of a learner by name.
    pub fn default_for(name: &str) -> Option<Self> {
        Some(match name {
            "c45" | "j48" => LearnerParams::C45 {
                cf: 0.25,
                min_obj: 2,
            },
            "nb" => LearnerParams::Nb { alpha: 1.0 },
            "knn" => LearnerParams::Knn {
                k: 5,
                weighted: true,
            },
            _ => return None,
        })
    }

    /// Fits on rows `rows` of `t` (rows with an out-of-range label are skipped).
    pub fn fit(&self, t: &Table, rows: &[u32]) -> Classifier {
        let rows: Vec<u32> = rows
            .iter()
            .copied()
            .filter(|&r| (t.y[r as usize] as usize) < t.classes)
            .collect();
        match *self {
            LearnerParams::C45 { cf, min_obj } => {
                Classifier::Tree(Tree::fit(t, &rows, cf, min_obj))
            }
            LearnerParams::Nb { alpha } => Classifier::Bayes(Bayes::fit(t, &rows, alpha)),
            LearnerParams::Knn { k, weighted } => Classifier::Knn(Knn::fit(t, &rows, k, weighted)),
        }
    }
}

/// A fitted classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Classifier {
    Tree(Tree),
    Bayes(Bayes),
    Knn(Knn),
}

impl Classifier {
    /// Number of classes.
    pub fn classes(&self) -> usize {
        match self {
            Classifier::Tree(t) => t.classes,
            Classifier::Bayes(b) => b.classes,
            Classifier::Knn(k) => k.classes,
        }
    }

    /// Number of features a row must have.
    pub fn width(&self) -> usize {
        match self {
            Classifier::Tree(t) => t.width,
            Classifier::Bayes(b) => b.cards.len(),
            Classifier::Knn(k) => k.cards.len(),
        }
    }

    /// Writes the class distribution of row `x` into `dist` (length [`classes`](Self::classes)), summing to 1.
    pub fn distribution(&self, x: &[f32], dist: &mut [f32]) {
        match self {
            Classifier::Tree(t) => t.distribution(x, dist),
            Classifier::Bayes(b) => b.distribution(x, dist),
            Classifier::Knn(k) => k.distribution(x, dist),
        }
    }

    /// The most probable class of row `x` (lowest index on ties) and its probability;
    /// `dist` is scratch space of length [`classes`](Self::classes).
    pub fn predict(&self, x: &[f32], dist: &mut [f32]) -> (u16, f32) {
        self.distribution(x, dist);
        argmax(dist)
    }
}

/// Index and value of the largest entry (the first on ties).
pub fn argmax(d: &[f32]) -> (u16, f32) {
    let mut best = (0u16, f32::NEG_INFINITY);
    for (i, &p) in d.iter().enumerate() {
        if p > best.1 {
            best = (i as u16, p);
        }
    }
    best
}

fn class_counts(t: &Table, rows: &[u32]) -> Vec<f64> {
    let mut c = vec![0.0; t.classes];
    for &r in rows {
        c[t.y[r as usize] as usize] += 1.0;
    }
    c
}

fn entropy(counts: &[f64], n: f64) -> f64 {
    if n <= 0.0 {
        return 0.0;
    }
    let mut h = 0.0;
    for &c in counts {
        if c > 0.0 {
            let p = c / n;
            h -= p * p.log2();
        }
    }
    h
}

// ---------------------------------------------------------------- C4.5

/// A node of a [`Tree`], stored flat; children are indices into [`Tree::nodes`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "node", rename_all = "snake_case")]
pub enum Node {
    /// Class counts of the training cases that reached it (an empty branch, which no
    /// training case reached, predicts with its parent's counts and has `cases` = 0).
    Leaf {
        #[serde(with = "sparse_counts")]
        counts: Vec<f32>,
        cases: f32,
    },
    /// One child per value of categorical feature `feature`.
    Cat { feature: u16, children: Vec<u32> },
    /// `x[feature] <= threshold` goes to `le`, else `gt`.
    Num {
        feature: u16,
        threshold: f32,
        le: u32,
        gt: u32,
    },
}

/// Leaf class counts in files as `{"n": classes, "nz": [[class, count], …]}`: most of a
/// leaf's classes are 0, and dense arrays made models of many classes tens of MB.
mod sparse_counts {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Sparse {
        n: usize,
        nz: Vec<(u32, f32)>,
    }

    pub fn serialize<S: Serializer>(c: &[f32], s: S) -> Result<S::Ok, S::Error> {
        Sparse {
            n: c.len(),
            nz: c
                .iter()
                .enumerate()
                .filter(|(_, x)| **x != 0.0)
                .map(|(i, &x)| (i as u32, x))
                .collect(),
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        let sp = Sparse::deserialize(d)?;
        if sp.n > 65_535 {
            return Err(serde::de::Error::custom(format!(
                "{} classes in a leaf",
                sp.n
            )));
        }
        let mut v = vec![0.0; sp.n];
        for (i, x) in sp.nz {
            *v.get_mut(i as usize).ok_or_else(|| {
                serde::de::Error::custom(format!("class {i} of a leaf with {} classes", sp.n))
            })? = x;
        }
        Ok(v)
    }
}

/// A C4.5 decision tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tree {
    pub classes: usize,
    pub width: usize,
    /// The root is node 0.
    pub nodes: Vec<Node>,
}

/// A tree under construction (children boxed, for pruning).
enum Grow {
    Leaf(Vec<f64>),
    Cat(u16, Vec<Grow>, Vec<f64>),
    Num(u16, f32, Box<Grow>, Box<Grow>, Vec<f64>),
}

impl Grow {
    fn counts(&self) -> &[f64] {
        match self {
            Grow::Leaf(c) | Grow::Cat(_, _, c) | Grow::Num(_, _, _, _, c) => c,
        }
    }
}

/// Inverse of the standard normal distribution function (Acklam's rational
/// approximation, relative error below 1.2e-9).
fn normal_inverse(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// C4.5's pessimistic extra errors of a leaf with `n` cases and `e` errors at
/// confidence `cf` (the upper confidence limit of the binomial, minus `e`).
fn added_errors(n: f64, e: f64, cf: f64) -> f64 {
    if n <= 0.0 {
        return 0.0;
    }
    if e < 1.0 {
        let base = n * (1.0 - cf.powf(1.0 / n));
        if e == 0.0 {
            return base;
        }
        return base + e * (added_errors(n, 1.0, cf) - base);
    }
    if e + 0.5 >= n {
        return (n - e).max(0.0);
    }
    let z = normal_inverse(1.0 - cf);
    let f = (e + 0.5) / n;
    let r = (f + z * z / (2.0 * n) + z * (f / n - f * f / n + z * z / (4.0 * n * n)).sqrt())
        / (1.0 + z * z / n);
    r * n - e
}

fn leaf_errors(counts: &[f64], cf: f64) -> f64 {
    let n: f64 = counts.iter().sum();
    let max = counts.iter().cloned().fold(0.0, f64::max);
    let e = n - max;
    e + added_errors(n, e, cf)
}

struct Builder<'a> {
    t: &'a Table,
    min_obj: f64,
    /// The numeric features (indices into the table's features).
    numeric: Vec<usize>,
    /// Child of each row in the split being made (scratch, indexed by table row).
    mark: Vec<u32>,
}

impl Builder<'_> {
    fn value(&self, r: u32, f: usize) -> f32 {
        self.t.x[r as usize * self.t.width() + f]
    }

    /// The rows of each child, each numeric feature's sorted rows kept sorted: splitting
    /// a presorted list by child preserves order, so a tree sorts each feature once.
    fn split_sorted(&mut self, sorted: &[Vec<u32>], children: usize) -> Vec<Vec<Vec<u32>>> {
        let mut out: Vec<Vec<Vec<u32>>> = (0..children)
            .map(|_| vec![Vec::new(); sorted.len()])
            .collect();
        for (j, list) in sorted.iter().enumerate() {
            for &r in list {
                out[self.mark[r as usize] as usize][j].push(r);
            }
        }
        out
    }

    /// Grows a subtree on `rows`; `sorted[j]` holds the same rows sorted by numeric
    /// feature `numeric[j]`.
    fn grow(&mut self, rows: &mut [u32], sorted: Vec<Vec<u32>>, depth: u32) -> Grow {
        let t = self.t;
        let counts = class_counts(t, rows);
        let n = rows.len() as f64;
        let max = counts.iter().cloned().fold(0.0, f64::max);
        if n < 2.0 * self.min_obj || max == n || depth > 64 {
            return Grow::Leaf(counts);
        }
        let h = entropy(&counts, n);
        // Candidate splits: (feature, threshold or NaN for categorical, gain, split info).
        let mut cands: Vec<(usize, f32, f64, f64)> = Vec::new();
        let k = t.classes;
        let mut buf = Vec::new();
        for (f, feat) in t.features.iter().enumerate() {
            if feat.card == 0 {
                continue;
            }
            let card = feat.card as usize;
            buf.clear();
            buf.resize(card * k, 0.0f64);
            for &r in rows.iter() {
                let v = self.value(r, f) as usize;
                buf[v * k + t.y[r as usize] as usize] += 1.0;
            }
            let mut rem = 0.0;
            let mut split = 0.0;
            let mut big = 0;
            for v in 0..card {
                let c = &buf[v * k..(v + 1) * k];
                let nv: f64 = c.iter().sum();
                if nv > 0.0 {
                    rem += nv / n * entropy(c, nv);
                    split -= nv / n * (nv / n).log2();
                }
                if nv >= self.min_obj {
                    big += 1;
                }
            }
            if big >= 2 {
                cands.push((f, f32::NAN, h - rem, split));
            }
        }
        for (j, &f) in self.numeric.iter().enumerate() {
            if let Some(c) = self.best_threshold(&sorted[j], f, h, &counts) {
                cands.push(c);
            }
        }
        let positive: Vec<_> = cands.iter().filter(|c| c.2 > 1e-10).collect();
        if positive.is_empty() {
            return Grow::Leaf(counts);
        }
        let avg = positive.iter().map(|c| c.2).sum::<f64>() / positive.len() as f64;
        let mut best: Option<(usize, f32, f64)> = None;
        for c in &positive {
            if c.2 + 1e-10 < avg || c.3 <= 1e-10 {
                continue;
            }
            let ratio = c.2 / c.3;
            if best.is_none_or(|b| ratio > b.2) {
                best = Some((c.0, c.1, ratio));
            }
        }
        let Some((f, thr, _)) = best else {
            return Grow::Leaf(counts);
        };
        if thr.is_nan() {
            let card = t.features[f].card as usize;
            if !self.mark.is_empty() {
                for &r in rows.iter() {
                    self.mark[r as usize] = self.value(r, f) as u32;
                }
            }
            let mut child_sorted = self.split_sorted(&sorted, card).into_iter();
            drop(sorted);
            rows.sort_by_key(|&r| self.value(r, f) as u32);
            let mut children = Vec::with_capacity(card);
            let mut start = 0;
            for v in 0..card {
                let cs = child_sorted.next().unwrap_or_default();
                let mut end = start;
                while end < rows.len() && self.value(rows[end], f) as usize == v {
                    end += 1;
                }
                if end == start {
                    // An empty branch predicts as its parent (C4.5).
                    children.push(Grow::Leaf(counts.iter().map(|_| 0.0).collect()));
                } else {
                    children.push(self.grow(&mut rows[start..end], cs, depth + 1));
                }
                start = end;
            }
            Grow::Cat(f as u16, children, counts)
        } else {
            let mut le: Vec<u32> = Vec::new();
            let mut gt: Vec<u32> = Vec::new();
            for &r in rows.iter() {
                let left = self.value(r, f) <= thr;
                if let Some(m) = self.mark.get_mut(r as usize) {
                    *m = (!left) as u32;
                }
                if left { le.push(r) } else { gt.push(r) }
            }
            let mut cs = self.split_sorted(&sorted, 2).into_iter();
            drop(sorted);
            let (sl, sg) = (cs.next().unwrap_or_default(), cs.next().unwrap_or_default());
            let a = self.grow(&mut le, sl, depth + 1);
            let b = self.grow(&mut gt, sg, depth + 1);
            Grow::Num(f as u16, thr, Box::new(a), Box::new(b), counts)
        }
    }

    /// The best binary threshold of numeric feature `f` over `order` (the node's rows
    /// sorted by f) — C4.5: midpoints between distinct values, both sides ≥ min_obj, gain
    /// corrected by log2(thresholds)/N.
    fn best_threshold(
        &self,
        order: &[u32],
        f: usize,
        h: f64,
        total: &[f64],
    ) -> Option<(usize, f32, f64, f64)> {
        let t = self.t;
        let n = order.len() as f64;
        if order.len() < 2 {
            return None;
        }
        let w = t.width();
        let x = &t.x;
        let mut left = vec![0.0; t.classes];
        let mut right = total.to_vec();
        let mut best: Option<(f64, f32, f64)> = None;
        let mut distinct = 0usize;
        for i in 0..order.len() - 1 {
            let r = order[i];
            let c = t.y[r as usize] as usize;
            left[c] += 1.0;
            right[c] -= 1.0;
            let v = x[r as usize * w + f];
            let next = x[order[i + 1] as usize * w + f];
            if next <= v {
                continue;
            }
            distinct += 1;
            let nl = (i + 1) as f64;
            let nr = n - nl;
            if nl < self.min_obj || nr < self.min_obj {
                continue;
            }
            let gain = h - (nl / n) * entropy(&left, nl) - (nr / n) * entropy(&right, nr);
            if best.is_none_or(|b| gain > b.0) {
                best = Some((gain, (v + next) / 2.0, nl));
            }
        }
        let (gain, thr, nl) = best?;
        let gain = gain - (distinct.max(1) as f64).log2() / n;
        let nr = n - nl;
        let split = -(nl / n) * (nl / n).log2() - (nr / n) * (nr / n).log2();
        Some((f, thr, gain, split))
    }
}

/// Prunes by subtree replacement; returns the subtree's estimated errors.
fn prune(g: &mut Grow, cf: f64) -> f64 {
    let as_leaf = leaf_errors(g.counts(), cf);
    let sub = match g {
        Grow::Leaf(_) => return as_leaf,
        Grow::Cat(_, ch, _) => ch.iter_mut().map(|c| prune(c, cf)).sum::<f64>(),
        Grow::Num(_, _, a, b, _) => prune(a, cf) + prune(b, cf),
    };
    if as_leaf <= sub + 0.1 {
        *g = Grow::Leaf(g.counts().to_vec());
        as_leaf
    } else {
        sub
    }
}

impl Tree {
    /// Grows and prunes a tree on `rows` of `t`.
    pub fn fit(t: &Table, rows: &[u32], cf: f32, min_obj: u32) -> Tree {
        let numeric: Vec<usize> = (0..t.width())
            .filter(|&f| t.features[f].card == 0)
            .collect();
        let w = t.width();
        let sorted: Vec<Vec<u32>> = numeric
            .iter()
            .map(|&f| {
                let mut o = rows.to_vec();
                o.sort_by(|&a, &b| t.x[a as usize * w + f].total_cmp(&t.x[b as usize * w + f]));
                o
            })
            .collect();
        let mut b = Builder {
            t,
            min_obj: min_obj.max(1) as f64,
            numeric,
            mark: if sorted.is_empty() {
                Vec::new()
            } else {
                vec![0; t.len()]
            },
        };
        let mut rows = rows.to_vec();
        let mut g = b.grow(&mut rows, sorted, 0);
        prune(&mut g, (cf as f64).clamp(1e-6, 0.5));
        let mut tree = Tree {
            classes: t.classes,
            width: t.width(),
            nodes: Vec::new(),
        };
        tree.flatten(&g, None);
        tree
    }

    fn flatten(&mut self, g: &Grow, parent: Option<&[f64]>) -> u32 {
        let id = self.nodes.len() as u32;
        self.nodes.push(Node::Leaf {
            counts: Vec::new(),
            cases: 0.0,
        });
        let node = match g {
            Grow::Leaf(c) => {
                let n: f64 = c.iter().sum();
                let c = match parent {
                    Some(p) if n == 0.0 => p,
                    _ => c,
                };
                Node::Leaf {
                    counts: c.iter().map(|&x| x as f32).collect(),
                    cases: n as f32,
                }
            }
            Grow::Cat(f, ch, c) => Node::Cat {
                feature: *f,
                children: ch.iter().map(|x| self.flatten(x, Some(c))).collect(),
            },
            Grow::Num(f, thr, a, b, c) => {
                let le = self.flatten(a, Some(c));
                let gt = self.flatten(b, Some(c));
                Node::Num {
                    feature: *f,
                    threshold: *thr,
                    le,
                    gt,
                }
            }
        };
        self.nodes[id as usize] = node;
        id
    }

    /// The leaf a row reaches.
    pub fn leaf(&self, x: &[f32]) -> usize {
        let mut i = 0usize;
        loop {
            match &self.nodes[i] {
                Node::Leaf { .. } => return i,
                Node::Cat { feature, children } => {
                    let v = x[*feature as usize] as usize;
                    match children.get(v) {
                        Some(&c) => i = c as usize,
                        None => return i, // unseen value: treat the node as a leaf
                    }
                }
                Node::Num {
                    feature,
                    threshold,
                    le,
                    gt,
                } => {
                    i = if x[*feature as usize] <= *threshold {
                        *le as usize
                    } else {
                        *gt as usize
                    }
                }
            }
        }
    }

    /// Laplace-smoothed class frequencies of the leaf a row reaches.
    pub fn distribution(&self, x: &[f32], dist: &mut [f32]) {
        let i = self.leaf(x);
        match &self.nodes[i] {
            Node::Leaf { counts, .. } => {
                let n: f32 = counts.iter().sum();
                let k = counts.len() as f32;
                for (d, &c) in dist.iter_mut().zip(counts) {
                    *d = (c + 1.0) / (n + k);
                }
            }
            _ => dist.iter_mut().for_each(|d| *d = 1.0 / self.classes as f32),
        }
    }

    /// Number of leaves.
    pub fn leaves(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| matches!(n, Node::Leaf { .. }))
            .count()
    }
}

// ---------------------------------------------------------------- naive Bayes

/// Naive Bayes: categorical features with additive smoothing, numeric ones Gaussian.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bayes {
    pub classes: usize,
    /// Cardinality of each feature (0 = numeric).
    pub cards: Vec<u16>,
    /// ln P(class), smoothed.
    pub log_prior: Vec<f32>,
    /// Per feature: categorical, `ln P(v | c)` at `[v * classes + c]`; numeric,
    /// `(mean, sd)` pairs per class at `[2c]`, `[2c + 1]`.
    pub tables: Vec<Vec<f32>>,
}

impl Bayes {
    pub fn fit(t: &Table, rows: &[u32], alpha: f32) -> Bayes {
        let k = t.classes;
        let alpha = alpha.max(1e-3) as f64;
        let counts = class_counts(t, rows);
        let n: f64 = counts.iter().sum();
        let log_prior = counts
            .iter()
            .map(|&c| ((c + 1.0) / (n + k as f64)).ln() as f32)
            .collect();
        let w = t.width();
        let mut tables = Vec::with_capacity(w);
        for (f, feat) in t.features.iter().enumerate() {
            if feat.card > 0 {
                let card = feat.card as usize;
                let mut c = vec![0.0f64; card * k];
                for &r in rows {
                    let v = t.x[r as usize * w + f] as usize;
                    c[v * k + t.y[r as usize] as usize] += 1.0;
                }
                let mut table = vec![0.0f32; card * k];
                for v in 0..card {
                    for cl in 0..k {
                        table[v * k + cl] = ((c[v * k + cl] + alpha)
                            / (counts[cl] + alpha * card as f64))
                            .ln() as f32;
                    }
                }
                tables.push(table);
            } else {
                let mut s = vec![0.0f64; 2 * k];
                for &r in rows {
                    let v = t.x[r as usize * w + f] as f64;
                    let c = t.y[r as usize] as usize;
                    s[2 * c] += v;
                    s[2 * c + 1] += v * v;
                }
                let mut table = vec![0.0f32; 2 * k];
                for c in 0..k {
                    let m = if counts[c] > 0.0 {
                        s[2 * c] / counts[c]
                    } else {
                        0.0
                    };
                    let var = if counts[c] > 0.0 {
                        (s[2 * c + 1] / counts[c] - m * m).max(0.0)
                    } else {
                        0.0
                    };
                    table[2 * c] = m as f32;
                    // Floor the spread so a constant feature does not zero a class.
                    table[2 * c + 1] = var.sqrt().max(1e-2) as f32;
                }
                tables.push(table);
            }
        }
        Bayes {
            classes: k,
            cards: t.features.iter().map(|f| f.card).collect(),
            log_prior,
            tables,
        }
    }

    pub fn distribution(&self, x: &[f32], dist: &mut [f32]) {
        let k = self.classes;
        dist.copy_from_slice(&self.log_prior);
        for (f, table) in self.tables.iter().enumerate() {
            if self.cards[f] > 0 {
                let v = (x[f] as usize).min(self.cards[f] as usize - 1);
                for (d, &l) in dist.iter_mut().zip(&table[v * k..(v + 1) * k]) {
                    *d += l;
                }
            } else {
                for (c, d) in dist.iter_mut().enumerate() {
                    let (m, sd) = (table[2 * c], table[2 * c + 1]);
                    let z = (x[f] - m) / sd;
                    *d += -0.5 * z * z - sd.ln();
                }
            }
        }
        softmax(dist);
    }
}

fn softmax(d: &mut [f32]) {
    let max = d.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let mut s = 0.0;
    for x in d.iter_mut() {
        *x = (*x - max).exp();
        s += *x;
    }
    for x in d.iter_mut() {
        *x /= s;
    }
}

// ---------------------------------------------------------------- kNN

/// Most reference cases a kNN keeps (a regular stride over the training rows beyond it).
pub const KNN_MAX_CASES: usize = 2000;
/// Largest k.
pub const KNN_MAX_K: usize = 31;

/// k-nearest-neighbour over a case base (Floyd's case-based LbO): overlap distance on
/// categorical features, z-scored absolute difference on numeric ones, each feature
/// weighted (optionally by its information gain on the class). Identical cases are
/// merged into one with class counts, so a QSR case base stays small.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knn {
    pub classes: usize,
    pub k: u8,
    pub cards: Vec<u16>,
    pub weights: Vec<f32>,
    /// Per feature `(mean, sd)` of numeric features (unused for categorical).
    pub scale: Vec<(f32, f32)>,
    /// Distinct cases, row-major, scaled.
    pub cases: Vec<f32>,
    /// Class counts of each distinct case, `[case * classes + c]`.
    pub counts: Vec<f32>,
}

impl Knn {
    pub fn fit(t: &Table, rows: &[u32], k: u8, weighted: bool) -> Knn {
        let w = t.width();
        let nc = t.classes;
        let stride = rows.len().div_ceil(KNN_MAX_CASES).max(1);
        let rows: Vec<u32> = rows.iter().copied().step_by(stride).collect();
        let mut scale = vec![(0.0f32, 1.0f32); w];
        for (f, feat) in t.features.iter().enumerate() {
            if feat.card == 0 && !rows.is_empty() {
                let n = rows.len() as f64;
                let m = rows
                    .iter()
                    .map(|&r| t.x[r as usize * w + f] as f64)
                    .sum::<f64>()
                    / n;
                let v = rows
                    .iter()
                    .map(|&r| (t.x[r as usize * w + f] as f64 - m).powi(2))
                    .sum::<f64>()
                    / n;
                scale[f] = (m as f32, (v.sqrt() as f32).max(1e-3));
            }
        }
        let weights = if weighted {
            feature_gains(t, &rows)
        } else {
            vec![1.0; w]
        };
        let mut index: HashMap<Vec<u32>, usize> = HashMap::new();
        let mut cases = Vec::new();
        let mut counts = Vec::new();
        let mut key = Vec::with_capacity(w);
        for &r in &rows {
            key.clear();
            let row = t.row(r as usize);
            for (f, &v) in row.iter().enumerate() {
                let s = if t.features[f].card > 0 {
                    v
                } else {
                    (v - scale[f].0) / scale[f].1
                };
                key.push(s.to_bits());
            }
            let id = *index.entry(key.clone()).or_insert_with(|| {
                cases.extend(key.iter().map(|&b| f32::from_bits(b)));
                counts.extend(std::iter::repeat_n(0.0, nc));
                counts.len() / nc - 1
            });
            counts[id * nc + t.y[r as usize] as usize] += 1.0;
        }
        Knn {
            classes: nc,
            k: k.clamp(1, KNN_MAX_K as u8),
            cards: t.features.iter().map(|f| f.card).collect(),
            weights,
            scale,
            cases,
            counts,
        }
    }

    pub fn distribution(&self, x: &[f32], dist: &mut [f32]) {
        let w = self.cards.len();
        let nc = self.classes;
        let n = self.cases.len() / w.max(1);
        // The k nearest distinct cases (distance, case), kept sorted; fixed size.
        let mut best = [(f32::INFINITY, u32::MAX); KNN_MAX_K + 1];
        let mut held = 0usize;
        let mut covered = 0.0f32; // cases (with multiplicity) in `best`
        let k = self.k as usize;
        for c in 0..n {
            let case = &self.cases[c * w..(c + 1) * w];
            let mut d = 0.0f32;
            for f in 0..w {
                let diff = if self.cards[f] > 0 {
                    (case[f] != x[f]) as u8 as f32
                } else {
                    ((x[f] - self.scale[f].0) / self.scale[f].1 - case[f]).abs()
                };
                d += self.weights[f] * diff;
            }
            if held == k && d >= best[held - 1].0 && covered >= k as f32 {
                continue;
            }
            let mut i = held.min(KNN_MAX_K);
            while i > 0 && (d, c as u32) < best[i - 1] {
                best[i] = best[i - 1];
                i -= 1;
            }
            best[i] = (d, c as u32);
            held = (held + 1).min(k);
            covered = best[..held]
                .iter()
                .map(|&(_, c)| {
                    self.counts[c as usize * nc..(c as usize + 1) * nc]
                        .iter()
                        .sum::<f32>()
                })
                .sum();
        }
        dist.iter_mut().for_each(|d| *d = 1.0);
        for &(_, c) in &best[..held] {
            for (d, &v) in dist
                .iter_mut()
                .zip(&self.counts[c as usize * nc..(c as usize + 1) * nc])
            {
                *d += v;
            }
        }
        let s: f32 = dist.iter().sum();
        dist.iter_mut().for_each(|d| *d /= s);
    }
}

/// Information gain of each feature on the class (numeric features: of the median split),
/// normalised to mean 1; every weight at least 0.01.
fn feature_gains(t: &Table, rows: &[u32]) -> Vec<f32> {
    let w = t.width();
    let k = t.classes;
    let counts = class_counts(t, rows);
    let n = rows.len() as f64;
    let h = entropy(&counts, n);
    let mut g = Vec::with_capacity(w);
    for (f, feat) in t.features.iter().enumerate() {
        let (card, code): (usize, Box<dyn Fn(f32) -> usize>) = if feat.card > 0 {
            (feat.card as usize, Box::new(|v: f32| v as usize))
        } else {
            let mut vals: Vec<f32> = rows.iter().map(|&r| t.x[r as usize * w + f]).collect();
            vals.sort_by(f32::total_cmp);
            let med = vals.get(vals.len() / 2).copied().unwrap_or(0.0);
            (2, Box::new(move |v: f32| (v > med) as usize))
        };
        let mut c = vec![0.0f64; card * k];
        for &r in rows {
            c[code(t.x[r as usize * w + f]) * k + t.y[r as usize] as usize] += 1.0;
        }
        let mut rem = 0.0;
        for v in 0..card {
            let cv = &c[v * k..(v + 1) * k];
            let nv: f64 = cv.iter().sum();
            rem += if n > 0.0 {
                nv / n * entropy(cv, nv)
            } else {
                0.0
            };
        }
        g.push((h - rem).max(0.0));
    }
    let mean = g.iter().sum::<f64>() / w.max(1) as f64;
    g.iter()
        .map(|&x| {
            if mean > 0.0 {
                (x / mean).max(0.01) as f32
            } else {
                1.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::features::Feature;
    use super::*;

    /// A table where the class is `a XOR b` for categorical a, b, plus a noise feature,
    /// and a numeric feature that separates classes at 5.
    fn xor_table() -> Table {
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..400u32 {
            // Unequal combination counts (2:1:2:3), so a and b each carry a little gain
            // on their own, as in real data (perfectly balanced XOR stumps any greedy tree).
            let combo = [0u32, 0, 1, 2, 2, 3, 3, 3][i as usize % 8];
            let a = (combo / 2) as f32;
            let b = (combo % 2) as f32;
            let noise = ((i * 7) % 3) as f32;
            let num = if (a as u32 ^ b as u32) == 1 { 7.0 } else { 3.0 } + (i % 5) as f32 * 0.1;
            x.extend([a, b, noise, num]);
            y.push((a as u16) ^ (b as u16));
        }
        Table {
            features: vec![
                Feature {
                    name: "a".into(),
                    card: 2,
                },
                Feature {
                    name: "b".into(),
                    card: 2,
                },
                Feature {
                    name: "noise".into(),
                    card: 3,
                },
                Feature {
                    name: "num".into(),
                    card: 0,
                },
            ],
            x,
            groups: (0..400).map(|i| i / 40).collect(),
            y,
            classes: 2,
        }
    }

    fn accuracy(c: &Classifier, t: &Table) -> f64 {
        let mut d = vec![0.0; t.classes];
        (0..t.len())
            .filter(|&r| c.predict(t.row(r), &mut d).0 == t.y[r])
            .count() as f64
            / t.len() as f64
    }

    #[test]
    fn learners_fit_what_they_can_represent() {
        let mut t = xor_table();
        let rows: Vec<u32> = (0..t.len() as u32).collect();
        // The numeric feature alone separates the classes: all three learn it.
        for p in ["c45", "nb", "knn"] {
            let c = LearnerParams::default_for(p).unwrap().fit(&t, &rows);
            assert!(accuracy(&c, &t) > 0.99, "{p}");
        }
        // XOR on the categorical features only: a tree and kNN learn it, naive Bayes cannot.
        t.features.truncate(3);
        t.x = t.x.chunks(4).flat_map(|r| r[..3].to_vec()).collect();
        let tree = LearnerParams::default_for("c45").unwrap().fit(&t, &rows);
        assert!(accuracy(&tree, &t) > 0.99);
        let Classifier::Tree(tr) = &tree else {
            panic!()
        };
        assert!(tr.leaves() >= 4);
        let knn = LearnerParams::Knn {
            k: 1,
            weighted: false,
        }
        .fit(&t, &rows);
        assert!(accuracy(&knn, &t) > 0.99);
        let nb = LearnerParams::default_for("nb").unwrap().fit(&t, &rows);
        assert!(accuracy(&nb, &t) < 0.9); // 7/8: it misses the 01 combination
        let mut d = vec![0.0; 2];
        tree.distribution(&t.x[..3], &mut d);
        assert!((d.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn pruning_collapses_noise() {
        // Class independent of the features: a pruned tree is a single leaf.
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..300u32 {
            x.extend([(i % 4) as f32, ((i * 13) % 5) as f32]);
            y.push(((i * 7 + i / 3) % 2) as u16);
        }
        let t = Table {
            features: vec![
                Feature {
                    name: "p".into(),
                    card: 4,
                },
                Feature {
                    name: "q".into(),
                    card: 5,
                },
            ],
            x,
            y,
            groups: vec![0; 300],
            classes: 2,
        };
        let rows: Vec<u32> = (0..300).collect();
        let Classifier::Tree(tr) = LearnerParams::C45 {
            cf: 0.25,
            min_obj: 2,
        }
        .fit(&t, &rows) else {
            panic!()
        };
        assert!(tr.leaves() <= 4, "{} leaves", tr.leaves());
        assert!((normal_inverse(0.75) - 0.674_489_75).abs() < 1e-6);
        assert!((normal_inverse(0.975) - 1.959_964).abs() < 1e-5);
    }
}
