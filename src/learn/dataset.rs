//! Compact column data for the learners: categorical columns as `u8`/`u16` codes with their
//! declared values, numeric columns as `f64` with `NaN` for missing, class labels, row weights
//! and an optional group (episode) id per row for episode-wise cross-validation folds.

use std::fmt;

/// Code stored in a `u8` categorical column for a missing value.
pub const MISSING_U8: u8 = u8::MAX;
/// Code stored in a `u16` categorical column for a missing value.
pub const MISSING_U16: u16 = u16::MAX;
/// Class label of a row whose class is missing (`?` in ARFF); learners skip such rows in training.
pub const MISSING_CLASS: u16 = u16::MAX;

/// What kind of values an attribute holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum AttributeKind {
    /// Categorical, with its declared values in declaration order (code `i` is `values[i]`).
    Nominal(Vec<String>),
    /// Real-valued.
    Numeric,
}

/// One input attribute (a feature): its name and kind.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Attribute {
    pub name: String,
    pub kind: AttributeKind,
}

impl Attribute {
    /// Number of declared values of a nominal attribute (0 for a numeric one).
    pub fn cardinality(&self) -> usize {
        match &self.kind {
            AttributeKind::Nominal(v) => v.len(),
            AttributeKind::Numeric => 0,
        }
    }

    pub fn is_numeric(&self) -> bool {
        matches!(self.kind, AttributeKind::Numeric)
    }
}

/// The values of one attribute over all rows.
#[derive(Debug, Clone)]
pub enum Column {
    /// Categorical codes for attributes with at most 255 values; [`MISSING_U8`] is missing.
    U8(Vec<u8>),
    /// Categorical codes for attributes with 256 to 65,535 values; [`MISSING_U16`] is missing.
    U16(Vec<u16>),
    /// Real values; `NaN` is missing.
    Numeric(Vec<f64>),
}

/// Equal when the same kind and the same values, a missing value (NaN) equal to a missing one.
impl PartialEq for Column {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Column::U8(a), Column::U8(b)) => a == b,
            (Column::U16(a), Column::U16(b)) => a == b,
            (Column::Numeric(a), Column::Numeric(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b)
                        .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
            }
            _ => false,
        }
    }
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::U8(v) => v.len(),
            Column::U16(v) => v.len(),
            Column::Numeric(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One cell value, used when building a data set row by row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// Code of a declared nominal value.
    Nominal(u16),
    Numeric(f64),
    Missing,
}

/// Errors building or indexing a data set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DatasetError {
    #[error("row has {got} values but the data set has {expected} attributes")]
    RowLength { expected: usize, got: usize },
    #[error("attribute `{attribute}`: {message}")]
    BadValue { attribute: String, message: String },
    #[error("class label {label} out of range: the class has {classes} values")]
    BadClass { label: usize, classes: usize },
    #[error("attribute `{0}` has too many values (at most 65,535)")]
    TooManyValues(String),
    #[error("{0}")]
    Shape(String),
}

/// A classification data set held column by column.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Relation name (the ARFF `@relation`).
    pub relation: String,
    attributes: Vec<Attribute>,
    columns: Vec<Column>,
    class_name: String,
    class_values: Vec<String>,
    labels: Vec<u16>,
    weights: Vec<f64>,
    groups: Option<Vec<u32>>,
}

impl Dataset {
    /// An empty data set with these input attributes and this nominal class.
    pub fn new(
        relation: impl Into<String>,
        attributes: Vec<Attribute>,
        class_name: impl Into<String>,
        class_values: Vec<String>,
    ) -> Result<Self, DatasetError> {
        let mut columns = Vec::with_capacity(attributes.len());
        for a in &attributes {
            columns.push(match &a.kind {
                AttributeKind::Numeric => Column::Numeric(Vec::new()),
                AttributeKind::Nominal(v) if v.len() <= MISSING_U8 as usize => {
                    Column::U8(Vec::new())
                }
                AttributeKind::Nominal(v) if v.len() < MISSING_U16 as usize => {
                    Column::U16(Vec::new())
                }
                AttributeKind::Nominal(_) => {
                    return Err(DatasetError::TooManyValues(a.name.clone()));
                }
            });
        }
        if class_values.len() >= MISSING_CLASS as usize {
            return Err(DatasetError::TooManyValues("class".into()));
        }
        Ok(Self {
            relation: relation.into(),
            attributes,
            columns,
            class_name: class_name.into(),
            class_values,
            labels: Vec::new(),
            weights: Vec::new(),
            groups: None,
        })
    }

