//! C4.5 decision trees as Weka's J48 (3.9) builds them: gain ratio with J48's average-gain
//! rule, multi-way nominal splits (one branch per declared value), MDL-corrected binary
//! numeric splits with the threshold moved onto a training value, fractional rows for missing
//! values, collapse, pessimistic-error pruning with confidence factor CF, and subtree raising.
//!
//! Written by hand because the Rust decision-tree crates are CART-only (binary Gini/entropy
//! splits, no gain ratio, no pessimistic pruning) and were slow or inaccurate on our data; this
//! one works on compact column data (`u8` codes, one counting pass per attribute and node, row
//! index partitioning, rayon over attributes and subtrees at large nodes).
//!
//! Parity with J48 is checked against `../shared/data/c45/` (see its README).

mod build;
pub mod distribution;
mod print;
mod prune;
pub mod run;
pub mod split;
pub mod stats;

use crate::learn::dataset::{Attribute, Dataset, MISSING_CLASS};
use crate::learn::{Classifier, FeatureRow, LearnError};

use distribution::{Distribution, gr};
pub use split::Prepared;
use split::{Selector, Test};

/// A training row at a node with its (possibly fractional) weight.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inst {
    pub row: u32,
    pub w: f64,
}

/// A tree node: the test (none for a leaf), the class counts per branch, the children.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Node {
    pub(crate) test: Option<Test>,
    /// Class counts per branch for an inner node (rows of missing value spread), one bag for a leaf.
    pub(crate) dist: Distribution,
    pub(crate) children: Vec<Node>,
    /// No training weight reached this leaf at growth: it predicts its parent's distribution.
    pub(crate) is_empty: bool,
    /// This node's training rows, kept only while pruning with subtree raising.
    #[serde(skip)]
    pub(crate) train: Vec<Inst>,
}

impl Node {
    pub fn is_leaf(&self) -> bool {
        self.test.is_none()
    }

    /// The test of an inner node (`None` for a leaf).
    pub fn test(&self) -> Option<&Test> {
        self.test.as_ref()
    }

    /// The children, one per branch of the test, in branch order.
    pub fn children(&self) -> &[Node] {
        &self.children
    }

    /// Class counts per branch (inner node) or of the leaf (one bag), after pruning.
    pub fn distribution(&self) -> &Distribution {
        &self.dist
    }

    /// No training weight reached this leaf; it predicts its parent's distribution.
    pub fn is_empty(&self) -> bool {
        self.is_empty
    }

    /// Number of leaves of the subtree (J48 `measureNumLeaves`).
    pub fn num_leaves(&self) -> usize {
        if self.is_leaf() {
            1
        } else {
            self.children.iter().map(Node::num_leaves).sum()
        }
    }

    /// Number of nodes of the subtree, inner and leaves (J48 `measureTreeSize`).
    pub fn size(&self) -> usize {
        1 + self.children.iter().map(Node::size).sum::<usize>()
    }

    /// Turns the node into a leaf keeping its class counts.
    fn make_leaf(&mut self) {
        self.test = None;
        self.children = Vec::new();
    }

    fn drop_train(&mut self) {
        self.train = Vec::new();
        self.children.iter_mut().for_each(Node::drop_train);
    }

    /// Class distribution for `row`, weighted by `weight` (J48's `getProbs`, all classes at once).
    fn probs(&self, data: &Dataset, row: usize, weight: f64, out: &mut [f64]) {
        let Some(test) = &self.test else {
            for (c, o) in out.iter_mut().enumerate() {
                *o = weight * self.dist.prob(c);
            }
            return;
        };
        match test.branch(data, row) {
            None => {
                // Missing value: down every non-empty branch, weighted by the branch's share.
                let shares = self.dist.bag_weights();
                let mut acc = vec![0.0; out.len()];
                let mut tmp = vec![0.0; out.len()];
                for (child, s) in self.children.iter().zip(shares) {
                    if !child.is_empty {
                        child.probs(data, row, s * weight, &mut tmp);
                        for (a, t) in acc.iter_mut().zip(&tmp) {
                            *a += t;
                        }
                    }
                }
                out.copy_from_slice(&acc);
            }
            Some(b) if self.children[b].is_empty => {
                for (c, o) in out.iter_mut().enumerate() {
                    *o = weight * self.dist.prob_in_bag(c, b);
                }
            }
            Some(b) => self.children[b].probs(data, row, weight, out),
        }
    }
}

