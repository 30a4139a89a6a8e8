//! Choosing the split at a node as J48's `C45ModelSelection` and `C45Split` do: multi-way
//! splits on nominal attributes, binary threshold splits on numeric ones (MDL-corrected),
//! the best gain ratio among splits whose information gain is at least the average.

use rayon::prelude::*;

use crate::learn::dataset::{Column, Dataset, MISSING_U8, MISSING_U16};

use super::Inst;
use super::distribution::{
    Distribution, eq, gain_ratio, gr, gr_or_eq, info_gain, log_func, old_ent, sm, sm_or_eq,
};

/// The test at an inner node.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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

    /// The branch a feature row takes; `None` when its value is missing.
    #[inline]
    pub fn branch_row<R: crate::learn::FeatureRow + ?Sized>(&self, row: &R) -> Option<usize> {
        match *self {
            Test::Nominal { att } => row.nominal(att),
            Test::Numeric { att, threshold } => {
                row.numeric(att).map(|v| usize::from(v > threshold))
            }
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

    /// The test's column in `data`, found once for the loops that send a node's rows down
    /// it: [`Branches::of`] a row is [`Test::branch`] of it.
    pub fn branches<'a>(&self, data: &'a Dataset) -> Branches<'a> {
        match (self, data.column(self.attribute())) {
            (Test::Nominal { .. }, Column::U8(c)) => Branches::U8(c),
            (Test::Nominal { .. }, Column::U16(c)) => Branches::U16(c),
            (&Test::Numeric { threshold, .. }, Column::Numeric(c)) => Branches::Above(c, threshold),
            _ => Branches::Missing,
        }
    }
}