    /// Appends one row: its attribute values, its class label (or [`MISSING_CLASS`]) and its weight.
    pub fn push_row(
        &mut self,
        values: &[Value],
        label: u16,
        weight: f64,
    ) -> Result<(), DatasetError> {
        if values.len() != self.attributes.len() {
            return Err(DatasetError::RowLength {
                expected: self.attributes.len(),
                got: values.len(),
            });
        }
        if label != MISSING_CLASS && label as usize >= self.class_values.len() {
            return Err(DatasetError::BadClass {
                label: label as usize,
                classes: self.class_values.len(),
            });
        }
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(DatasetError::Shape(format!(
                "row weight {weight} is not a finite number >= 0"
            )));
        }
        // Check every value before touching any column, so a bad row leaves the set unchanged.
        for (a, v) in self.attributes.iter().zip(values) {
            let ok = match (&a.kind, v) {
                (_, Value::Missing) => true,
                (AttributeKind::Numeric, Value::Numeric(x)) => !x.is_nan(),
                (AttributeKind::Nominal(vals), Value::Nominal(c)) => (*c as usize) < vals.len(),
                _ => false,
            };
            if !ok {
                return Err(DatasetError::BadValue {
                    attribute: a.name.clone(),
                    message: format!("value {v:?} does not fit a {:?} attribute", a.kind),
                });
            }
        }
        for (col, v) in self.columns.iter_mut().zip(values) {
            match (col, *v) {
                (Column::U8(c), Value::Nominal(x)) => c.push(x as u8),
                (Column::U8(c), _) => c.push(MISSING_U8),
                (Column::U16(c), Value::Nominal(x)) => c.push(x),
                (Column::U16(c), _) => c.push(MISSING_U16),
                (Column::Numeric(c), Value::Numeric(x)) => c.push(x),
                (Column::Numeric(c), _) => c.push(f64::NAN),
            }
        }
        self.labels.push(label);
        self.weights.push(weight);
        if let Some(g) = &mut self.groups {
            g.push(0);
        }
        Ok(())
    }

    /// Builds a data set of nominal `u8` columns directly (fast path for generated data).
    /// `columns[a][row]` is the code of attribute `a` in `row`; all weights are 1.
    pub fn from_u8_columns(
        relation: impl Into<String>,
        attributes: Vec<Attribute>,
        columns: Vec<Vec<u8>>,
        class_name: impl Into<String>,
        class_values: Vec<String>,
        labels: Vec<u16>,
    ) -> Result<Self, DatasetError> {
        if attributes.len() != columns.len() {
            return Err(DatasetError::Shape("one column per attribute".into()));
        }
        for (a, c) in attributes.iter().zip(&columns) {
            let card = a.cardinality();
            if a.is_numeric() || card > MISSING_U8 as usize {
                return Err(DatasetError::Shape(format!(
                    "attribute `{}` is not a u8 nominal",
                    a.name
                )));
            }
            if c.len() != labels.len() {
                return Err(DatasetError::Shape(format!(
                    "column `{}` has {} rows, labels {}",
                    a.name,
                    c.len(),
                    labels.len()
                )));
            }
            if let Some(&bad) = c.iter().find(|&&x| x != MISSING_U8 && x as usize >= card) {
                return Err(DatasetError::BadValue {
                    attribute: a.name.clone(),
                    message: format!("code {bad} >= {card}"),
                });
            }
        }
        if let Some(&bad) = labels
            .iter()
            .find(|&&l| l != MISSING_CLASS && l as usize >= class_values.len())
        {
            return Err(DatasetError::BadClass {
                label: bad as usize,
                classes: class_values.len(),
            });
        }
        let n = labels.len();
        Ok(Self {
            relation: relation.into(),
            attributes,
            columns: columns.into_iter().map(Column::U8).collect(),
            class_name: class_name.into(),
            class_values,
            labels,
            weights: vec![1.0; n],
            groups: None,
        })
    }

    /// Builds a data set from whole columns (fast path for encoded traces): a `u8` column
    /// per nominal attribute of at most 255 values, a numeric column per numeric one; all
    /// weights 1. Every code and length is checked.
    pub fn from_columns(
        relation: impl Into<String>,
        attributes: Vec<Attribute>,
        columns: Vec<Column>,
        class_name: impl Into<String>,
        class_values: Vec<String>,
        labels: Vec<u16>,
    ) -> Result<Self, DatasetError> {
        if attributes.len() != columns.len() {
            return Err(DatasetError::Shape("one column per attribute".into()));
        }
        for (a, c) in attributes.iter().zip(&columns) {
            if c.len() != labels.len() {
                return Err(DatasetError::Shape(format!(
                    "column `{}` has {} rows, labels {}",
                    a.name,
                    c.len(),
                    labels.len()
                )));
            }
            match (c, a.is_numeric()) {
                (Column::Numeric(_), true) => {}
                (Column::U8(v), false) if a.cardinality() <= MISSING_U8 as usize => {
                    let card = a.cardinality();
                    if let Some(&bad) = v.iter().find(|&&x| x != MISSING_U8 && x as usize >= card) {
                        return Err(DatasetError::BadValue {
                            attribute: a.name.clone(),
                            message: format!("code {bad} >= {card}"),
                        });
                    }
                }
                _ => {
                    return Err(DatasetError::Shape(format!(
                        "attribute `{}`: column of the wrong kind",
                        a.name
                    )));
                }
            }
        }
        if let Some(&bad) = labels
            .iter()
            .find(|&&l| l != MISSING_CLASS && l as usize >= class_values.len())
        {
            return Err(DatasetError::BadClass {
                label: bad as usize,
                classes: class_values.len(),
            });
        }
        let n = labels.len();
        Ok(Self {
            relation: relation.into(),
            attributes,
            columns,
            class_name: class_name.into(),
            class_values,
            labels,
            weights: vec![1.0; n],
            groups: None,
        })
    }

    /// Sets the group (episode) id of every row, for episode-wise cross-validation.
    pub fn set_groups(&mut self, groups: Vec<u32>) -> Result<(), DatasetError> {
        if groups.len() != self.num_rows() {
            return Err(DatasetError::Shape(format!(
                "{} group ids for {} rows",
                groups.len(),
                self.num_rows()
            )));
        }
        self.groups = Some(groups);
        Ok(())
    }

    pub fn num_rows(&self) -> usize {
        self.labels.len()
    }
    pub fn num_attributes(&self) -> usize {
        self.attributes.len()
    }
    pub fn num_classes(&self) -> usize {
        self.class_values.len()
    }
    pub fn attributes(&self) -> &[Attribute] {
        &self.attributes
    }
    pub fn attribute(&self, a: usize) -> &Attribute {
        &self.attributes[a]
    }
    pub fn column(&self, a: usize) -> &Column {
        &self.columns[a]
    }
    pub fn class_name(&self) -> &str {
        &self.class_name
    }
    pub fn class_values(&self) -> &[String] {
        &self.class_values
    }
    /// Class label per row ([`MISSING_CLASS`] when missing).
    pub fn labels(&self) -> &[u16] {
        &self.labels
    }
    /// Weight per row (1 unless the data says otherwise).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
    /// Group (episode) id per row, if set.
    pub fn groups(&self) -> Option<&[u32]> {
        self.groups.as_deref()
    }

    /// The code of nominal attribute `a` in `row`, `None` when missing (or numeric).
    #[inline]
    pub fn nominal(&self, a: usize, row: usize) -> Option<usize> {
        match &self.columns[a] {
            Column::U8(c) => (c[row] != MISSING_U8).then_some(c[row] as usize),
            Column::U16(c) => (c[row] != MISSING_U16).then_some(c[row] as usize),
            Column::Numeric(_) => None,
        }
    }

    /// The value of numeric attribute `a` in `row`, `None` when missing (or nominal).
    #[inline]
    pub fn numeric(&self, a: usize, row: usize) -> Option<f64> {
        match &self.columns[a] {
            Column::Numeric(c) => (!c[row].is_nan()).then_some(c[row]),
            _ => None,
        }
    }

    /// The cell value of attribute `a` in `row`.
    pub fn value(&self, a: usize, row: usize) -> Value {
        match &self.columns[a] {
            Column::Numeric(c) if c[row].is_nan() => Value::Missing,
            Column::Numeric(c) => Value::Numeric(c[row]),
            _ => self
                .nominal(a, row)
                .map_or(Value::Missing, |c| Value::Nominal(c as u16)),
        }
    }

    /// True when the two data sets have the same attributes (names, kinds, declared values) and class.
    pub fn same_header(&self, other: &Dataset) -> bool {
        self.attributes == other.attributes
            && self.class_name == other.class_name
            && self.class_values == other.class_values
    }

    /// Index of the class value called `name`.
    pub fn class_index(&self, name: &str) -> Option<usize> {
        self.class_values.iter().position(|v| v == name)
    }

    /// A new data set holding only `rows` (in that order), with their weights and groups.
    pub fn subset(&self, rows: &[u32]) -> Dataset {
        let pick = |r: &u32| *r as usize;
        let columns = self
            .columns
            .iter()
            .map(|c| match c {
                Column::U8(v) => Column::U8(rows.iter().map(|r| v[pick(r)]).collect()),
                Column::U16(v) => Column::U16(rows.iter().map(|r| v[pick(r)]).collect()),
                Column::Numeric(v) => Column::Numeric(rows.iter().map(|r| v[pick(r)]).collect()),
            })
            .collect();
        Dataset {
            relation: self.relation.clone(),
            attributes: self.attributes.clone(),
            columns,
            class_name: self.class_name.clone(),
            class_values: self.class_values.clone(),
            labels: rows.iter().map(|r| self.labels[pick(r)]).collect(),
            weights: rows.iter().map(|r| self.weights[pick(r)]).collect(),
            groups: self
                .groups
                .as_ref()
                .map(|g| rows.iter().map(|r| g[pick(r)]).collect()),
        }
    }

    /// All row indices `0..n` (a view over the whole set).
    pub fn all_rows(&self) -> Vec<u32> {
        (0..self.num_rows() as u32).collect()
    }

    /// Weighted count of each class over `rows` (rows with a missing class are skipped).
    pub fn class_counts(&self, rows: &[u32]) -> Vec<f64> {
        let mut c = vec![0.0; self.num_classes()];
        for &r in rows {
            let l = self.labels[r as usize];
            if l != MISSING_CLASS {
                c[l as usize] += self.weights[r as usize];
            }
        }
        c
    }
}

