//! Reader for QSRlib-style CSV traces.
//!
//! A header row names the columns; each object is a group of columns sharing a numeric
//! suffix: a name column (any other name, e.g. `o1`, `agent1`), `x<n>`, `y<n>`, and
//! optionally `w<n>`, `l<n>` (full width and height). Row i after the header (counting
//! from 0, blank lines skipped) has time stamp i + 1. x, y is the centre; without sizes
//! an object is a point.

use super::QsrlibError;
use crate::qsr::rcc::BoxF;

/// One object in one time stamp.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectState {
    pub name: String,
    pub x: f64,
    pub y: f64,
    /// Full width and height, when the trace has them.
    pub size: Option<(f64, f64)>,
}

impl ObjectState {
    /// The box [x − w/2, y − l/2, x + w/2, y + l/2], or the point itself.
    pub fn bbox(&self) -> BoxF {
        match self.size {
            Some((w, l)) => BoxF::centred(self.x, self.y, w, l),
            None => BoxF::new(self.x, self.y, self.x, self.y),
        }
    }
}

/// A world trace: time stamps and the objects at each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    pub timestamps: Vec<f64>,
    /// `frames[i]` holds the objects at `timestamps[i]`, in column order.
    pub frames: Vec<Vec<ObjectState>>,
}

impl Trace {
    /// The object named `name` at frame i.
    pub fn object(&self, i: usize, name: &str) -> Option<&ObjectState> {
        self.frames[i].iter().find(|o| o.name == name)
    }
}

/// Column indices of one object group.
struct Group {
    name: usize,
    x: usize,
    y: usize,
    size: Option<(usize, usize)>,
}

/// Splits `x12` into ("x", "12").
fn split_suffix(col: &str) -> (&str, &str) {
    let cut = col
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_digit())
        .last()
        .map_or(col.len(), |(i, _)| i);
    (&col[..cut], &col[cut..])
}

/// Parses a QSRlib CSV trace; `source` names the file in errors.
pub fn parse(text: &str, source: &str) -> Result<Trace, QsrlibError> {
    let err = |line: usize, msg: String| QsrlibError::Csv {
        file: source.to_string(),
        line,
        msg,
    };
    let mut lines = text.lines().enumerate();
    let (_, header) = lines
        .by_ref()
        .find(|(_, l)| !l.trim().is_empty())
        .ok_or_else(|| err(1, "empty file: a header row is needed".into()))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    // Group the columns by numeric suffix, in order of first appearance.
    let mut suffixes: Vec<&str> = Vec::new();
    for c in &cols {
        let (_, s) = split_suffix(c);
        if s.is_empty() {
            return Err(err(
                1,
                format!("header column `{c}` has no object number (expected e.g. `x1`)"),
            ));
        }
        if !suffixes.contains(&s) {
            suffixes.push(s);
        }
    }
    let mut groups = Vec::new();
    for s in &suffixes {
        let find = |p: &str| cols.iter().position(|c| split_suffix(c) == (p, *s));
        let x = find("x").ok_or_else(|| err(1, format!("object {s} has no `x{s}` column")))?;
        let y = find("y").ok_or_else(|| err(1, format!("object {s} has no `y{s}` column")))?;
        let name = cols
            .iter()
            .position(|c| {
                let (p, cs) = split_suffix(c);
                cs == *s && !matches!(p, "x" | "y" | "w" | "l")
            })
            .ok_or_else(|| err(1, format!("object {s} has no name column (e.g. `o{s}`)")))?;
        let size = match (find("w"), find("l")) {
            (Some(w), Some(l)) => Some((w, l)),
            (None, None) => None,
            _ => {
                return Err(err(
                    1,
                    format!("object {s}: `w{s}` and `l{s}` must both be given or both left out"),
                ));
            }
        };
        groups.push(Group { name, x, y, size });
    }
    let mut trace = Trace::default();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let lineno = i + 1;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != cols.len() {
            return Err(err(
                lineno,
                format!("{} fields, the header has {}", cells.len(), cols.len()),
            ));
        }
        let num = |c: usize| -> Result<f64, QsrlibError> {
            let v: f64 = cells[c].parse().map_err(|_| {
                err(
                    lineno,
                    format!("field `{}`: `{}` is not a number", cols[c], cells[c]),
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(
                    lineno,
                    format!("field `{}`: `{}` is not a finite number", cols[c], cells[c]),
                ))
            }
        };
        let mut frame = Vec::with_capacity(groups.len());
        for g in &groups {
            let name = cells[g.name];
            if name.is_empty() {
                return Err(err(
                    lineno,
                    format!("field `{}`: empty object name", cols[g.name]),
                ));
            }
            let size = match g.size {
                Some((w, l)) => Some((num(w)?, num(l)?)),
                None => None,
            };
            frame.push(ObjectState {
                name: name.to_string(),
                x: num(g.x)?,
                y: num(g.y)?,
                size,
            });
        }
        trace.timestamps.push((trace.frames.len() + 1) as f64);
        trace.frames.push(frame);
    }
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_boxes_and_points() {
        let t = parse(
            "o1,x1,y1,w1,l1,o2,x2,y2\no1,5,5,2,2,o2,1,2\n\no1,5,6,2,2,o2,1,3\n",
            "t.csv",
        )
        .unwrap();
        assert_eq!(t.timestamps, vec![1.0, 2.0]);
        assert_eq!(t.frames[0][0].bbox(), BoxF::new(4.0, 4.0, 6.0, 6.0));
        assert_eq!(t.frames[1][1].bbox(), BoxF::new(1.0, 3.0, 1.0, 3.0));
        assert_eq!(t.object(1, "o1").unwrap().y, 6.0);
    }

    #[test]
    fn errors_name_line_and_field() {
        let e = parse("o1,x1,y1\no1,1,2\no1,1,zz\n", "d.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("d.csv line 3") && e.contains("`y1`") && e.contains("zz"),
            "{e}"
        );
        let e = parse("o1,x1,y1\no1,1\n", "d.csv").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("2 fields"), "{e}");
        let e = parse("o1,x1\n", "d.csv").unwrap_err().to_string();
        assert!(e.contains("`y1`"), "{e}");
        let e = parse("o1,x1,y1,w1\n", "d.csv").unwrap_err().to_string();
        assert!(e.contains("`l1`"), "{e}");
        assert!(parse("", "d.csv").is_err());
    }
}
