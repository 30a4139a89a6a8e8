//! One feature row outside a [`Dataset`](crate::learn::Dataset): what a deployed model reads
//! per unit per frame, so learners can predict without building a data set or allocating.
//!
//! A row of `f32` holds a nominal attribute as its value code (exact in `f32`) and a numeric
//! one as its value; `NaN` (or a negative code) is missing.

/// Attribute values of one row, by attribute index (the learner's training order).
pub trait FeatureRow {
    /// Code of nominal attribute `a`, `None` when missing.
    fn nominal(&self, a: usize) -> Option<usize>;
    /// Value of numeric attribute `a`, `None` when missing.
    fn numeric(&self, a: usize) -> Option<f64>;
}

impl FeatureRow for [f32] {
    #[inline]
    fn nominal(&self, a: usize) -> Option<usize> {
        let v = self[a];
        (v >= 0.0).then_some(v as usize)
    }

    #[inline]
    fn numeric(&self, a: usize) -> Option<f64> {
        let v = self[a];
        (!v.is_nan()).then_some(v as f64)
    }
}

/// Row `.1` of data set `.0` as a [`FeatureRow`].
#[derive(Clone, Copy)]
pub struct DataRow<'a>(pub &'a crate::learn::Dataset, pub usize);

impl FeatureRow for DataRow<'_> {
    #[inline]
    fn nominal(&self, a: usize) -> Option<usize> {
        self.0.nominal(a, self.1)
    }

    #[inline]
    fn numeric(&self, a: usize) -> Option<f64> {
        self.0.numeric(a, self.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_values_and_missing() {
        let r: &[f32] = &[3.0, f32::NAN, -1.0, 2.5];
        assert_eq!(r.nominal(0), Some(3));
        assert_eq!(r.nominal(1), None);
        assert_eq!(r.nominal(2), None);
        assert_eq!(r.numeric(3), Some(2.5));
        assert_eq!(r.numeric(1), None);
    }
}
