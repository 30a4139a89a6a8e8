//! Growing the tree top-down (J48's `ClassifierTree.buildTree`).

use rayon::prelude::*;

use super::distribution::{Distribution, eq};
use super::split::{Counts, Live, Selector, split_insts};
use super::{Inst, Node};

/// Subtrees of at least this many rows are grown in parallel with their siblings.
const PARALLEL_ROWS: usize = 20_000;

/// Grows the subtree for `insts`; keeps each node's rows when `keep` (needed for raising).
pub fn grow(sel: &Selector<'_>, insts: Vec<Inst>, keep: bool) -> Node {
    grow_with(sel, insts, keep, None, None)
}

/// [`grow`] with the node's count table when the parent could derive it and the parent's
/// live attributes ([`Live`]).
fn grow_with(
    sel: &Selector<'_>,
    insts: Vec<Inst>,
    keep: bool,
    table: Option<Counts>,
    live: Live,
) -> Node {
    let data = sel.data();
    let (mut table, mut live) = (table, live);
    match sel.select_with(&insts, &mut table, &mut live) {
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
            let tables = match table {
                Some(t) if sel.uses_tables() => match live.as_deref() {
                    Some(js) => sel.child_tables(t, &parts, insts.len(), js),
                    None => parts.iter().map(|_| None).collect(),
                },
                _ => parts.iter().map(|_| None).collect(),
            };
            let children: Vec<Node> = if insts.len() >= PARALLEL_ROWS {
                parts
                    .into_par_iter()
                    .zip(tables)
                    .map(|(p, t)| grow_with(sel, p, keep, t, live.clone()))
                    .collect()
            } else {
                parts
                    .into_iter()
                    .zip(tables)
                    .map(|(p, t)| grow_with(sel, p, keep, t, live.clone()))
                    .collect()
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