/// A test's branch per row with its column resolved ([`Test::branches`]).
#[derive(Clone, Copy)]
pub enum Branches<'a> {
    /// A nominal test on a `u8` column: the code, unless missing.
    U8(&'a [u8]),
    /// A nominal test on a `u16` column.
    U16(&'a [u16]),
    /// A numeric test: branch 1 above the threshold, unless NaN.
    Above(&'a [f64], f64),
    /// A test of the wrong kind for its column: every value missing.
    Missing,
}

impl Branches<'_> {
    /// The branch of `row`; `None` when its value is missing.
    #[inline(always)]
    pub fn of(&self, row: usize) -> Option<usize> {
        match *self {
            Branches::U8(c) => (c[row] != MISSING_U8).then_some(c[row] as usize),
            Branches::U16(c) => (c[row] != MISSING_U16).then_some(c[row] as usize),
            Branches::Above(c, t) => (!c[row].is_nan()).then_some(usize::from(c[row] > t)),
            Branches::Missing => None,
        }
    }
}

/// A candidate split of one attribute at a node.
struct Candidate {
    test: Test,
    /// Known-value class counts per branch; `None` when scored from the count table.
    dist: Option<Box<Distribution>>,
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
    /// Row-major copy of the `u8` nominal columns, for counting all of them in one pass
    /// (borrowed when the caller fits several trees on one data set).
    rows: std::borrow::Cow<'a, RowMajor>,
    /// `n·log2(n)` for integer `n` up to the training size (unit-weight entropies).
    nlogn: Vec<f64>,
}

/// What split selection reads of a data set whatever the training rows: built once, it
/// serves every tree fitted on that data set (the folds of a cross-validation).
pub struct Prepared {
    rows: RowMajor,
}

impl Prepared {
    pub fn new(data: &Dataset) -> Self {
        Prepared {
            rows: RowMajor::new(data),
        }
    }
}

/// The `u8` nominal attributes of every row side by side, missing stored as the attribute's
/// cardinality (its "missing" bag), with each attribute's first value index in a count table.
#[derive(Clone)]
struct RowMajor {
    atts: Vec<usize>,
    codes: Vec<u8>,
    /// Index of attribute `atts[j]`'s first of `card + 1` values (missing last) among all
    /// attributes' values: its counts start at `bases[j]` in each class's run of a
    /// [`Counts`] table.
    bases: Vec<usize>,
    /// Values of all attributes (missing included).
    values: usize,
}

/// Unit-weight counts of a node's rows per (attribute value, class), over the attributes
/// that can still split there ([`Live`]) and over a subset of the classes that holds every
/// class of the node's rows, renumbered in ascending order: the non-zero counts come in the
/// same order as over all classes, so every score summed from them is bit for bit the full
/// table's (a zero count adds +0.0), while a deep node, which holds few classes and few
/// live attributes, has a table a fraction of the size.
///
/// The table is class-major (one run of every counted value per class): counting a row
/// adds one to each attribute's value within the run of the row's class, a few cache
/// lines, where value-major counts would touch one line per attribute.
pub struct Counts {
    /// Class → its column in the table, `u8::MAX` when not counted.
    map: [u8; 64],
    /// Classes counted.
    kl: usize,
    /// The attributes counted (positions in the row-major attributes, ascending).
    atts: Vec<u32>,
    /// Index within a class's run of each counted attribute's first value.
    bases: Vec<usize>,
    /// Values counted (of every counted attribute, missing included): a class's run.
    values: usize,
    /// `t[map[class] × values + bases[i] + value]` for attribute `atts[i]`.
    t: Vec<u32>,
}

impl Counts {
    /// The `width` values from `base` of every class, value-major (`out[value × kl +
    /// class]`, the layout [`Selector::score_counts`] reads).
    fn block(&self, base: usize, width: usize, out: &mut Vec<u32>) {
        let kl = self.kl;
        out.clear();
        out.resize(width * kl, 0);
        for (c, run) in self.t.chunks_exact(self.values).enumerate() {
            for (b, &n) in run[base..base + width].iter().enumerate() {
                out[b * kl + c] = n;
            }
        }
    }
}

/// The `u8` nominal attributes (positions in the row-major attributes) that can still split
/// somewhere in a subtree, `None` = all. With unit weights a node's rows are a subset of its
/// parent's, so every (value) bag holds at most the parent's count: an attribute with fewer
/// than two bags of min-obj rows at a node (no candidate split) has none in the whole
/// subtree, and its children neither count nor score it. Nodes of fractional weights
/// score every attribute.
pub type Live = Option<Vec<u32>>;

/// The classes among `labels` (of `k ≤ 64` classes) numbered in ascending order, and how many.
fn class_map(labels: &[u16], k: usize) -> ([u8; 64], usize) {
    let mut map = [u8::MAX; 64];
    for &l in labels {
        map[l as usize] = 0;
    }
    let mut kl = 0usize;
    for c in map[..k].iter_mut().filter(|c| **c == 0) {
        *c = kl as u8;
        kl += 1;
    }
    (map, kl)
}

impl RowMajor {
    fn new(data: &Dataset) -> Self {
        let atts: Vec<usize> = (0..data.num_attributes())
            .filter(|&a| matches!(data.column(a), Column::U8(_)))
            .collect();
        let m = atts.len();
        let n = data.num_rows();
        let mut codes = vec![0u8; n * m];
        let mut bases = Vec::with_capacity(m);
        let mut off = 0;
        let cols: Vec<(&[u8], u8)> = atts
            .iter()
            .map(|&a| {
                let Column::U8(col) = data.column(a) else {
                    unreachable!()
                };
                (col.as_slice(), data.attribute(a).cardinality() as u8)
            })
            .collect();
        for (_, card) in &cols {
            bases.push(off);
            off += *card as usize + 1;
        }
        // Transpose in blocks of rows so the writes stay in cache.
        const BLOCK: usize = 256;
        for start in (0..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            for (j, (col, card)) in cols.iter().enumerate() {
                for r in start..end {
                    let v = col[r];
                    codes[r * m + j] = if v == MISSING_U8 { *card } else { v };
                }
            }
        }
        Self {
            atts,
            codes,
            bases,
            values: off,
        }
    }

    /// Where each of the attributes `live` (positions in `atts`) starts in a table that
    /// counts only them (rows of values, missing last), and the table's rows.
    fn layout(&self, live: &[u32]) -> (Vec<usize>, usize) {
        let mut off = 0;
        let bases = live
            .iter()
            .map(|&j| {
                let j = j as usize;
                let b = off;
                off += self.width(j);
                b
            })
            .collect();
        (bases, off)
    }

    /// Values of attribute position `j`, missing included.
    fn width(&self, j: usize) -> usize {
        self.bases.get(j + 1).copied().unwrap_or(self.values) - self.bases[j]
    }

    /// Counts per class, attribute and value (missing last) over `insts` (unit weights),
    /// `labels` being the rows' columns among `kl` counted classes, for the attributes
    /// `live` (positions in `atts`, ascending; `None` = all) laid out as [`RowMajor::layout`]
    /// within each class's run (class-major, see [`Counts`]).
    fn count(&self, insts: &[Inst], labels: &[u16], kl: usize, live: Option<&[u32]>) -> Vec<u32> {
        let m = self.atts.len();
        let narrow = live.filter(|js| js.len() < m);
        let (bases, values) = match narrow {
            Some(js) => self.layout(js),
            None => (Vec::new(), self.values),
        };
        let len = values * kl;
        let count_chunk = |insts: &[Inst], labels: &[u16]| {
            let mut t = vec![0u32; len];
            match narrow {
                Some(js) => {
                    for (i, &l) in insts.iter().zip(labels) {
                        let codes = &self.codes[i.row as usize * m..(i.row as usize + 1) * m];
                        let run = &mut t[l as usize * values..(l as usize + 1) * values];
                        for (&j, &base) in js.iter().zip(&bases) {
                            run[base + codes[j as usize] as usize] += 1;
                        }
                    }
                }
                None => {
                    for (i, &l) in insts.iter().zip(labels) {
                        let codes = &self.codes[i.row as usize * m..(i.row as usize + 1) * m];
                        let run = &mut t[l as usize * values..(l as usize + 1) * values];
                        for (&c, &base) in codes.iter().zip(&self.bases) {
                            run[base + c as usize] += 1;
                        }
                    }
                }
            }
            t
        };
        let m = narrow.map_or(m, <[u32]>::len);
        if insts.len() * m < 4 * PARALLEL_WORK {
            return count_chunk(insts, labels);
        }
        let chunk = insts
            .len()
            .div_ceil(rayon::current_num_threads().max(1) * 2);
        insts
            .par_chunks(chunk)
            .zip(labels.par_chunks(chunk))
            .map(|(i, l)| count_chunk(i, l))
            .reduce_with(|mut a, b| {
                a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
                a
            })
            .unwrap_or_else(|| vec![0; len])
    }

    /// The count table of `insts` over the attributes `live` and the classes `map`.
    fn counts(
        &self,
        insts: &[Inst],
        labels: &[u16],
        map: [u8; 64],
        kl: usize,
        live: &[u32],
    ) -> Counts {
        let (bases, values) = self.layout(live);
        Counts {
            map,
            kl,
            atts: live.to_vec(),
            bases,
            values,
            t: self.count(insts, labels, kl, Some(live)),
        }
    }
}

impl<'a> Selector<'a> {
    pub fn new(data: &'a Dataset, rows: &[u32], min_obj: f64) -> Self {
        Self::with_prepared(data, rows, min_obj, None)
    }

    /// [`Selector::new`] reading `prepared` (built from `data`) instead of building it.
    pub fn with_prepared(
        data: &'a Dataset,
        rows: &[u32],
        min_obj: f64,
        prepared: Option<&'a Prepared>,
    ) -> Self {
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
        let nlogn = (0..=rows.len()).map(|n| log_func(n as f64)).collect();
        Self {
            data,
            min_obj,
            multi_val,
            n_train,
            train_values,
            rows: match prepared {
                Some(p) => std::borrow::Cow::Borrowed(&p.rows),
                None => std::borrow::Cow::Owned(RowMajor::new(data)),
            },
            nlogn,
        }
    }

    /// Gain and gain ratio of a nominal split from unit-weight counts `t[(value, class)]`
    /// (values `0..card`, then the missing bag), computed as [`info_gain`] and [`gain_ratio`] do.
    fn score_counts(
        &self,
        t: &[u32],
        card: usize,
        k: usize,
        total_weight: f64,
    ) -> Option<(f64, f64)> {
        let f = |n: u32| {
            self.nlogn
                .get(n as usize)
                .copied()
                .unwrap_or_else(|| log_func(n as f64))
        };
        let mut per_class = [0u32; 64];
        let per_class = &mut per_class[..k];
        let (mut known, mut big_bags, mut new_s, mut split_s) = (0u32, 0, 0.0, 0.0);
        for b in 0..card {
            let row = &t[b * k..(b + 1) * k];
            let bag: u32 = row.iter().sum();
            if bag == 0 {
                // Every term of an empty bag is 0·log 0 = +0.0, which changes no sum.
                continue;
            }
            for (c, &n) in row.iter().enumerate() {
                // A zero count adds +0.0 (see `score_sorted`): skipped, the sums are the same.
                if n != 0 {
                    new_s += f(n);
                    per_class[c] += n;
                }
            }
            new_s -= f(bag);
            split_s -= f(bag);
            known += bag;
            if gr_or_eq(bag as f64, self.min_obj) {
                big_bags += 1;
            }
        }
        self.score_tail(per_class, known, big_bags, new_s, split_s, total_weight)
    }

    /// `n·log2(n)` of a unit-weight count (from the table when in range).
    #[inline]
    fn nlogn(&self, n: u32) -> f64 {
        self.nlogn
            .get(n as usize)
            .copied()
            .unwrap_or_else(|| log_func(n as f64))
    }

    /// [`Selector::score_counts`] from the sorted keys `value × k + class` of a node's rows
    /// (missing values keyed with value `card`, so they sort last): the same sums in the same
    /// order over the non-zero counts only (a zero count adds `0·log 0 = +0.0`, which changes
    /// no sum), so the figures are bit for bit the table's — without a zeroed table of
    /// `card × k` counts for a node of a few rows.
    fn score_sorted(
        &self,
        keys: &[u32],
        card: usize,
        k: usize,
        total_weight: f64,
    ) -> Option<(f64, f64)> {
        let mut per_class = [0u32; 64];
        let per_class = &mut per_class[..k];
        let (mut known, mut big_bags, mut new_s, mut split_s) = (0u32, 0, 0.0, 0.0);
        let mut i = 0;
        while i < keys.len() {
            let b = keys[i] as usize / k;
            if b >= card {
                break; // the missing bag, last
            }
            let mut bag = 0u32;
            while i < keys.len() && keys[i] as usize / k == b {
                let key = keys[i];
                let mut j = i + 1;
                while j < keys.len() && keys[j] == key {
                    j += 1;
                }
                let n = (j - i) as u32;
                new_s += self.nlogn(n);
                per_class[key as usize % k] += n;
                bag += n;
                i = j;
            }
            new_s -= self.nlogn(bag);
            split_s -= self.nlogn(bag);
            known += bag;
            if gr_or_eq(bag as f64, self.min_obj) {
                big_bags += 1;
            }
        }
        self.score_tail(per_class, known, big_bags, new_s, split_s, total_weight)
    }

    /// The end of a nominal split's scoring from its unit-weight sums.
    fn score_tail(
        &self,
        per_class: &[u32],
        known: u32,
        big_bags: u32,
        new_s: f64,
        split_s: f64,
        total_weight: f64,
    ) -> Option<(f64, f64)> {
        let f = |n: u32| self.nlogn(n);
        if big_bags < 2 {
            return None;
        }
        let old = f(known) - per_class.iter().map(|&n| f(n)).sum::<f64>();
        let mut numerator = old - -new_s;
        let gain = if eq(numerator, 0.0) {
            0.0
        } else {
            let unknown_rate = (total_weight - known as f64) / total_weight;
            numerator *= 1.0 - unknown_rate;
            numerator / known as f64
        };
        let denom = if gr(known as f64, 0.0) {
            split_s - log_func(total_weight - known as f64) + log_func(total_weight)
        } else {
            0.0
        };
        let ratio = if eq(denom, 0.0) {
            0.0
        } else {
            gain / (denom / total_weight)
        };
        Some((gain, ratio))
    }

    /// Whether a node of `n` unit-weight rows is scored through a count table (its rows ×
    /// `u8` attributes are at least a quarter of the table) or from sorted keys
    /// ([`Selector::score_sorted`]): zeroing and scanning a table of every (value, class)
    /// pair costs more than sorting a few rows.
    fn dense(&self, n: usize, kl: usize, live: &[u32]) -> bool {
        let values: usize = live.iter().map(|&j| self.rows.width(j as usize)).sum();
        n * live.len() * 4 >= values * kl
    }

    /// Count tables of the children of a node whose table is `parent`, when every child has
    /// unit weights and together they hold exactly the parent's rows: the largest child's
    /// table is the parent's minus the others' rows (exact: integers), narrowed to its own
    /// classes; the others are counted over theirs. A child too small for a table
    /// ([`Selector::dense`]) or that will be a leaf (fewer than 2·min-obj rows) gets none.
    /// Only the attributes `live` (positions in the row-major attributes, `None` = all: the
    /// node's [`Live`] set) are counted; the others' entries are left as they are, unread.
    pub fn child_tables(
        &self,
        parent: Counts,
        parts: &[Vec<Inst>],
        n_parent: usize,
        live: &[u32],
    ) -> Vec<Option<Counts>> {
        let none = || parts.iter().map(|_| None).collect();
        if parts.iter().map(Vec::len).sum::<usize>() != n_parent
            || parts.iter().flatten().any(|i| i.w != 1.0)
        {
            return none();
        }
        let labels = self.data.labels();
        let k = self.data.num_classes();
        let m = self.rows.atts.len();
        let part_labels: Vec<Vec<u16>> = parts
            .iter()
            .map(|p| p.iter().map(|x| labels[x.row as usize]).collect())
            .collect();
        let maps: Vec<([u8; 64], usize)> = part_labels.iter().map(|l| class_map(l, k)).collect();
        let wanted = |i: usize| {
            self.dense(parts[i].len(), maps[i].1, live)
                && !sm(parts[i].len() as f64, 2.0 * self.min_obj)
        };
        let largest = (0..parts.len())
            .max_by_key(|&i| (parts[i].len(), std::cmp::Reverse(i)))
            .unwrap_or(0);
        let mut out: Vec<Option<Counts>> = (0..parts.len())
            .map(|i| {
                (i != largest && wanted(i)).then(|| {
                    let (map, kl) = maps[i];
                    let ll: Vec<u16> = part_labels[i]
                        .iter()
                        .map(|&l| map[l as usize] as u16)
                        .collect();
                    self.rows.counts(&parts[i], &ll, map, kl, live)
                })
            })
            .collect();
        if wanted(largest) {
            let mut big = parent;
            let kp = big.kl;
            if big.atts != live {
                // The parent's counts of the attributes still live, in their layout: per
                // class, the runs of consecutive attributes copied whole.
                let (bases, values) = self.rows.layout(live);
                let mut runs: Vec<(usize, usize, usize)> = Vec::new();
                let mut p = 0;
                for (&j, &b) in live.iter().zip(&bases) {
                    while big.atts[p] != j {
                        p += 1;
                    }
                    let (src, w) = (big.bases[p], self.rows.width(j as usize));
                    match runs.last_mut() {
                        Some((s, d, n)) if *s + *n == src && *d + *n == b => *n += w,
                        _ => runs.push((src, b, w)),
                    }
                }
                let mut t = vec![0u32; values * kp];
                // (No live attribute: an empty table, and no run to copy.)
                let chunks = t.chunks_exact_mut(values.max(1));
                for (dst, src) in chunks.zip(big.t.chunks_exact(big.values.max(1))) {
                    for &(s, d, n) in &runs {
                        dst[d..d + n].copy_from_slice(&src[s..s + n]);
                    }
                }
                big = Counts {
                    map: big.map,
                    kl: kp,
                    atts: live.to_vec(),
                    bases,
                    values,
                    t,
                };
            }
            for (i, p) in parts.iter().enumerate() {
                if i == largest {
                    continue;
                }
                match &out[i] {
                    // As many classes as the parent's, of the parent's: the same columns.
                    Some(c) if c.kl == kp && p.len() * live.len() >= c.t.len() => {
                        big.t.iter_mut().zip(&c.t).for_each(|(b, x)| *b -= x);
                    }
                    _ => {
                        let v = big.values;
                        for x in p {
                            let r = x.row as usize;
                            let l = big.map[labels[r] as usize] as usize;
                            let codes = &self.rows.codes[r * m..(r + 1) * m];
                            let run = &mut big.t[l * v..(l + 1) * v];
                            for (&j, &base) in live.iter().zip(&big.bases) {
                                run[base + codes[j as usize] as usize] -= 1;
                            }
                        }
                    }
                }
            }
            let (map, kl) = maps[largest];
            if kl < kp {
                // The parent's runs of the child's classes, ascending.
                let v = big.values;
                let mut t = Vec::with_capacity(v * kl);
                for c in (0..k).filter(|&c| map[c] != u8::MAX) {
                    let src = big.map[c] as usize;
                    t.extend_from_slice(&big.t[src * v..(src + 1) * v]);
                }
                big = Counts { map, kl, t, ..big };
            }
            out[largest] = Some(big);
        }
        out
    }

    /// Per `u8` attribute (in `rows.atts` order), the sorted keys `code × k + class` of
    /// `insts`, side by side (`n` keys each).
    #[cfg(test)]
    fn sorted_keys(&self, insts: &[Inst], labels: &[u16], k: usize) -> Vec<u32> {
        let m = self.rows.atts.len();
        let n = insts.len();
        let mut keys = vec![0u32; n * m];
        for (r, (i, &l)) in insts.iter().zip(labels).enumerate() {
            let codes = &self.rows.codes[i.row as usize * m..(i.row as usize + 1) * m];
            for (j, &c) in codes.iter().enumerate() {
                keys[j * n + r] = c as u32 * k as u32 + l as u32;
            }
        }
        for j in 0..m {
            keys[j * n..(j + 1) * n].sort_unstable();
        }
        keys
    }

    /// True when this selector keeps unit-weight count tables (some `u8` nominal attribute).
    pub fn uses_tables(&self) -> bool {
        !self.rows.atts.is_empty() && self.data.num_classes() <= 64
    }

    pub fn data(&self) -> &'a Dataset {
        self.data
    }

    /// The split for a node holding `insts`, with its full distribution (rows of missing
    /// value spread over the branches), or `None` for a leaf.
    pub fn select(&self, insts: &[Inst]) -> Option<(Test, Distribution)> {
        self.select_with(insts, &mut None, &mut None)
    }

    /// [`Selector::select`] with the node's unit-weight count table: used when `Some`
    /// (derived by the parent), filled in when computed here, for the children to derive
    /// theirs. `live` holds the parent's [`Live`] attributes (`None` = all) and is replaced
    /// by this node's, for its children.
    pub fn select_with(
        &self,
        insts: &[Inst],
        table: &mut Option<Counts>,
        live: &mut Live,
    ) -> Option<(Test, Distribution)> {
        let inherited = live.take();
        let data = self.data;
        let labels: Vec<u16> = insts
            .iter()
            .map(|i| data.labels()[i.row as usize])
            .collect();
        let unit = insts.iter().all(|i| i.w == 1.0);
        let k = data.num_classes();
        let (total_weight, majority) = if unit {
            // Unit weights: the node's class counts are whole numbers (what
            // `Distribution::of_insts` sums to, exactly), counted without a distribution.
            let mut counts = vec![0u32; k];
            for &l in &labels {
                counts[l as usize] += 1;
            }
            let max = counts.iter().copied().max().unwrap_or(0);
            (insts.len() as f64, max as f64)
        } else {
            let check = Distribution::of_insts(data, insts);
            (check.total(), check.per_class(check.max_class()))
        };
        if sm(total_weight, 2.0 * self.min_obj) || eq(total_weight, majority) {
            return None;
        }
        let mut fast = vec![None; data.num_attributes()];
        if unit && k <= 64 && !self.rows.atts.is_empty() {
            let n = insts.len();
            let (map, kl) = class_map(&labels, k);
            let ll: Vec<u16> = labels.iter().map(|&l| map[l as usize] as u16).collect();
            // Attributes dead at the parent cannot split here (see `Live`): no candidate,
            // as scoring them would find.
            let js: Vec<u32> = match inherited {
                Some(js) => {
                    for &a in &self.rows.atts {
                        fast[a] = Some(None);
                    }
                    js
                }
                None => (0..self.rows.atts.len() as u32).collect(),
            };
            if table.is_none() && self.dense(n, kl, &js) {
                *table = Some(self.rows.counts(insts, &ll, map, kl, &js));
            }
            if let Some(c) = table.as_ref() {
                // All u8 nominal attributes in one pass; only the scores are kept per attribute.
                debug_assert_eq!(c.atts, js, "a table over the parent's live attributes");
                let mut t = Vec::new();
                for (&j, &base) in c.atts.iter().zip(&c.bases) {
                    let a = self.rows.atts[j as usize];
                    let card = data.attribute(a).cardinality();
                    c.block(base, card + 1, &mut t);
                    fast[a] = Some(self.score_counts(&t, card, c.kl, total_weight));
                }
            } else {
                // A small node: per attribute, a count table over the node's classes or, for
                // a few rows, sorted keys (the same figures: see `score_sorted`).
                let m = self.rows.atts.len();
                let log_n = (usize::BITS - n.leading_zeros()) as usize;
                let mut keys = vec![0u32; n];
                let mut t: Vec<u32> = Vec::new();
                for &j in &js {
                    let j = j as usize;
                    let a = self.rows.atts[j];
                    let card = data.attribute(a).cardinality();
                    let len = (card + 1) * kl;
                    if len <= 2 * n * log_n {
                        t.clear();
                        t.resize(len, 0);
                        for (i, &l) in insts.iter().zip(&ll) {
                            let c = self.rows.codes[i.row as usize * m + j] as usize;
                            t[c * kl + l as usize] += 1;
                        }
                        fast[a] = Some(self.score_counts(&t, card, kl, total_weight));
                    } else {
                        for ((key, i), &l) in keys.iter_mut().zip(insts).zip(&ll) {
                            let c = self.rows.codes[i.row as usize * m + j] as u32;
                            *key = c * kl as u32 + l as u32;
                        }
                        keys.sort_unstable();
                        fast[a] = Some(self.score_sorted(&keys, card, kl, total_weight));
                    }
                }
            }
            let mut js = js;
            js.retain(|&j| matches!(fast[self.rows.atts[j as usize]], Some(Some(_))));
            *live = Some(js);
        }
        let eval = |a: usize| match fast[a] {
            Some(None) => None,
            Some(Some((info_gain, gain_ratio))) => Some(Candidate {
                test: Test::Nominal { att: a },
                dist: None,
                info_gain,
                gain_ratio,
            }),
            None => self.evaluate(a, insts, &labels, unit, total_weight),
        };
        let slow = (0..data.num_attributes())
            .filter(|&a| fast[a].is_none())
            .count();
        let cands: Vec<Option<Candidate>> = if insts.len() * slow >= PARALLEL_WORK {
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
        let att = best.test.attribute();
        let mut dist = if let Some(d) = &best.dist {
            Distribution::clone(d)
        } else {
            // Scored from the count table (unit weights): its known-value counts are the
            // split's distribution, exactly (integer sums).
            let card = data.attribute(att).cardinality();
            let j = self
                .rows
                .atts
                .iter()
                .position(|&a| a == att)
                .expect("fast path is a u8 attribute");
            let counts: Vec<f64> = match table.as_ref() {
                Some(c) => {
                    // Classes the table does not count have no row at the node.
                    let p = c
                        .atts
                        .binary_search(&(j as u32))
                        .expect("the split is on a counted attribute");
                    let base = c.bases[p];
                    let mut counts = vec![0.0f64; card * k];
                    for (class, &col) in c.map[..k].iter().enumerate() {
                        if col != u8::MAX {
                            let run = &c.t[col as usize * c.values + base..][..card];
                            for (b, &n) in run.iter().enumerate() {
                                counts[b * k + class] = n as f64;
                            }
                        }
                    }
                    counts
                }
                None => {
                    // Scored from sorted keys: count this attribute's known values again.
                    let m = self.rows.atts.len();
                    let mut c = vec![0.0f64; (card + 1) * k];
                    for (i, &l) in insts.iter().zip(&labels) {
                        let v = self.rows.codes[i.row as usize * m + j] as usize;
                        c[v * k + l as usize] += 1.0;
                    }
                    c.truncate(card * k);
                    c
                }
            };
            Distribution::from_counts(card, k, counts)
        };
        // Rows of missing value exist only if the known counts fall short of the node's weight.
        let missing: Vec<(usize, f64)> = if dist.total() == total_weight {
            Vec::new()
        } else {
            insts
                .iter()
                .zip(&labels)
                .filter(|(i, _)| best.test.branch(data, i.row as usize).is_none())
                .map(|(i, &l)| (l as usize, i.w))
                .collect()
        };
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
                    dist: Some(Box::new(dist)),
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
            dist: Some(Box::new(dist)),
            info_gain: gain,
            gain_ratio: ratio,
        })
    }
}

