//! Collapse, pessimistic-error pruning and subtree raising (J48's
//! `C45PruneableClassifierTree`).

use crate::learn::dataset::Dataset;

use super::distribution::{Distribution, eq, sm_or_eq};
use super::split::{Branches, distribution_at, split_insts};
use super::stats::add_errs;
use super::{Inst, Node};
use crate::learn::dataset::MISSING_U8;

/// Training errors of every subtree (sum over its leaves), in pre-order, each with the
/// number of nodes of its subtree: one bottom-up pass, the same sums as summing the
/// leaves again under every node.
fn training_errors(node: &Node, out: &mut Vec<(f64, usize)>) -> f64 {
    let at = out.len();
    out.push((0.0, 0));
    let errors = if node.is_leaf() {
        node.dist.num_incorrect()
    } else {
        node.children.iter().map(|c| training_errors(c, out)).sum()
    };
    out[at] = (errors, out.len() - at);
    errors
}

/// Replaces every subtree that does not make fewer training errors than its root would as a
/// leaf by that leaf (top-down), as J48 does even for unpruned trees.
pub fn collapse(node: &mut Node) {
    let mut errors = Vec::new();
    training_errors(node, &mut errors);
    collapse_with(node, &errors, &mut 0);
}

/// [`collapse`] with the pre-order subtree errors; `at` is this node's pre-order index.
fn collapse_with(node: &mut Node, errors: &[(f64, usize)], at: &mut usize) {
    let (e, size) = errors[*at];
    if node.is_leaf() {
        *at += 1;
        return;
    }
    if e >= node.dist.num_incorrect() - 1e-3 {
        node.make_leaf();
        *at += size;
    } else {
        *at += 1;
        for c in &mut node.children {
            collapse_with(c, errors, at);
        }
    }
}

/// Pessimistic errors of a leaf with distribution `d`.
fn errors_for_distribution(d: &Distribution, cf: f32) -> f64 {
    if eq(d.total(), 0.0) {
        0.0
    } else {
        d.num_incorrect() + add_errs(d.total(), d.num_incorrect(), cf)
    }
}

/// Pessimistic errors of the subtree as it stands (sum over leaves).
#[cfg_attr(not(debug_assertions), allow(dead_code))]
fn estimated_errors(node: &Node, cf: f32) -> f64 {
    if node.is_leaf() {
        errors_for_distribution(&node.dist, cf)
    } else {
        node.children.iter().map(|c| estimated_errors(c, cf)).sum()
    }
}

/// The buffers of [`estimated_errors_for_branch`]'s unit-weight path, allocated once per
/// pruned tree: a node's rows and their partition's scratch (the root's are tens of
/// thousands of rows, allocated and freed at every inner node otherwise), class counts.
#[derive(Default)]
struct Scratch {
    rows: Vec<u32>,
    scratch: Vec<u32>,
    counts: Vec<u32>,
}

/// Pessimistic errors if the rows `insts` (of an ancestor) were classified by this subtree.
fn estimated_errors_for_branch(
    node: &Node,
    data: &Dataset,
    insts: &[Inst],
    cf: f32,
    buf: &mut Scratch,
) -> f64 {
    if insts.iter().all(|i| i.w == 1.0) {
        let Scratch {
            rows,
            scratch,
            counts,
        } = buf;
        rows.clear();
        rows.extend(insts.iter().map(|i| i.row));
        scratch.clear();
        scratch.resize(rows.len(), 0);
        counts.clear();
        counts.resize(data.num_classes(), 0);
        if let Some(e) = unit_errors_for_branch(node, data, rows, scratch, counts, cf) {
            return e;
        }
    }
    weighted_errors_for_branch(node, data, insts, cf)
}

/// [`estimated_errors_for_branch`] for unit-weight rows: the rows are partitioned in place
/// down the subtree and each leaf's errors come from integer class counts, so the figures
/// are bit for bit those of the weighted recursion (whole-number sums, the same order of
/// the per-leaf sums) without a distribution or row vector per node. `None` when a row's
/// test value is missing (the weighted recursion spreads such rows).
fn unit_errors_for_branch(
    node: &Node,
    data: &Dataset,
    rows: &mut [u32],
    scratch: &mut [u32],
    counts: &mut [u32],
    cf: f32,
) -> Option<f64> {
    let Some(test) = &node.test else {
        if rows.is_empty() {
            return Some(0.0);
        }
        counts.iter_mut().for_each(|c| *c = 0);
        let labels = data.labels();
        for &r in rows.iter() {
            counts[labels[r as usize] as usize] += 1;
        }
        // Distribution::max_class: the first class of the largest count.
        let (mut max, mut best) = (0u32, 0usize);
        for (c, &n) in counts.iter().enumerate() {
            if n > max {
                max = n;
                best = c;
            }
        }
        let total = rows.len() as f64;
        let incorrect = total - counts[best] as f64;
        return Some(incorrect + add_errs(total, incorrect, cf));
    };
    let nb = node.children.len();
    // Branch sizes, then a stable counting sort of the rows by branch (the offsets on the
    // stack for a test of up to 32 branches).
    let mut small = [0usize; 66];
    let mut large = Vec::new();
    let (starts, next) = if 2 * (nb + 1) <= small.len() {
        small[..2 * (nb + 1)].split_at_mut(nb + 1)
    } else {
        large.resize(2 * (nb + 1), 0);
        large.split_at_mut(nb + 1)
    };
    match test.branches(data) {
        Branches::U8(col) => partition(rows, scratch, starts, next, |r| {
            let v = col[r as usize];
            (v != MISSING_U8).then_some(v as usize)
        })?,
        b => partition(rows, scratch, starts, next, |r| b.of(r as usize))?,
    }
    let mut sum = 0.0;
    for (b, child) in node.children.iter().enumerate() {
        let (lo, hi) = (starts[b], starts[b + 1]);
        sum += unit_errors_for_branch(
            child,
            data,
            &mut rows[lo..hi],
            &mut scratch[lo..hi],
            counts,
            cf,
        )?;
    }
    Some(sum)
}