impl Node {
    /// Adds `weight` × this subtree's class distribution for a feature row to `out` (the
    /// row form of [`Node::probs`], accumulating so a missing value needs no buffer).
    fn probs_row<R: FeatureRow + ?Sized>(&self, row: &R, weight: f64, out: &mut [f64]) {
        let Some(test) = &self.test else {
            for (c, o) in out.iter_mut().enumerate() {
                *o += weight * self.dist.prob(c);
            }
            return;
        };
        match test.branch_row(row) {
            None => {
                let total = self.dist.total();
                for (b, child) in self.children.iter().enumerate() {
                    if !child.is_empty {
                        child.probs_row(row, weight * self.dist.per_bag(b) / total, out);
                    }
                }
            }
            Some(b) if b >= self.children.len() => {
                // A code beyond the declared values: as the node's own distribution.
                for (c, o) in out.iter_mut().enumerate() {
                    *o += weight * self.dist.prob(c);
                }
            }
            Some(b) if self.children[b].is_empty => {
                for (c, o) in out.iter_mut().enumerate() {
                    *o += weight * self.dist.prob_in_bag(c, b);
                }
            }
            Some(b) => self.children[b].probs_row(row, weight, out),
        }
    }
}

/// J48's options.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct C45Options {
    /// Confidence factor CF for pessimistic pruning (J48 `-C`, a Java `float`; default 0.25).
    pub confidence: f32,
    /// Minimum weight of at least two branches of a split (J48 `-M`, default 2).
    pub min_obj: usize,
    /// Pessimistic pruning on (J48 without `-U`).
    pub pruned: bool,
    /// Subtree raising while pruning (J48 without `-S`).
    pub subtree_raising: bool,
    /// Collapse subtrees that do not reduce training error (J48 without `-O`; always on in J48 by default).
    pub collapse: bool,
}

impl Default for C45Options {
    fn default() -> Self {
        Self {
            confidence: 0.25,
            min_obj: 2,
            pruned: true,
            subtree_raising: true,
            collapse: true,
        }
    }
}

impl C45Options {
    /// Parses a confidence factor as J48 does: as an `f32` (so "0.27" is 0.27000001).
    pub fn parse_confidence(s: &str) -> Result<f32, LearnError> {
        let cf: f32 = s.trim().parse().map_err(|_| {
            LearnError::BadOption(format!("confidence factor `{s}` is not a number"))
        })?;
        Ok(cf)
    }

