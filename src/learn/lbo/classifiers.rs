//! The learners of the representation search and of behaviour models are the project's
//! own: `learn::c45` (Weka J48: gain ratio, subtree raising, CF, min-obj), `learn::naive_bayes`
//! and `learn::knn`. This file holds only the search's view of them: the hyper-parameters
//! it samples ([`LearnerParams`]) and a fitted learner as a model stores it ([`FittedLearner`]),
//! predicting from an encoded feature row without allocating.

use crate::learn::c45::{C45Options, C45Tree, Prepared, argmax_weka};
use crate::learn::knn::{Knn, KnnOptions};
use crate::learn::naive_bayes::NaiveBayes;
use crate::learn::{Classifier as _, Dataset, LearnError};
use serde::{Deserialize, Serialize};

/// Most training rows a kNN keeps as cases (a regular stride beyond it): prediction cost
/// grows with the case base, and the search predicts every row of every fold.
pub const KNN_MAX_CASES: usize = 2000;

/// Hyper-parameters of a learner (what the search samples besides the representation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "learner", rename_all = "snake_case")]
pub enum LearnerParams {
    C45 {
        /// Pruning confidence factor (0 < CF < 1; Weka's default 0.25).
        cf: f32,
        /// Minimum cases per leaf (Weka's default 2).
        min_obj: u32,
    },
    Nb {
        /// Additive smoothing of categorical counts (1 = Laplace).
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

    /// What [`fit_prepared`](Self::fit_prepared) can share between fits on `d` (C4.5 only).
    pub fn prepare(&self, d: &Dataset) -> Option<Prepared> {
        matches!(self, LearnerParams::C45 { .. }).then(|| Prepared::new(d))
    }

    /// The J48 options of C4.5 hyper-parameters (subtree raising and collapse on, as J48).
    pub fn c45_options(cf: f32, min_obj: u32) -> C45Options {
        C45Options {
            confidence: cf,
            min_obj: min_obj.max(1) as usize,
            ..C45Options::default()
        }
    }

    /// Fits on rows `rows` of `d` (rows with a missing class are skipped).
    pub fn fit(&self, d: &Dataset, rows: &[u32]) -> Result<FittedLearner, LearnError> {
        self.fit_prepared(d, rows, None)
    }

    /// [`fit`](Self::fit) with C4.5's split-selection data of `d` built once for several
    /// fits on it (`prepared`, from [`prepare`](Self::prepare); other learners ignore it).
    pub fn fit_prepared(
        &self,
        d: &Dataset,
        rows: &[u32],
        prepared: Option<&Prepared>,
    ) -> Result<FittedLearner, LearnError> {
        Ok(match *self {
            LearnerParams::C45 { cf, min_obj } => FittedLearner::C45(C45Tree::fit_prepared(
                &Self::c45_options(cf, min_obj),
                d,
                rows,
                prepared,
            )?),
            LearnerParams::Nb { alpha } => {
                let mut nb = NaiveBayes::with_alpha(alpha as f64);
                nb.fit(d, rows)?;
                FittedLearner::Nb(nb)
            }
            LearnerParams::Knn { k, weighted } => {
                let mut knn = Knn::new(KnnOptions {
                    k: k as usize,
                    gain_weights: weighted,
                    max_cases: KNN_MAX_CASES,
                    ..KnnOptions::default()
                });
                knn.fit(d, rows)?;
                FittedLearner::Knn(knn)
            }
        })
    }
}

/// A fitted learner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum FittedLearner {
    C45(C45Tree),
    Nb(NaiveBayes),
    Knn(Knn),
}

impl FittedLearner {
    /// Number of classes.
    pub fn classes(&self) -> usize {
        match self {
            FittedLearner::C45(t) => t.num_classes(),
            FittedLearner::Nb(b) => b.num_classes(),
            FittedLearner::Knn(k) => k.num_classes(),
        }
    }

    /// Writes the class distribution of feature row `x` into `dist` (length
    /// [`classes`](Self::classes)); no allocation.
    pub fn distribution(&self, x: &[f32], dist: &mut [f64]) {
        match self {
            FittedLearner::C45(t) => t.distribution_row(x, dist),
            FittedLearner::Nb(b) => b.distribution_row(x, dist),
            FittedLearner::Knn(k) => k.distribution_row(x, dist),
        }
    }

    /// The predicted class of row `x` (J48's rule: ties within 1e-6 to the lowest index)
    /// and its probability; `dist` is scratch space of length [`classes`](Self::classes).
    pub fn predict(&self, x: &[f32], dist: &mut [f64]) -> (u16, f64) {
        self.distribution(x, dist);
        let c = argmax_weka(dist);
        let s: f64 = dist.iter().sum();
        (c as u16, if s > 0.0 { dist[c] / s } else { 0.0 })
    }