impl fmt::Display for Dataset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} rows, {} attributes, {} classes",
            self.relation,
            self.num_rows(),
            self.num_attributes(),
            self.num_classes()
        )
    }
}

/// Nominal attributes `a0`, `a1`, … with `cards[i]` values `0`, `1`, … each: the
/// attributes of the learners' random test datasets.
#[cfg(test)]
pub(crate) fn numbered_nominal_attributes(cards: &[usize]) -> Vec<Attribute> {
    cards
        .iter()
        .enumerate()
        .map(|(i, &c)| Attribute {
            name: format!("a{i}"),
            kind: AttributeKind::Nominal((0..c).map(|v| v.to_string()).collect()),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> Dataset {
        let attrs = vec![
            Attribute {
                name: "a".into(),
                kind: AttributeKind::Nominal(vec!["x".into(), "y".into()]),
            },
            Attribute {
                name: "b".into(),
                kind: AttributeKind::Numeric,
            },
        ];
        Dataset::new("t", attrs, "class", vec!["p".into(), "q".into()]).unwrap()
    }

    #[test]
    fn push_and_read_back_values() {
        let mut d = tiny();
        d.push_row(&[Value::Nominal(1), Value::Numeric(2.5)], 0, 1.0)
            .unwrap();
        d.push_row(&[Value::Missing, Value::Missing], 1, 0.5)
            .unwrap();
        assert_eq!(d.nominal(0, 0), Some(1));
        assert_eq!(d.numeric(1, 0), Some(2.5));
        assert_eq!(d.value(0, 1), Value::Missing);
        assert_eq!(d.value(1, 1), Value::Missing);
        assert_eq!(d.class_counts(&d.all_rows()), vec![1.0, 0.5]);
        let s = d.subset(&[1, 0, 1]);
        assert_eq!(s.num_rows(), 3);
        assert_eq!(s.value(1, 1), Value::Numeric(2.5));
        assert_eq!(s.weights(), &[0.5, 1.0, 0.5]);
        assert_eq!(s.labels(), &[1, 0, 1]);
    }

    #[test]
    fn bad_rows_are_rejected_and_leave_the_set_unchanged() {
        let mut d = tiny();
        assert!(matches!(
            d.push_row(&[Value::Nominal(2), Value::Numeric(0.0)], 0, 1.0),
            Err(DatasetError::BadValue { .. })
        ));
        assert!(matches!(
            d.push_row(&[Value::Nominal(0)], 0, 1.0),
            Err(DatasetError::RowLength { .. })
        ));
        assert!(matches!(
            d.push_row(&[Value::Nominal(0), Value::Numeric(1.0)], 2, 1.0),
            Err(DatasetError::BadClass { .. })
        ));
        assert_eq!(d.num_rows(), 0);
        assert!(d.column(0).is_empty());
    }
}