    fn validate(&self) -> Result<(), LearnError> {
        if self.pruned && !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(LearnError::BadOption(format!(
                "confidence factor {} must be in (0, 1)",
                self.confidence
            )));
        }
        if self.min_obj == 0 {
            return Err(LearnError::BadOption(
                "minimum objects per leaf must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// A fitted C4.5 tree (serialisable, for behaviour models).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct C45Tree {
    root: Node,
    options: C45Options,
    attributes: Vec<Attribute>,
    class_values: Vec<String>,
}

impl C45Tree {
    /// Fits a tree on `rows` of `data` (rows with a missing class are left out, as Weka does).
    pub fn fit(options: &C45Options, data: &Dataset, rows: &[u32]) -> Result<Self, LearnError> {
        Self::fit_prepared(options, data, rows, None)
    }

    /// [`C45Tree::fit`] with `data`'s [`Prepared`] split-selection data, when several trees
    /// are fitted on row subsets of one data set (the same tree as `fit`).
    pub fn fit_prepared(
        options: &C45Options,
        data: &Dataset,
        rows: &[u32],
        prepared: Option<&Prepared>,
    ) -> Result<Self, LearnError> {
        options.validate()?;
        let mut root = Self::grow_collapsed(options, data, rows, prepared)?;
        if options.pruned {
            prune::prune(&mut root, data, options.confidence, options.subtree_raising);
        }
        Ok(Self::finish(root, options.clone(), data))
    }

    /// One tree per confidence factor of `cfs`, each [`C45Tree::fit_prepared`] with
    /// `options` but that factor: growth and collapse do not read the factor, so the tree
    /// is grown and collapsed once and a copy of it pruned per factor (the same trees).
    pub fn fit_prepared_cfs(
        options: &C45Options,
        cfs: &[f32],
        data: &Dataset,
        rows: &[u32],
        prepared: Option<&Prepared>,
    ) -> Result<Vec<Self>, LearnError> {
        let with = |cf: f32| C45Options {
            confidence: cf,
            ..options.clone()
        };
        if cfs.len() < 2 || !options.pruned {
            return cfs
                .iter()
                .map(|&cf| Self::fit_prepared(&with(cf), data, rows, prepared))
                .collect();
        }
        for &cf in cfs {
            with(cf).validate()?;
        }
        let mut grown = Some(Self::grow_collapsed(options, data, rows, prepared)?);
        let mut trees = Vec::with_capacity(cfs.len());
        for (i, &cf) in cfs.iter().enumerate() {
            // The last factor prunes the grown tree itself.
            let mut root = if i + 1 == cfs.len() {
                grown.take().expect("grown once")
            } else {
                grown.clone().expect("grown once")
            };
            prune::prune(&mut root, data, cf, options.subtree_raising);
            trees.push(Self::finish(root, with(cf), data));
        }
        Ok(trees)
    }

    /// The tree of `rows` grown and collapsed as `options` say (rows with a missing class
    /// left out), keeping each node's rows when it is to be pruned with subtree raising.
    fn grow_collapsed(
        options: &C45Options,
        data: &Dataset,
        rows: &[u32],
        prepared: Option<&Prepared>,
    ) -> Result<Node, LearnError> {
        let labels = data.labels();
        let rows: Vec<u32> = rows
            .iter()
            .copied()
            .filter(|&r| labels[r as usize] != MISSING_CLASS)
            .collect();
        if rows.is_empty() {
            return Err(LearnError::EmptyTraining);
        }
        let weights = data.weights();
        let insts: Vec<Inst> = rows
            .iter()
            .map(|&r| Inst {
                row: r,
                w: weights[r as usize],
            })
            .collect();
        let sel = Selector::with_prepared(data, &rows, options.min_obj as f64, prepared);
        let raise = options.pruned && options.subtree_raising;
        let mut root = build::grow(&sel, insts, raise);
        if options.collapse {
            prune::collapse(&mut root);
        }
        Ok(root)
    }

    /// The fitted tree of a pruned (or unpruned) `root`, its rows dropped.
    fn finish(mut root: Node, options: C45Options, data: &Dataset) -> Self {
        root.drop_train();
        Self {
            root,
            options,
            attributes: data.attributes().to_vec(),
            class_values: data.class_values().to_vec(),
        }
    }

    pub fn options(&self) -> &C45Options {
        &self.options
    }

    /// The root node, for walking the tree (e.g. to print rules).
    pub fn root(&self) -> &Node {
        &self.root
    }

    /// The attributes the tree was trained on.
    pub fn attributes(&self) -> &[Attribute] {
        &self.attributes
    }

    /// The class values, in class-index order.
    pub fn class_values(&self) -> &[String] {
        &self.class_values
    }

    /// Number of leaves (Weka's "Number of Leaves").
    pub fn num_leaves(&self) -> usize {
        self.root.num_leaves()
    }

    /// Number of nodes (Weka's "Size of the tree").
    pub fn size(&self) -> usize {
        self.root.size()
    }

    /// Checks that `data` has the attributes and classes the tree was trained on.
    pub fn check_header(&self, data: &Dataset) -> Result<(), LearnError> {
        if data.attributes() != self.attributes.as_slice()
            || data.class_values() != self.class_values.as_slice()
        {
            return Err(LearnError::HeaderMismatch);
        }
        Ok(())
    }

    /// J48's `distributionForInstance` for `row` of `data` (which must have the training header).
    pub fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.class_values.len()];
        self.root.probs(data, row, 1.0, &mut out);
        out
    }

    /// The class distribution of a feature row (attributes in training order) into `out`
    /// (length [`num_classes`](Self::num_classes)); no allocation. Same figures as
    /// [`distribution`](Self::distribution) up to the order of summation for missing values.
    pub fn distribution_row<R: FeatureRow + ?Sized>(&self, row: &R, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        self.root.probs_row(row, 1.0, out);
    }

    /// Checks a tree read from a file: every test names a training attribute of the right
    /// kind, every node has one child and one class-count bag per branch, so that
    /// prediction cannot index out of bounds. The error names the problem.
    pub fn check(&self) -> Result<(), String> {
        let k = self.class_values.len();
        let mut stack = vec![&self.root];
        while let Some(n) = stack.pop() {
            if n.dist.num_classes() != k {
                return Err(format!(
                    "a node counts {} classes, the tree has {k}",
                    n.dist.num_classes()
                ));
            }
            let Some(t) = &n.test else {
                if !n.children.is_empty() {
                    return Err("a leaf with children".into());
                }
                continue;
            };
            let a = t.attribute();
            let att = self
                .attributes
                .get(a)
                .ok_or_else(|| format!("a test on attribute {a} of {}", self.attributes.len()))?;
            let branches = match t {
                Test::Nominal { .. } if !att.is_numeric() => att.cardinality(),
                Test::Numeric { .. } if att.is_numeric() => 2,
                _ => return Err(format!("a test of the wrong kind on `{}`", att.name)),
            };
            if n.children.len() != branches || n.dist.num_bags() != branches {
                return Err(format!(
                    "a test on `{}` with {} children and {} bags for {branches} branches",
                    att.name,
                    n.children.len(),
                    n.dist.num_bags()
                ));
            }
            stack.extend(n.children.iter());
        }
        Ok(())
    }

    /// Number of classes.
    pub fn num_classes(&self) -> usize {
        self.class_values.len()
    }

    /// J48's `classifyInstance`: the first class whose probability beats all earlier ones by
    /// more than 1e-6 (so ties go to the lowest class index).
    pub fn classify(&self, data: &Dataset, row: usize) -> usize {
        argmax_weka(&self.distribution(data, row))
    }

    /// The tree in the text form of Weka's `J48.toString()`.
    pub fn to_weka_string(&self) -> String {
        print::to_weka_string(
            &self.root,
            &self.attributes,
            &self.class_values,
            self.options.pruned,
        )
    }
}

/// Index of the largest value, ties (within Weka's 1e-6) to the lowest index.
pub fn argmax_weka(dist: &[f64]) -> usize {
    let (mut best, mut max) = (0, -1.0);
    for (c, &p) in dist.iter().enumerate() {
        if gr(p, max) {
            max = p;
            best = c;
        }
    }
    best
}

/// C4.5 as a [`Classifier`]: options plus the tree once fitted.
#[derive(Debug, Clone, Default)]
pub struct C45 {
    pub options: C45Options,
    tree: Option<C45Tree>,
}

impl C45 {
    pub fn new(options: C45Options) -> Self {
        Self {
            options,
            tree: None,
        }
    }