/// [`split_insts`]'s loop with the rows' branches `branch(row)`.
fn send_down(
    insts: &[Inst],
    dist: &Distribution,
    parts: &mut [Vec<Inst>],
    branch: impl Fn(usize) -> Option<usize>,
) {
    let mut shares: Option<Vec<f64>> = None;
    for &i in insts {
        match branch(i.row as usize) {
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
}

/// Class counts of `insts` at `test`, rows of missing value spread over the branches
/// (Weka's `resetDistribution`).
pub fn distribution_at(test: &Test, bags: usize, data: &Dataset, insts: &[Inst]) -> Distribution {
    let mut d = Distribution::new(bags, data.num_classes());
    let mut missing = Vec::new();
    let labels = data.labels();
    let branches = test.branches(data);
    for i in insts {
        let l = labels[i.row as usize] as usize;
        match branches.of(i.row as usize) {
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
    // Sized from the branch weights (exact for unit weights without missing values).
    let mut parts: Vec<Vec<Inst>> = (0..nb)
        .map(|b| Vec::with_capacity(dist.per_bag(b) as usize + 1))
        .collect();
    match test.branches(data) {
        // The common case on its own: a nominal test of a `u8` column.
        Branches::U8(col) => send_down(insts, dist, &mut parts, |r| {
            (col[r] != MISSING_U8).then_some(col[r] as usize)
        }),
        b => send_down(insts, dist, &mut parts, |r| b.of(r)),
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// A small node's scores from sorted keys are the count table's, bit for bit (the tree
    /// must not depend on which path scored a node), for every attribute, with missing
    /// values, on random subsets of rows.
    #[test]
    fn sorted_key_scores_equal_table_scores() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let (n, k) = (400usize, 6usize);
        let cards = [2usize, 5, 9, 13];
        let attributes = crate::learn::dataset::numbered_nominal_attributes(&cards);
        let columns = cards
            .iter()
            .map(|&c| {
                Column::U8(
                    (0..n)
                        .map(|_| {
                            if rng.random_bool(0.05) {
                                MISSING_U8
                            } else {
                                rng.random_range(0..c as u8)
                            }
                        })
                        .collect(),
                )
            })
            .collect();
        let labels: Vec<u16> = (0..n).map(|_| rng.random_range(0..k as u16)).collect();
        let classes = (0..k).map(|c| c.to_string()).collect();
        let data =
            Dataset::from_columns("t", attributes, columns, "class", classes, labels).unwrap();
        let all: Vec<u32> = (0..n as u32).collect();
        for min_obj in [1.0, 2.0, 5.0] {
            let sel = Selector::new(&data, &all, min_obj);
            for _ in 0..50 {
                let size = rng.random_range(2..n);
                let insts: Vec<Inst> = (0..size)
                    .map(|_| Inst {
                        row: rng.random_range(0..n as u32),
                        w: 1.0,
                    })
                    .collect();
                let l: Vec<u16> = insts
                    .iter()
                    .map(|i| data.labels()[i.row as usize])
                    .collect();
                let full = |t: Vec<u32>, kl: usize| Counts {
                    map: [0; 64],
                    kl,
                    atts: Vec::new(),
                    bases: Vec::new(),
                    values: sel.rows.values,
                    t,
                };
                let table = full(sel.rows.count(&insts, &l, k, None), k);
                let keys = sel.sorted_keys(&insts, &l, k);
                // Over the node's classes only.
                let (map, kl) = class_map(&l, k);
                let ll: Vec<u16> = l.iter().map(|&c| map[c as usize] as u16).collect();
                let narrow = full(sel.rows.count(&insts, &ll, kl, None), kl);
                let mut block = Vec::new();
                for (j, &card) in cards.iter().enumerate() {
                    table.block(sel.rows.bases[j], card + 1, &mut block);
                    let dense = sel.score_counts(&block, card, k, size as f64);
                    let sparse =
                        sel.score_sorted(&keys[j * size..(j + 1) * size], card, k, size as f64);
                    narrow.block(sel.rows.bases[j], card + 1, &mut block);
                    let local = sel.score_counts(&block, card, kl, size as f64);
                    let bits = |s: Option<(f64, f64)>| s.map(|(g, r)| (g.to_bits(), r.to_bits()));
                    assert_eq!(
                        bits(dense),
                        bits(local),
                        "attribute {j}, {size} rows, {kl} classes"
                    );
                    assert_eq!(bits(dense), bits(sparse), "attribute {j}, {size} rows");
                }
            }
        }
    }
}
