//! Growing the tree top-down (J48's `ClassifierTree.buildTree`).

use rayon::prelude::*;

use super::distribution::{Distribution, eq};
use super::split::{Selector, split_insts};
use super::{Inst, Node};

/// Subtrees of at least this many rows are grown in parallel with their siblings.
const PARALLEL_ROWS: usize = 20_000;

/// Grows the subtree for `insts`; keeps each node's rows when `keep` (needed for raising).
pub fn grow(sel: &Selector<'_>, insts: Vec<Inst>, keep: bool) -> Node {
    let data = sel.data();
    match sel.select(&insts) {
        None => {
            let dist = Distribution::of_insts(data, &insts);
            let is_empty = eq(dist.total(), 0.0);
            Node {
                test: None,
                dist,
                children: Vec::new(),
                is_empty,
                train: if keep { insts } else { Vec::new() },
            }
        }
        Some((test, dist)) => {
            let parts = split_insts(&test, &dist, data, &insts);
            let children: Vec<Node> = if insts.len() >= PARALLEL_ROWS {
                parts.into_par_iter().map(|p| grow(sel, p, keep)).collect()
            } else {
                parts.into_iter().map(|p| grow(sel, p, keep)).collect()
            };
            Node {
                test: Some(test),
                dist,
                children,
                is_empty: false,
                train: if keep { insts } else { Vec::new() },
            }
        }
    }
}