    pub fn tree(&self) -> Option<&C45Tree> {
        self.tree.as_ref()
    }
}

impl Classifier for C45 {
    fn name(&self) -> &'static str {
        "c45"
    }

    fn fit(&mut self, data: &Dataset, rows: &[u32]) -> Result<(), LearnError> {
        self.tree = Some(C45Tree::fit(&self.options, data, rows)?);
        Ok(())
    }

    fn distribution(&self, data: &Dataset, row: usize) -> Vec<f64> {
        match &self.tree {
            Some(t) => t.distribution(data, row),
            None => vec![0.0; data.num_classes()],
        }
    }

    fn predict_class(&self, dist: &[f64]) -> usize {
        argmax_weka(dist)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::dataset::{AttributeKind, Value};

    /// class = a OR b, with an irrelevant third attribute; 10 rows per (a, b) pair.
    fn or_data() -> Dataset {
        let nom = |n: &str| Attribute {
            name: n.into(),
            kind: AttributeKind::Nominal(vec!["0".into(), "1".into()]),
        };
        let mut d = Dataset::new(
            "xor",
            vec![nom("a"), nom("b"), nom("noise")],
            "class",
            vec!["n".into(), "y".into()],
        )
        .unwrap();
        for i in 0..40u16 {
            let (a, b, z) = (i % 2, (i / 2) % 2, (i / 4) % 2);
            d.push_row(
                &[Value::Nominal(a), Value::Nominal(b), Value::Nominal(z)],
                a | b,
                1.0,
            )
            .unwrap();
        }
        d
    }

    #[test]
    fn learns_or_exactly_and_prints_it_like_j48() {
        let d = or_data();
        let t = C45Tree::fit(
            &C45Options {
                pruned: false,
                ..Default::default()
            },
            &d,
            &d.all_rows(),
        )
        .unwrap();
        for r in 0..d.num_rows() {
            assert_eq!(t.classify(&d, r), d.labels()[r] as usize);
        }
        assert_eq!((t.num_leaves(), t.size()), (3, 5));
        assert_eq!(
            t.to_weka_string(),
            "J48 unpruned tree\n------------------\n\na = 0\n|   b = 0: n (10.0)\n|   b = 1: y (10.0)\na = 1: y (20.0)\n\nNumber of Leaves  : \t3\n\nSize of the tree : \t5\n"
        );
    }

    #[test]
    fn xor_has_no_gain_at_the_root_so_c45_stops() {
        // Greedy gain ratio cannot see XOR: every single split has zero gain.
        let mut d = or_data();
        let rows: Vec<u32> = d.all_rows();
        let labels: Vec<u16> = rows
            .iter()
            .map(|&r| {
                (d.nominal(0, r as usize).unwrap() ^ d.nominal(1, r as usize).unwrap()) as u16
            })
            .collect();
        let mut x = Dataset::new(
            "xor",
            d.attributes().to_vec(),
            "class",
            d.class_values().to_vec(),
        )
        .unwrap();
        for (r, l) in rows.iter().zip(labels) {
            let v: Vec<Value> = (0..3).map(|a| d.value(a, *r as usize)).collect();
            x.push_row(&v, l, 1.0).unwrap();
        }
        d = x;
        let t = C45Tree::fit(
            &C45Options {
                pruned: false,
                ..Default::default()
            },
            &d,
            &d.all_rows(),
        )
        .unwrap();
        assert_eq!(t.size(), 1);
    }

    #[test]
    fn a_tree_survives_a_json_round_trip() {
        let d = or_data();
        let t = C45Tree::fit(&C45Options::default(), &d, &d.all_rows()).unwrap();
        let back: C45Tree = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(back.to_weka_string(), t.to_weka_string());
        for r in 0..d.num_rows() {
            assert_eq!(back.distribution(&d, r), t.distribution(&d, r));
        }
        assert_eq!(back.root().children().len(), 2);
    }

    #[test]
    fn pure_data_gives_a_single_leaf() {
        let d = or_data();
        let rows: Vec<u32> = d
            .all_rows()
            .into_iter()
            .filter(|&r| d.labels()[r as usize] == 1)
            .collect();
        let t = C45Tree::fit(&C45Options::default(), &d, &rows).unwrap();
        assert_eq!((t.num_leaves(), t.size()), (1, 1));
        assert_eq!(t.distribution(&d, 0), vec![0.0, 1.0]);
    }

    #[test]
    fn trees_pruned_per_factor_from_one_growth_are_the_trees_fitted_apart() {
        // Noisy labels over 4 attributes with missing values, so that pruning (and
        // subtree raising) depends on the confidence factor.
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        use rand::{RngExt, SeedableRng};
        let cards = [3u16, 5, 2, 7];
        let atts = crate::learn::dataset::numbered_nominal_attributes(&cards.map(usize::from));
        let classes: Vec<String> = (0..4).map(|c| c.to_string()).collect();
        let mut d = Dataset::new("noisy", atts, "class", classes).unwrap();
        for _ in 0..600 {
            let v: Vec<Value> = cards
                .iter()
                .map(|&c| {
                    if rng.random_bool(0.03) {
                        Value::Missing
                    } else {
                        Value::Nominal(rng.random_range(0..c))
                    }
                })
                .collect();
            let signal = match (&v[0], &v[1]) {
                (Value::Nominal(a), Value::Nominal(b)) => (a + b) % 4,
                _ => 0,
            };
            let y = if rng.random_bool(0.3) {
                rng.random_range(0..4)
            } else {
                signal
            };
            d.push_row(&v, y, 1.0).unwrap();
        }
        let rows: Vec<u32> = d.all_rows().into_iter().filter(|r| r % 5 != 0).collect();
        let prepared = Prepared::new(&d);
        let cfs = [0.05f32, 0.25, 0.5];
        let options = C45Options::default();
        let shared = C45Tree::fit_prepared_cfs(&options, &cfs, &d, &rows, Some(&prepared)).unwrap();
        let apart: Vec<C45Tree> = cfs
            .iter()
            .map(|&cf| {
                let o = C45Options {
                    confidence: cf,
                    ..options.clone()
                };
                C45Tree::fit(&o, &d, &rows).unwrap()
            })
            .collect();
        assert_eq!(shared, apart);
        assert_ne!(
            apart[0].size(),
            apart[2].size(),
            "the factors prune differently"
        );
        let bad = C45Tree::fit_prepared_cfs(&options, &[0.25, 1.5], &d, &rows, None);
        assert!(matches!(bad, Err(LearnError::BadOption(_))));
    }

    #[test]
    fn bad_options_are_errors() {
        let d = or_data();
        let o = C45Options {
            confidence: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            C45Tree::fit(&o, &d, &d.all_rows()),
            Err(LearnError::BadOption(_))
        ));
        assert!(matches!(
            C45Tree::fit(&C45Options::default(), &d, &[]),
            Err(LearnError::EmptyTraining)
        ));
        assert!(C45Options::parse_confidence("x").is_err());
        assert_eq!(
            C45Options::parse_confidence("0.27").unwrap() as f64,
            0.27000001072883606
        );
    }
}