    /// Checks a learner read from a file against `k` classes and the features'
    /// cardinalities (0 = numeric), so that prediction cannot index out of bounds.
    pub fn check(&self, k: usize, cards: &[usize]) -> Result<(), String> {
        match self {
            FittedLearner::C45(t) => {
                if t.num_classes() != k || t.attributes().len() != cards.len() {
                    return Err(format!(
                        "tree of {} classes over {} features, the model has {k} and {}",
                        t.num_classes(),
                        t.attributes().len(),
                        cards.len()
                    ));
                }
                if t.attributes()
                    .iter()
                    .zip(cards)
                    .any(|(a, &c)| a.cardinality() != c)
                {
                    return Err("tree attributes differ from the representation's".into());
                }
                t.check()
            }
            FittedLearner::Nb(b) => b.check(k, cards),
            FittedLearner::Knn(n) => n.check(k, cards.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::lbo::features::Feature;
    use crate::learn::lbo::observed::Table;

    /// The class is `a XOR b` (categorical, unequal combination counts so each carries a
    /// little gain alone), plus a noise feature and a numeric one that separates the classes.
    fn xor_table() -> Table {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for i in 0..400u32 {
            let combo = [0u32, 0, 1, 2, 2, 3, 3, 3][i as usize % 8];
            let (a, b) = ((combo / 2) as f32, (combo % 2) as f32);
            let noise = ((i * 7) % 3) as f32;
            let num = if (a as u32 ^ b as u32) == 1 { 7.0 } else { 3.0 } + (i % 5) as f32 * 0.1;
            x.extend([a, b, noise, num]);
            y.push((a as u16) ^ (b as u16));
        }
        let f = |n: &str, card| Feature {
            name: n.into(),
            card,
        };
        Table {
            features: vec![f("a", 2), f("b", 2), f("noise", 3), f("num", 0)],
            x,
            groups: (0..400).map(|i| i / 40).collect(),
            y,
            classes: 2,
        }
    }

    fn names() -> Vec<String> {
        vec!["n".into(), "y".into()]
    }

    #[test]
    fn row_predictions_are_the_data_set_predictions_of_the_library_learners() {
        let t = xor_table();
        let d = t.to_dataset(names()).unwrap();
        let rows: Vec<u32> = (0..t.len() as u32).collect();
        for name in ["c45", "nb", "knn"] {
            let p = LearnerParams::default_for(name).unwrap();
            let c = p.fit(&d, &rows).unwrap();
            let mut dist = vec![0.0; 2];
            let mut correct = 0;
            for r in 0..t.len() {
                c.distribution(t.row(r), &mut dist);
                let lib = match &c {
                    FittedLearner::C45(tr) => tr.distribution(&d, r),
                    FittedLearner::Nb(b) => crate::learn::Classifier::distribution(b, &d, r),
                    FittedLearner::Knn(k) => crate::learn::Classifier::distribution(k, &d, r),
                };
                for (a, b) in dist.iter().zip(&lib) {
                    assert!((a - b).abs() < 1e-12, "{name} row {r}: {dist:?} vs {lib:?}");
                }
                correct += (c.predict(t.row(r), &mut dist).0 == t.y[r]) as usize;
            }
            // The numeric feature alone separates the classes: all three learn it.
            assert!(correct as f64 / t.len() as f64 > 0.99, "{name}: {correct}");
            let cards = [2, 2, 3, 0];
            c.check(2, &cards).unwrap();
            assert!(c.check(3, &cards).is_err(), "{name}");
            let back: FittedLearner =
                serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
            assert_eq!(back, c, "{name}");
        }
    }

    #[test]
    fn c45_learns_xor_from_categories_and_naive_bayes_cannot() {
        let mut t = xor_table();
        t.features.truncate(3);
        t.x = t.x.chunks(4).flat_map(|r| r[..3].to_vec()).collect();
        let d = t.to_dataset(names()).unwrap();
        let rows: Vec<u32> = (0..t.len() as u32).collect();
        let acc = |p: LearnerParams| {
            let c = p.fit(&d, &rows).unwrap();
            let mut dist = vec![0.0; 2];
            (0..t.len())
                .filter(|&r| c.predict(t.row(r), &mut dist).0 == t.y[r])
                .count() as f64
                / t.len() as f64
        };
        assert!(acc(LearnerParams::default_for("c45").unwrap()) > 0.99);
        assert!(
            acc(LearnerParams::Knn {
                k: 1,
                weighted: false
            }) > 0.99
        );
        assert!(acc(LearnerParams::default_for("nb").unwrap()) < 0.9);
    }
}
