//! Printing the tree in the form of Weka's `J48.toString()`.

use std::fmt::Write;

use crate::learn::dataset::{Attribute, AttributeKind};

use super::Node;
use super::distribution::{Distribution, gr};
use super::split::Test;

/// Java's `Double.toString` of `Utils.roundDouble(x, 2)` for the weights we print.
fn weight(x: f64) -> String {
    let r = (x * 100.0 + 0.5).floor() / 100.0;
    format!("{r:?}")
}

/// Weka's `Utils.doubleToString(x, 6)`: at most 6 decimals, no trailing zeros.
fn threshold(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn label(out: &mut String, d: &Distribution, bag: usize, classes: &[String]) {
    let c = d.max_class_in_bag(bag);
    let _ = write!(out, "{} ({}", classes[c], weight(d.per_bag(bag)));
    let wrong = d.num_incorrect_in_bag(bag);
    if gr(wrong, 0.0) {
        let _ = write!(out, "/{}", weight(wrong));
    }
    out.push(')');
}

fn dump(out: &mut String, node: &Node, depth: usize, attrs: &[Attribute], classes: &[String]) {
    let Some(test) = &node.test else { return };
    let attr = &attrs[test.attribute()];
    for (i, child) in node.children.iter().enumerate() {
        out.push('\n');
        for _ in 0..depth {
            out.push_str("|   ");
        }
        out.push_str(&attr.name);
        match (test, &attr.kind) {
            (Test::Nominal { .. }, AttributeKind::Nominal(v)) => {
                let _ = write!(out, " = {}", v[i]);
            }
            (Test::Numeric { threshold: t, .. }, _) => {
                let _ = write!(
                    out,
                    " {} {}",
                    if i == 0 { "<=" } else { ">" },
                    threshold(*t)
                );
            }
            _ => unreachable!("test kind matches attribute kind"),
        }
        if child.is_leaf() {
            out.push_str(": ");
            label(out, &node.dist, i, classes);
        } else {
            dump(out, child, depth + 1, attrs, classes);
        }
    }
}

/// The whole tree text, `pruned` choosing Weka's title line.
pub fn to_weka_string(
    root: &Node,
    attrs: &[Attribute],
    classes: &[String],
    pruned: bool,
) -> String {
    let (leaves, size) = (root.num_leaves(), root.size());
    let mut out = String::new();
    out.push_str(if pruned {
        "J48 pruned tree\n"
    } else {
        "J48 unpruned tree\n"
    });
    out.push_str("------------------\n");
    if root.is_leaf() {
        out.push_str(": ");
        label(&mut out, &root.dist, 0, classes);
    } else {
        dump(&mut out, root, 0, attrs, classes);
    }
    let _ = write!(
        out,
        "\n\nNumber of Leaves  : \t{leaves}\n\nSize of the tree : \t{size}\n"
    );
    out
}