/// Sorts `rows` by their branch `branch(row)` (stable, through `scratch`), with `starts`
/// (one more than the branches, zeroed) set to each branch's first row and `next` to its
/// end; `None` when a row's value is missing.
fn partition(
    rows: &mut [u32],
    scratch: &mut [u32],
    starts: &mut [usize],
    next: &mut [usize],
    branch: impl Fn(u32) -> Option<usize>,
) -> Option<()> {
    for &r in rows.iter() {
        starts[branch(r)? + 1] += 1;
    }
    for b in 0..starts.len() - 1 {
        starts[b + 1] += starts[b];
    }
    next.copy_from_slice(starts);
    for &r in rows.iter() {
        let b = branch(r)?;
        scratch[next[b]] = r;
        next[b] += 1;
    }
    rows.copy_from_slice(&scratch[..rows.len()]);
    Some(())
}

/// [`estimated_errors_for_branch`] for rows of any weight (rows of missing value spread).
fn weighted_errors_for_branch(node: &Node, data: &Dataset, insts: &[Inst], cf: f32) -> f64 {
    match &node.test {
        None => errors_for_distribution(&Distribution::of_insts(data, insts), cf),
        Some(test) => {
            let d = distribution_at(test, node.children.len(), data, insts);
            let parts = split_insts(test, &d, data, insts);
            node.children
                .iter()
                .zip(&parts)
                .map(|(c, p)| weighted_errors_for_branch(c, data, p, cf))
                .sum()
        }
    }
}

/// Sends `insts` down the subtree again, replacing every node's counts (after raising).
fn new_distribution(node: &mut Node, data: &Dataset, insts: Vec<Inst>) {
    match &node.test {
        None => {
            node.dist = Distribution::of_insts(data, &insts);
            // J48 only ever marks a leaf non-empty here, never empty again.
            if !eq(node.dist.total(), 0.0) {
                node.is_empty = false;
            }
        }
        Some(test) => {
            node.dist = distribution_at(test, node.children.len(), data, &insts);
            let parts = split_insts(test, &node.dist, data, &insts);
            for (c, p) in node.children.iter_mut().zip(parts) {
                new_distribution(c, data, p);
            }
        }
    }
    node.train = insts;
}

/// Bottom-up pessimistic pruning: a subtree becomes a leaf, or is replaced by its largest
/// branch (subtree raising, when `raising`), whenever that does not raise the estimated errors
/// by more than 0.1.
pub fn prune(node: &mut Node, data: &Dataset, cf: f32, raising: bool) {
    prune_subtree(node, data, cf, raising, &mut Scratch::default());
}

/// [`prune`], returning the pruned subtree's pessimistic errors: the sum over its leaves in
/// the order [`estimated_errors`] sums them, so a node reads its subtree's errors from its
/// children's results instead of walking the subtree again.
fn prune_subtree(
    node: &mut Node,
    data: &Dataset,
    cf: f32,
    raising: bool,
    buf: &mut Scratch,
) -> f64 {
    if node.is_leaf() {
        return errors_for_distribution(&node.dist, cf);
    }
    let errors_tree: f64 = node
        .children
        .iter_mut()
        .map(|c| prune_subtree(c, data, cf, raising, buf))
        .sum();
    debug_assert_eq!(errors_tree.to_bits(), estimated_errors(node, cf).to_bits());
    let largest = node.dist.max_bag();
    let errors_largest = if raising {
        estimated_errors_for_branch(&node.children[largest], data, &node.train, cf, buf)
    } else {
        f64::MAX
    };
    let errors_leaf = errors_for_distribution(&node.dist, cf);
    if sm_or_eq(errors_leaf, errors_tree + 0.1) && sm_or_eq(errors_leaf, errors_largest + 0.1) {
        node.make_leaf();
        return errors_leaf;
    }
    if sm_or_eq(errors_largest, errors_tree + 0.1) {
        let branch = node.children.swap_remove(largest);
        node.test = branch.test;
        node.dist = branch.dist;
        node.children = branch.children;
        let insts = std::mem::take(&mut node.train);
        new_distribution(node, data, insts);
        return prune_subtree(node, data, cf, raising, buf);
    }
    errors_tree
}
